"""The screw Jacobian J^T of eq. (3): Pinocchio frame Jacobians against the closed form (12)."""

import numpy as np
import pytest

from parallelgrasp import screws
from parallelgrasp.errors import InvalidInput
from parallelgrasp.kinematics import fingertip_jacobians, inverse_kinematics
from parallelgrasp.screws import (
    SINGULAR_CONDITION,
    finger_forces,
    screw_jacobian,
    screws_from_jacobians,
)
from parallelgrasp.workspace import make_slice, reachable_grasps

from .builders import paper_hand, variant_hand, workspace_poses

HANDS = {
    "paper": paper_hand,
    "four_fingers": lambda: variant_hand(finger_count=4, palm_diameter=2.4, distal_length=0.8),
    "five_fingers": lambda: variant_hand(finger_count=5, proximal_length=1.2),
}
POSE_COUNT = 1000


@pytest.fixture(params=sorted(HANDS))
def grasps(request):
    hand = HANDS[request.param]()
    positions, rotations = workspace_poses(hand, POSE_COUNT, seed=31)
    ik = inverse_kinematics(hand, positions, rotations)
    assert ik.reachable.all()
    return hand, ik


def test_pinocchio_and_closed_form_screws_agree(grasps):
    hand, ik = grasps
    pinocchio, singular_pin = screw_jacobian(hand, ik.joint_angles, "pinocchio")
    closed, singular_closed = screw_jacobian(hand, ik.joint_angles, "closed_form")
    assert pinocchio.shape == (POSE_COUNT, 6, hand.joint_count)
    assert not singular_pin.any() and not singular_closed.any()
    # Both are O(1)-conditioned inversions of order-1 numbers: round-off ~1e-13 at most.
    assert np.abs(pinocchio - closed).max() < 1e-9
    assert np.abs(closed).max() > 1.0  # not a comparison of zeros


def test_force_columns_are_the_inverse_transpose_of_the_fingertip_jacobians(grasps):
    hand, ik = grasps
    screws, _ = screw_jacobian(hand, ik.joint_angles, "closed_form")
    jacobians, _ = fingertip_jacobians(hand, ik.joint_angles)
    n = hand.finger_count
    forces = screws[:, :3, :].reshape(POSE_COUNT, 3, n, 3).transpose(0, 2, 1, 3)  # (N, n, 3, 3)
    # J_k^T f_kj = e_j: a unit torque at joint j alone, the other joints' twists do no work.
    products = np.einsum("nkij,nkil->nkjl", jacobians, forces)
    assert np.abs(products - np.eye(3)).max() < 1e-9


def test_moments_are_taken_about_the_palm_origin(grasps):
    hand, ik = grasps
    screws, _ = screw_jacobian(hand, ik.joint_angles, "pinocchio")
    n = hand.finger_count
    points = np.repeat(ik.contact_points, 3, axis=1)  # (N, m, 3): contact of each column
    forces = screws[:, :3, :].transpose(0, 2, 1)
    moments = screws[:, 3:, :].transpose(0, 2, 1)
    assert np.abs(moments - np.cross(points, forces)).max() < 1e-9
    assert points.shape[1] == 3 * n


def test_screws_of_the_paper_home_grasp_follow_eq_12():
    hand = paper_hand()
    ik = inverse_kinematics(hand, [0.0, 0.0, 1.15], np.eye(3))
    screws, _ = screw_jacobian(hand, ik.joint_angles, "pinocchio")
    theta1, theta2, theta3 = ik.joint_angles[0, :3]
    l, d = 1.0, 0.667
    w = l * np.cos(theta2) + d * np.cos(theta2 + theta3)
    # Finger 1 at azimuth 0: z_1 = (sin theta_1, -cos theta_1, 0) = (0, -1, 0) and
    # $_11 = -1/w (z_1, c_1 x z_1), eq. (12), written out by hand.
    contact = np.array([0.375, 0.0, 1.15])
    axis = np.array([np.sin(theta1), -np.cos(theta1), 0.0])
    expected = -np.concatenate([axis, np.cross(contact, axis)]) / w
    np.testing.assert_allclose(screws[0, :, 0], expected, atol=1e-12)
    # The base torque pushes the contact sideways only: no radial or vertical force.
    assert abs(screws[0, 0, 0]) < 1e-12 and abs(screws[0, 2, 0]) < 1e-12


