"""Inverse and forward kinematics, loop constraints and fingertip Jacobians."""

import numpy as np
import pinocchio as pin
import pytest

from parallelgrasp.errors import InvalidInput
from parallelgrasp.kinematics import (
    BELOW_PALM,
    METHODS,
    NO_CONVERGENCE,
    OUT_OF_REACH,
    REACHED,
    check_rotations,
    contact_constraint_residual,
    fingertip_jacobians,
    fingertip_positions,
    forward_kinematics,
    inverse_kinematics,
    loop_residual,
    poses_to_transforms,
    resolve_method,
    rotation_matrices,
    urs_geometry,
)

from .builders import paper_hand, random_poses, variant_hand, workspace_poses

HANDS = {
    "paper": paper_hand,
    "four_fingers": lambda: variant_hand(finger_count=4, palm_diameter=2.4, distal_length=0.8),
    "five_fingers": lambda: variant_hand(finger_count=5, proximal_length=1.2),
}
POSE_COUNT = 1000
# The closed form is a handful of trigonometric operations on values of order 1, so its
# round-off is a few 1e-16; 1e-9 is the requirement, met with a wide margin.
EXACT = 1e-9


@pytest.fixture(params=sorted(HANDS))
def hand(request):
    return HANDS[request.param]()


def test_rotation_matrices_compose_z_y_x():
    rng = np.random.default_rng(1)
    yaw, pitch, roll = rng.uniform(-np.pi, np.pi, (3, 20))
    ours = rotation_matrices(yaw, pitch, roll)
    for i in range(20):
        expected = (
            pin.utils.rotate("z", yaw[i])
            @ pin.utils.rotate("y", pitch[i])
            @ pin.utils.rotate("x", roll[i])
        )
        np.testing.assert_allclose(ours[i], expected, atol=1e-15)


def test_fk_of_ik_returns_the_pose(hand):
    positions, rotations = workspace_poses(hand, POSE_COUNT, seed=11)
    ik = inverse_kinematics(hand, positions, rotations)
    assert ik.reachable.all()
    for method in ("pinocchio", "closed_form"):
        p, r = forward_kinematics(hand, ik.joint_angles, method)
        assert np.abs(p - positions).max() < EXACT
        assert np.abs(r - rotations).max() < EXACT


def test_fingertips_reach_the_contacts(hand):
    positions, rotations = workspace_poses(hand, POSE_COUNT, seed=12)
    ik = inverse_kinematics(hand, positions, rotations)
    expected = positions[:, None, :] + np.einsum("nij,kj->nki", rotations, hand.contact_points)
    np.testing.assert_allclose(ik.contact_points, expected, atol=1e-15)
    tips = fingertip_positions(hand, ik.joint_angles)
    assert np.abs(tips - expected).max() < EXACT


def test_loop_residuals_vanish_on_every_ik_solution(hand):
    positions, rotations = workspace_poses(hand, POSE_COUNT, seed=13)
    ik = inverse_kinematics(hand, positions, rotations)
    assert np.abs(loop_residual(hand, ik.joint_angles)).max() < EXACT
    gaps = contact_constraint_residual(hand, ik.joint_angles, positions, rotations)
    assert gaps.shape == (POSE_COUNT, hand.finger_count, 3)
    assert np.abs(gaps).max() < EXACT


def test_loop_residual_of_the_paper_hand_is_three_object_radii_squared():
    hand = paper_hand()
    positions, rotations = workspace_poses(hand, 50, seed=14)
    tips = inverse_kinematics(hand, positions, rotations).contact_points
    i, j = np.triu_indices(3, k=1)
    radius = 0.75 / 2
    distances = np.sum((tips[:, i] - tips[:, j]) ** 2, axis=-1)
    np.testing.assert_allclose(distances, 3 * radius**2, atol=1e-12)


def test_loop_residuals_detect_a_broken_loop():
    hand = paper_hand()
    positions, rotations = workspace_poses(hand, 20, seed=15)
    angles = inverse_kinematics(hand, positions, rotations).joint_angles.copy()
    angles[:, 2] += 1e-3  # bend finger 1's distal joint: its tip leaves the contact
    assert np.all(np.abs(loop_residual(hand, angles)).max(axis=1) > 1e-5)
    gaps = contact_constraint_residual(hand, angles, positions, rotations)
    assert np.all(np.linalg.norm(gaps[:, 0], axis=1) > 1e-5)
    assert np.abs(gaps[:, 1:]).max() < EXACT


def test_grasps_are_in_the_assembly_mode(hand):
    positions, rotations = workspace_poses(hand, POSE_COUNT, seed=16)
    theta = inverse_kinematics(hand, positions, rotations).joint_angles.reshape(
        POSE_COUNT, hand.finger_count, 3
    )
    azimuths = urs_geometry(hand).azimuths
    offset = np.angle(np.exp(1j * (theta[..., 0] - azimuths)))
    assert np.all(np.abs(offset) <= 0.5 * np.pi)  # finger plane within pi/2 of its base
    assert np.all((theta[..., 1] >= 0) & (theta[..., 1] <= np.pi))
    assert np.all((theta[..., 2] > 0) & (theta[..., 2] < np.pi))  # curled toward the object