def singular_angles(hand, finger, theta3=0.0, w_zero=False):
    """Home-grasp angles with one finger straightened (theta_3 = 0) or its tip on its
    first joint's axis (w = 0)."""
    angles = inverse_kinematics(hand, [0.0, 0.0, 1.15], np.eye(3)).joint_angles.copy()
    columns = slice(3 * finger, 3 * finger + 3)
    theta = angles[0, columns]
    if w_zero:
        l, d = 1.0, 0.667
        theta[2] = 2.0
        # l cos t2 + d cos(t2 + t3) = 0: solve for t2 with t3 = 2.
        theta[1] = np.arctan2(l + d * np.cos(theta[2]), d * np.sin(theta[2]))
    else:
        theta[2] = theta3
    angles[0, columns] = theta
    return angles


@pytest.mark.parametrize("method", ["pinocchio", "closed_form"])
@pytest.mark.parametrize("case", ["theta3_zero", "w_zero"])
def test_singular_fingers_are_flagged_and_their_columns_are_nan(method, case):
    hand = paper_hand()
    angles = singular_angles(hand, finger=1, w_zero=case == "w_zero")
    if case == "w_zero":
        tips, _ = fingertip_jacobians(hand, angles)
        assert abs(np.linalg.det(tips[0, 1])) < 1e-12  # the construction is singular
    regular = inverse_kinematics(hand, [0.0, 0.0, 1.15], np.eye(3)).joint_angles
    screws, singular = screw_jacobian(hand, np.vstack([regular, angles]), method)
    np.testing.assert_array_equal(singular, [False, True])
    assert np.isnan(screws[1, :, 3:6]).all()
    assert np.isfinite(screws[1, :, :3]).all() and np.isfinite(screws[1, :, 6:]).all()
    assert np.isfinite(screws[0]).all()


def test_nearly_straight_finger_is_not_singular_but_has_large_forces():
    hand = paper_hand()
    angles = singular_angles(hand, finger=0, theta3=1e-6)
    pinocchio, singular = screw_jacobian(hand, angles, "pinocchio")
    closed, _ = screw_jacobian(hand, angles, "closed_form")
    assert not singular.any()
    assert np.abs(pinocchio[0, :3, 1:3]).max() > 1e5  # 1 / (l d sin theta_3)
    # Relative agreement: the inversion's condition number is ~1e6 here.
    np.testing.assert_allclose(pinocchio, closed, rtol=1e-6, atol=1e-6)


def numpy_finger_forces(jacobians):
    """The reference of :func:`finger_forces`: numpy's SVD condition number and LU inverse."""
    singular = np.linalg.cond(jacobians) > SINGULAR_CONDITION
    safe = np.where(singular[..., None, None], np.eye(3), jacobians)
    return np.where(singular[..., None, None], np.nan, np.linalg.inv(safe)), singular


def assert_forces_match_numpy(jacobians):
    forces, singular = finger_forces(jacobians)
    expected, expected_singular = numpy_finger_forces(jacobians)
    np.testing.assert_array_equal(singular, expected_singular)
    assert np.isnan(forces[singular]).all()
    regular = ~singular
    condition = np.linalg.cond(jacobians[regular])
    size = np.linalg.norm(expected[regular], 2, axis=(-2, -1))
    # The compiled inverse is within (1e-12 + ~9 eps cond_2) |J^-1|_2 of J^-1 (its residual
    # bound, see screws._RESIDUAL) or is numpy's own; numpy's LU inverse is within a few
    # eps cond_2 |J^-1|_2 of it. 32 eps covers both constants.
    tolerance = (1e-12 + 32 * np.finfo(float).eps * condition) * size
    error = np.abs(forces[regular] - expected[regular]).max(axis=(-2, -1))
    assert np.all(error <= tolerance)
    return singular, condition


def test_compiled_finger_forces_match_numpy_on_grasps_and_straightened_fingers():
    hand = paper_hand()
    _, grasps = reachable_grasps(hand, make_slice(hand, "orientation", 31).poses, "pinocchio")
    # The same grasps with every finger straightened toward theta_3 = 0: cond_2 grows like
    # 1 / theta_3, from the grasps' own (below 1e3) across SINGULAR_CONDITION.
    rng = np.random.default_rng(7)
    straightened = grasps.joint_angles.copy()
    theta3 = 10.0 ** rng.uniform(-14.0, -1.0, straightened[:, 2::3].shape)
    theta3[::17] = 0.0
    straightened[:, 2::3] = theta3
    jacobians = np.concatenate(
        [grasps.jacobians[:, :, :3], fingertip_jacobians(hand, straightened)[0]]
    )
    singular, condition = assert_forces_match_numpy(jacobians)
    assert singular.sum() > 100 and (condition > 1e8).sum() > 100  # both sides well sampled


def test_compiled_finger_forces_match_numpy_on_nearly_rank_one_matrices():
    # Two small singular values: an adjugate inverse loses accuracy, which its residual shows.
    rng = np.random.default_rng(11)
    count = 4000
    u = np.linalg.qr(rng.normal(size=(count, 3, 3)))[0]
    v = np.linalg.qr(rng.normal(size=(count, 3, 3)))[0]
    values = np.sort(10.0 ** rng.uniform(-12.0, 0.0, (count, 3)), axis=1)[:, ::-1]
    values[:, 0] = 1.0
    singular, _ = assert_forces_match_numpy((u * values[:, None, :]) @ v)
    assert 0 < singular.sum() < count


def test_the_adjugate_settles_only_fingers_it_proves_regular():
    # diag(1, 1, sigma): cond_2 = 1 / sigma across SINGULAR_CONDITION; the compiled kernel's
    # bound |J|_F |X|_F = sqrt(2 + sigma^2) sqrt(2 + sigma^-2) ~ 1.41 / sigma settles the first
    # alone, the others go to numpy's SVD condition number (and the last two are singular).
    sigma = np.array([2e-10, 1.1e-10, 0.9e-10, 0.5e-10])
    jacobians = np.zeros((len(sigma), 3, 3))
    jacobians[:, 0, 0] = jacobians[:, 1, 1] = 1.0
    jacobians[:, 2, 2] = sigma
    singular, _ = assert_forces_match_numpy(jacobians[None])
    np.testing.assert_array_equal(singular[0], [False, False, True, True])
    inverses, settled = np.empty_like(jacobians), np.ones(len(sigma), dtype=bool)
    screws._adjugate_inverses(
        jacobians, screws._RESIDUAL, screws._SURELY_REGULAR, inverses, settled
    )
    np.testing.assert_array_equal(settled, [True, False, False, False])


def test_finger_forces_of_a_nan_jacobian_are_nan_and_singular():
    jacobians = np.stack([np.eye(3), np.full((3, 3), np.nan)])[None]
    forces, singular = finger_forces(jacobians)
    np.testing.assert_array_equal(singular, [[False, True]])
    np.testing.assert_array_equal(forces[0, 0], np.eye(3))
    assert np.isnan(forces[0, 1]).all()


def test_bad_arguments_are_rejected():
    hand = paper_hand()
    with pytest.raises(InvalidInput, match="expected 'auto', 'closed_form' or 'pinocchio'"):
        screw_jacobian(hand, np.zeros(9), "numeric")
    with pytest.raises(InvalidInput, match=r"expected shape \(N, 9\)"):
        screw_jacobian(hand, np.zeros((2, 6)))
    with pytest.raises(InvalidInput, match="NaN or infinite"):
        screw_jacobian(hand, np.full(9, np.nan))
    with pytest.raises(InvalidInput, match="needs 3 joints per finger, got 2"):
        screws_from_jacobians(np.ones((1, 3, 3, 2)), np.zeros((1, 3, 3)))