def test_home_grasp_is_symmetric():
    hand = paper_hand()
    ik = inverse_kinematics(hand, [0.0, 0.0, 1.15], np.eye(3))
    theta = ik.joint_angles.reshape(3, 3)
    np.testing.assert_allclose(theta[:, 0], urs_geometry(hand).azimuths, atol=1e-12)
    np.testing.assert_allclose(theta[:, 1:], np.broadcast_to(theta[0, 1:], (3, 2)), atol=1e-12)


def central_difference_jacobians(hand, angles, step):
    """(N, n, 3, 3) d tip_k / d theta_kj by central differences of Pinocchio's FK."""
    n = hand.finger_count
    jacobians = np.empty((len(angles), n, 3, 3))
    for j in range(3):
        delta = np.zeros(hand.joint_count)
        delta[j::3] = step  # joint j of every finger at once: fingers are independent chains
        plus = fingertip_positions(hand, angles + delta)
        minus = fingertip_positions(hand, angles - delta)
        jacobians[..., j] = (plus - minus) / (2 * step)
    return jacobians


def test_fingertip_jacobians_match_central_differences(hand):
    positions, rotations = workspace_poses(hand, 200, seed=17)
    angles = inverse_kinematics(hand, positions, rotations).joint_angles
    jacobians, tips = fingertip_jacobians(hand, angles)
    assert jacobians.shape == (200, hand.finger_count, 3, 3)
    np.testing.assert_allclose(tips, fingertip_positions(hand, angles), atol=1e-15)
    step = 1e-5
    numeric = central_difference_jacobians(hand, angles, step)
    # Truncation: |d^3 tip / d theta^3| <= R, the finger's reach (<= 2 here), so the central
    # difference errs by at most R h^2 / 6 ~ 3e-11; round-off: tips of size <= 3 carry about
    # 1e-15 of error, divided by 2 h gives ~1e-10. 1e-9 leaves a margin of about 7.
    assert np.abs(numeric - jacobians).max() < 1e-9
    # A Jacobian that is wrong by a sign or a column would fail by order 1.
    assert np.abs(numeric[..., ::-1] - jacobians).max() > 1e-2


def test_closed_form_and_numeric_ik_agree_on_the_workspace(hand):
    positions, rotations = workspace_poses(hand, POSE_COUNT, seed=18)
    closed = inverse_kinematics(hand, positions, rotations, method="closed_form")
    numeric = inverse_kinematics(hand, positions, rotations, method="pinocchio")
    assert numeric.reachable.all()
    jacobians, _ = fingertip_jacobians(hand, closed.joint_angles)
    smallest = np.linalg.svd(jacobians, compute_uv=False)[..., -1]  # (N, n)
    # Newton stops at a fingertip error below 1e-13 and the closed form's is ~1e-15, so the
    # angles differ by at most (1e-13 + 1e-15) / sigma_min(J_k); doubled for round-off.
    allowed = np.repeat(2.2e-13 / smallest, 3, axis=1)
    difference = np.abs(numeric.joint_angles - closed.joint_angles)
    assert np.all(difference <= allowed)
    assert allowed.max() < 1e-9  # the sample keeps away from singular fingers


@pytest.mark.parametrize("joint_limits", [True, False])
def test_closed_form_and_numeric_ik_find_the_same_reachable_set(joint_limits):
    # Uniform poses over the position box: about 14 % reachable, so this also checks that
    # the numeric IK rejects what the closed form rejects.
    for name in ("paper", "four_fingers"):
        hand = HANDS[name]()
        positions, rotations = random_poses(hand, 3000, seed=19)
        closed = inverse_kinematics(hand, positions, rotations, joint_limits=joint_limits)
        numeric = inverse_kinematics(
            hand, positions, rotations, method="pinocchio", joint_limits=joint_limits
        )
        assert 200 < closed.reachable.sum() < 2800
        np.testing.assert_array_equal(
            numeric.finger_status == REACHED, closed.finger_status == REACHED
        )
        both = closed.reachable
        assert np.abs(numeric.joint_angles[both] - closed.joint_angles[both]).max() < 1e-9


def test_joint_limits_shrink_the_workspace():
    hand = paper_hand()
    positions, rotations = random_poses(hand, 4000, seed=20)
    limited = inverse_kinematics(hand, positions, rotations).reachable
    free = inverse_kinematics(hand, positions, rotations, joint_limits=False).reachable
    assert np.all(free[limited])
    assert free.sum() > limited.sum()


def test_unreachable_poses_are_marked_not_raised():
    hand = paper_hand()
    positions = np.array([[0.0, 0.0, 1.15], [0.0, 0.0, 5.0], [0.0, 0.0, -0.5], [3.0, 0, 1]])
    rotations = np.broadcast_to(np.eye(3), (4, 3, 3))
    for method, far in (("closed_form", OUT_OF_REACH), ("pinocchio", NO_CONVERGENCE)):
        ik = inverse_kinematics(hand, positions, rotations, method=method)
        np.testing.assert_array_equal(ik.reachable, [True, False, False, False])
        assert np.all(ik.finger_status[1] == far)
        assert np.all(ik.finger_status[2] == BELOW_PALM)
        assert np.all(np.isnan(ik.joint_angles[1:3]))
        assert np.isfinite(ik.joint_angles[0]).all()
    reasons = ik.failures(1, tuple(f.name for f in hand.fingers))
    assert len(reasons) == 3 and reasons[0].startswith("finger1 ")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_pose_values_are_rejected(bad):
    hand = paper_hand()
    with pytest.raises(InvalidInput, match="NaN or infinite") as info:
        inverse_kinematics(hand, [0.0, bad, 1.0], np.eye(3))
    assert info.value.name == "position"
    rotation = np.eye(3)
    rotation[1, 2] = bad
    with pytest.raises(InvalidInput, match="NaN or infinite"):
        inverse_kinematics(hand, [0.0, 0.0, 1.0], rotation)
    with pytest.raises(InvalidInput, match="NaN or infinite"):
        poses_to_transforms([0, 0, 1, 0, bad, 0])


@pytest.mark.parametrize(
    "rotation",
    [np.diag([1.0, 1.0, -1.0]), 1.01 * np.eye(3), np.array([[1, 0.1, 0], [0, 1, 0], [0, 0, 1]])],
)
def test_improper_rotations_are_rejected(rotation):
    with pytest.raises(InvalidInput, match="not a proper rotation"):
        check_rotations(rotation)
    with pytest.raises(InvalidInput, match="not a proper rotation"):
        inverse_kinematics(paper_hand(), [0.0, 0.0, 1.0], rotation)


def test_wrong_shapes_are_rejected_with_the_expected_shape():
    hand = paper_hand()
    with pytest.raises(InvalidInput, match=r"expected shape \(N, 3\)"):
        inverse_kinematics(hand, [0.0, 1.0], np.eye(3))
    with pytest.raises(InvalidInput, match="2 positions but 1 rotations"):
        inverse_kinematics(hand, np.zeros((2, 3)), np.eye(3)[None])
    with pytest.raises(InvalidInput, match="expected 'auto', 'closed_form' or 'pinocchio'"):
        inverse_kinematics(hand, [0.0, 0.0, 1.0], np.eye(3), method="newton")
    with pytest.raises(InvalidInput, match=r"expected shape \(N, 9\)"):
        fingertip_positions(hand, np.zeros(8))


def test_jacobian_columns_follow_velocity_indices_when_the_object_joint_comes_first():
    from parallelgrasp.model import generate_urdf, load_urdf

    # Pinocchio orders a link's child joints by name: this puts the free joint first, so a
    # finger joint's q index (after 7 coordinates) and v index (after 6) differ.
    hand = load_urdf(generate_urdf().replace('"object_joint"', '"a_object_joint"'))
    model = hand.model
    assert hand.q_indices[0] == 7 and model.idx_vs[model.getJointId(hand.joint_names[0])] == 6
    positions, rotations = workspace_poses(paper_hand(), 50, seed=21)
    ik = inverse_kinematics(hand, positions, rotations)
    jacobians, _ = fingertip_jacobians(hand, ik.joint_angles)
    numeric = central_difference_jacobians(hand, ik.joint_angles, 1e-5)
    assert np.abs(numeric - jacobians).max() < 1e-9  # tolerance as in the test above
    numeric_ik = inverse_kinematics(hand, positions, rotations, method="pinocchio")
    assert numeric_ik.reachable.all()
    assert np.abs(numeric_ik.joint_angles - ik.joint_angles).max() < 1e-9
    gaps = contact_constraint_residual(hand, ik.joint_angles, positions, rotations)
    assert np.abs(gaps).max() < EXACT


def test_one_method_vocabulary_resolves_auto_per_hand():
    from parallelgrasp.model import default_model_path, load_hand

    paper = paper_hand()
    tilted = load_hand(default_model_path().parent / "tilted_hand.urdf.xacro")
    assert METHODS == ("auto", "closed_form", "pinocchio")
    assert resolve_method(paper, "auto") == "closed_form"
    assert resolve_method(tilted, "auto") == "pinocchio"  # no closed form
    for name in ("closed_form", "pinocchio"):
        assert resolve_method(paper, name) == name
    for name in ("numeric", "Pinocchio", ""):
        with pytest.raises(InvalidInput, match=f"or 'pinocchio', got {name!r}") as info:
            resolve_method(paper, name)
        assert info.value.name == "method"
    positions, rotations = workspace_poses(paper, 20, seed=22)
    auto = inverse_kinematics(paper, positions, rotations, method="auto")
    closed = inverse_kinematics(paper, positions, rotations, method="closed_form")
    np.testing.assert_array_equal(auto.joint_angles, closed.joint_angles)
    np.testing.assert_array_equal(
        fingertip_positions(paper, closed.joint_angles, "auto"),
        fingertip_positions(paper, closed.joint_angles, "closed_form"),
    )
