"""Statics with springs and cable underactuation (eqs. 3-8, 13), checked independently."""

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from parallelgrasp.errors import InvalidInput, InvalidParameter, UnknownParameter
from parallelgrasp.kinematics import inverse_kinematics, rotation_matrices
from parallelgrasp.screws import screw_jacobian
from parallelgrasp.statics import (
    PAPER_LOAD,
    SINGULAR_CONDITION,
    Design,
    Load,
    hand_design,
    solve_problem,
    solve_statics,
)

from .builders import paper_hand, workspace_poses

COUNT = 300
# A reported solution comes from a solve with cond(J_a^T) <= 1e6 (statics.SINGULAR_CONDITION):
# its residual is at most ~1e-16 * 1e6 * |F_ext|, 1e-10 for the unit loads used here.
EQUILIBRIUM = 1e-9


def random_design(hand, rng):
    return Design(
        stiffness=np.tile([0.0, rng.uniform(0.1, 3.0), rng.uniform(0.1, 3.0)], 3),
        rest_angles=np.tile([0.0, rng.uniform(0, 1.0), rng.uniform(0, 1.0)], 3),
        ratio=rng.uniform(0.3, 3.0),
        friction=rng.uniform(0.2, 1.5),
    )


def solve(hand, positions, rotations, design=None, load=PAPER_LOAD, method="pinocchio"):
    ik = inverse_kinematics(hand, positions, rotations)
    screws, _ = screw_jacobian(hand, ik.joint_angles, method)
    result = solve_statics(
        hand, ik.joint_angles, screws, positions, ik.contact_points, design, load
    )
    return ik, result


@pytest.fixture(scope="module")
def grasps():
    hand = paper_hand()
    positions, rotations = workspace_poses(hand, COUNT, seed=51)
    return hand, positions, rotations


@pytest.mark.parametrize("point", ["object", "palm"])
def test_equilibrium_holds_wherever_a_solution_is_reported(grasps, point):
    hand, positions, rotations = grasps
    rng = np.random.default_rng(52)
    for _ in range(3):
        load = Load(rng.normal(size=6) / np.sqrt(6), point)
        _, result = solve(hand, positions, rotations, random_design(hand, rng), load)
        ok = ~result.singular
        assert ok.sum() > 0.9 * COUNT
        assert np.all(result.equilibrium_residual()[ok] < EQUILIBRIUM)
        # The same check written out: J^T tau + F_ext, moments about the palm origin.
        wrench = np.einsum("nij,nj->ni", result.screws, result.joint_torques)
        assert np.abs(wrench + result.external_wrench)[ok].max() < EQUILIBRIUM
        assert np.all(np.isnan(result.actuation_torques[~ok]))
        assert np.isfinite(result.actuation_torques[ok]).all()


def test_fingertip_wrenches_sum_to_the_object_wrench(grasps):
    hand, positions, rotations = grasps
    ik, result = solve(hand, positions, rotations)
    contacts = positions[:, None] + np.einsum("nij,kj->nki", rotations, hand.contact_points)
    forces = result.fingertip_forces
    total = np.concatenate([forces.sum(axis=1), np.cross(contacts, forces).sum(axis=1)], axis=1)
    # The fingers' wrench balances the load, whose moment about the palm is p x f.
    external = np.concatenate(
        [np.tile([0.0, 0, -1], (COUNT, 1)), np.cross(positions, [0, 0, -1])], 1
    )
    assert np.abs(total + external).max() < EQUILIBRIUM
    assert np.all(result.fingertip_wrench_residual() < EQUILIBRIUM)


def fingertip_jacobian(model, data, frame_id, q, columns):
    """(3, 3) fingertip linear Jacobian in palm axes, straight from Pinocchio."""
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jacobian = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
    return jacobian[:3, columns]


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def grasp_matrix_statics(hand, joint_angles, position, rotation, design, load):
    """The classical formulation, solved for fingertip forces f and actuator efforts e.

    G f = -F_ext with G = [I ... I; [c_1]x ... [c_n]x] from the contact points, and the hand
    Jacobian J_h = diag(J_1, ..., J_n) mapping the contact forces to joint torques:
    J_h^T f = tau = C e - K (theta - delta). One square linear system in (f, e).
    """
    model, data = hand.model, hand.model.createData()
    n, m = hand.finger_count, hand.joint_count
    q = pin.neutral(model)
    q[hand.q_indices] = joint_angles
    contacts = position[:, None] + rotation @ hand.contact_points.T  # (3, n), palm frame
    grasp = np.hstack([np.vstack([np.eye(3), skew(contacts[:, k])]) for k in range(n)])
    hand_jacobian = np.zeros((3 * n, m))
    for k, finger in enumerate(hand.fingers):
        columns = [model.idx_vs[model.getJointId(name)] for name in finger.joint_names]
        block = fingertip_jacobian(model, data, int(hand.tip_frame_ids[k]), q, columns)
        hand_jacobian[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = block
    coupling = hand.coupling_matrix(design.ratio)
    actuators = coupling.shape[1]
    external = load.wrench.copy()
    if load.point == "object":
        external[3:] += np.cross(position, external[:3])
    springs = -design.stiffness * (joint_angles - design.rest_angles)
    system = np.block([[grasp, np.zeros((6, actuators))], [hand_jacobian.T, -coupling]])
    solution = np.linalg.solve(system, np.concatenate([-external, springs]))
    forces, efforts = solution[: 3 * n].reshape(n, 3), solution[3 * n :]
    return forces, efforts, coupling @ efforts + springs, np.linalg.cond(system)


@pytest.mark.parametrize("point", ["object", "palm"])
def test_grasp_matrix_formulation_gives_the_same_forces(grasps, point):
    hand, positions, rotations = grasps
    rng = np.random.default_rng(53)
    design = random_design(hand, rng)
    load = Load(rng.normal(size=6), point)
    ik, result = solve(hand, positions, rotations, design, load)
    checked = 0
    for i in range(0, COUNT, 3):
        if result.singular[i]:
            continue
        forces, efforts, torques, condition = grasp_matrix_statics(
            hand, ik.joint_angles[i], positions[i], rotations[i], design, load
        )
        scale = 1.0 + np.abs(forces).max() + np.abs(efforts).max()
        # Two backward-stable solves of systems conditioned below 1e6 (checked) agree to
        # about 1e-16 * cond * scale; 1e-9 relative leaves a margin of 10 at the worst.
        assert condition < 1e6
        np.testing.assert_allclose(result.fingertip_forces[i], forces, atol=1e-9 * scale)
        np.testing.assert_allclose(result.actuation_torques[i], efforts, atol=1e-9 * scale)
        np.testing.assert_allclose(result.joint_torques[i], torques, atol=1e-9 * scale)
        checked += 1
    assert checked > 90


def test_friction_cone_and_cable_tests_follow_the_forces(grasps):
    hand, positions, rotations = grasps
    _, result = solve(hand, positions, rotations)
    normals = positions[:, None] - result.contact_points
    normals /= np.linalg.norm(normals, axis=2, keepdims=True)
    normal = np.einsum("nki,nki->nk", normals, result.fingertip_forces)
    tangential = np.linalg.norm(result.fingertip_forces - normal[..., None] * normals, axis=2)
    np.testing.assert_allclose(result.normal_forces, normal, atol=1e-12)
    np.testing.assert_allclose(result.tangential_forces, tangential, atol=1e-12)
    cone = (normal > 0) & (tangential <= 0.7 * normal)
    np.testing.assert_array_equal(result.in_friction_cone, cone)
    cables = result.actuation_torques[:, 1::2] > 0
    np.testing.assert_array_equal(result.cable_positive, cables)
    np.testing.assert_array_equal(result.feasible, cone.all(1) & cables.all(1))
    assert 0 < result.feasible.sum() < COUNT  # both outcomes occur in the sample
    margin = result.friction_margin  # min_k (mu F_n - |F_t|) / |F_k|
    assert np.all(margin[cone.all(1)] >= 0) and np.all(cone.all(1)[margin > 0])
    assert (margin < 0).any()


def test_load_readings_agree_on_the_axis_and_differ_by_p_cross_f_elsewhere():
    hand = paper_hand()
    force = np.array([0.3, -0.2, -1.0])
    on_axis = np.array([[0.0, 0.0, z] for z in (0.8, 1.0, 1.15, 1.3)])
    rotations = np.broadcast_to(np.eye(3), (4, 3, 3))
    _, by_object = solve(hand, on_axis, rotations, load=Load(np.r_[0, 0, -1.0, 0, 0, 0]))
    _, by_palm = solve(hand, on_axis, rotations, load=Load(np.r_[0, 0, -1.0, 0, 0, 0], "palm"))
    np.testing.assert_array_equal(by_object.external_wrench, by_palm.external_wrench)
    np.testing.assert_allclose(by_object.actuation_torques, by_palm.actuation_torques, atol=1e-14)
    positions, rotations = workspace_poses(hand, 30, seed=54)
    moved = positions[np.linalg.norm(positions[:, :2], axis=1) > 0.05]
    rotations = rotations[np.linalg.norm(positions[:, :2], axis=1) > 0.05]
    load = np.r_[force, 0.1, 0.0, 0.2]
    _, by_object = solve(hand, moved, rotations, load=Load(load, "object"))
    _, by_palm = solve(hand, moved, rotations, load=Load(load, "palm"))
    difference = by_object.external_wrench - by_palm.external_wrench
    np.testing.assert_array_equal(difference[:, :3], 0.0)
    np.testing.assert_allclose(difference[:, 3:], np.cross(moved, force), atol=1e-15)
    assert np.abs(by_object.actuation_torques - by_palm.actuation_torques).max() > 1e-3
    for i in range(len(moved)):  # the palm reading of M + p x f is the object reading of M
        shifted = Load(np.r_[force, load[3:] + np.cross(moved[i], force)], "palm")
        _, same = solve(hand, moved[i : i + 1], rotations[i : i + 1], load=shifted)
        np.testing.assert_allclose(
            same.actuation_torques, by_object.actuation_torques[i : i + 1], atol=1e-12
        )


def stretched_pose(height):
    """A pose at which finger 1 is straight (theta_3 = 0): its contact is l + d from a_1."""
    reach = 1.0 + 0.667
    return np.array([1.0 - np.sqrt(reach**2 - height**2) - 0.375, 0.0, height])


def reach_pose(theta3, height=1.0):
    """A pose at which finger 1's elbow angle is theta_3 (0: straight), R = I."""
    l, d = 1.0, 0.667
    reach = np.sqrt(l**2 + d**2 + 2 * l * d * np.cos(theta3))
    return np.array([1.0 - np.sqrt(reach**2 - height**2) - 0.375, 0.0, height])


def conditions(result):
    """cond_2 of each grasp's equilibrium matrix A (an SVD: the definition, computed apart).

    inf where A is not finite (a finger whose Jacobian does not exist).
    """
    matrix = result.problem.equality_system()[0]
    finite = np.isfinite(matrix).all(axis=(1, 2))
    cond = np.full(len(matrix), np.inf)
    cond[finite] = np.linalg.cond(matrix[finite])
    return cond


@pytest.mark.parametrize("method", ["pinocchio", "closed_form"])
def test_straight_finger_is_singular_exactly_where_the_equilibrium_matrix_is(method):
    hand = paper_hand()
    positions = np.array([stretched_pose(z) for z in (0.5, 1.0, 1.3)] + [[0, 0, 1.15]])
    rotations = np.broadcast_to(np.eye(3), (4, 3, 3))
    ik, result = solve(hand, positions, rotations, method=method)
    assert ik.reachable.all()
    assert np.all(np.abs(ik.joint_angles[:3, 2]) < 1e-7)  # arccos near 1: theta_3 ~ 1e-8
    np.testing.assert_array_equal(result.singular, ~(conditions(result) <= SINGULAR_CONDITION))
    conic = solve_problem(result.problem, "conic")
    np.testing.assert_array_equal(conic.singular, result.singular)
    assert not result.feasible[result.singular].any()
    assert np.isnan(result.fingertip_forces[result.singular]).all()
    regular = ~result.singular
    assert np.isfinite(result.actuation_torques[regular]).all()
    assert matrix_residual(result)[regular].max() < 1e-12  # A x - b: cond(A) <= 1e6, |b| ~ 1


def matrix_residual(result):
    """``(N,)`` max |A [lambda; e] - b| of a result, from the problem's own matrices."""
    matrix, rhs = result.problem.equality_system()
    q = result.problem.components
    x = np.concatenate(
        [result.contact_wrenches[..., :q].reshape(len(rhs), -1), result.efforts], axis=1
    )
    return np.abs(np.einsum("nij,nj->ni", matrix, x) - rhs).max(axis=1)


def test_square_and_conic_agree_on_singular_toward_a_straightened_finger():
    """A sweep of theta_3 from 2e-6 to 2.5e-5 (where it was seen), then across 0 to 1e-2."""
    hand = paper_hand()
    thetas = np.r_[np.geomspace(2e-6, 2.5e-5, 200), np.geomspace(1e-9, 1e-2, 200)]
    positions = np.array([reach_pose(theta) for theta in thetas])
    rotations = np.broadcast_to(np.eye(3), (len(thetas), 3, 3))
    ik, square = solve(hand, positions, rotations, method="closed_form")
    assert ik.reachable.all()
    conic = solve_problem(square.problem, "conic")
    assert square.solver == "square" and conic.solver == "conic"
    np.testing.assert_array_equal(square.singular, conic.singular)
    np.testing.assert_array_equal(
        np.isfinite(square.actuation_torques), np.isfinite(conic.actuation_torques)
    )
    cond = conditions(square)
    np.testing.assert_array_equal(square.singular, ~(cond <= SINGULAR_CONDITION))
    # the threshold is crossed inside the sweep: both sides are exercised
    assert square.singular.any() and (~square.singular).any()
    regular = ~square.singular
    np.testing.assert_allclose(
        square.actuation_torques[regular], conic.actuation_torques[regular], rtol=1e-9, atol=1e-9
    )


def find_actuation_singularity(hand):
    """Bisect between two grasps of the position slice whose det(J_a^T) differ in sign."""

    def det_ja(x):
        position = np.array([[x, 0.0, 0.0]])
        _, result = solve(hand, position, np.eye(3)[None])
        return result.det_ja[0], result

    lo, hi = -0.65, -0.60  # object on the palm, p = (x, 0, 0): det(J_a^T) < 0, then > 0
    sign = np.sign(det_ja(lo)[0])
    assert sign == -np.sign(det_ja(hi)[0])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if np.sign(det_ja(mid)[0]) == sign:
            lo = mid
        else:
            hi = mid
    return lo, hi


def test_actuation_singularity_is_detected_and_never_feasible():
    hand = paper_hand()
    lo, hi = find_actuation_singularity(hand)
    positions = np.array([[x, 0.0, 0.0] for x in (lo, hi, lo - 0.01, hi + 0.01)])
    rotations = np.broadcast_to(np.eye(3), (4, 3, 3))
    ik, result = solve(hand, positions, rotations)
    np.testing.assert_array_equal(result.singular, [True, True, False, False])
    assert not result.feasible[:2].any()
    assert np.all(np.abs(result.det_ja[:2]) < 1e-9)  # no finger is singular: det is reported
    assert np.isfinite(ik.joint_angles[:2]).all()
    np.testing.assert_array_equal(screw_jacobian(hand, ik.joint_angles)[1], False)


def test_degenerate_screws_are_singular():
    hand = paper_hand()
    positions, rotations = workspace_poses(hand, 4, seed=55)
    ik = inverse_kinematics(hand, positions, rotations)
    screws, _ = screw_jacobian(hand, ik.joint_angles)
    screws[1, :, 4] = screws[1, :, 3]  # finger 2's force block has two equal columns
    screws[2, :, 1] = 1e3 * screws[2, :, 2]  # finger 1's block: two parallel columns
    result = solve_statics(hand, ik.joint_angles, screws, positions, ik.contact_points)
    assert result.singular[1:3].all() and not result.feasible[1:3].any()
    assert np.isnan(result.actuation_torques[1:3]).all()
    assert not result.singular[0] and np.isfinite(result.actuation_torques[0]).all()


def permute(values, shift):
    """Finger k's row goes to finger k + shift."""
    return np.roll(values, shift, axis=0)


# What the property below exercised, counted over one run of its examples.
ROTATION_EXAMPLES = 80
exercised = {"examples": 0, "reached": 0, "regular": 0, "away_from_a_boundary": 0}


@settings(max_examples=ROTATION_EXAMPLES, deadline=None)
@given(
    x=st.floats(-0.8, 0.8),  # about 60 % of this box is reachable, a third of that feasible
    y=st.floats(-0.8, 0.8),
    z=st.floats(0.0, 1.7),
    turns=st.sampled_from([1, 2]),
    point=st.sampled_from(["object", "palm"]),
)
def rotating_a_position_pose_permutes_the_fingers(x, y, z, turns, point):
    hand = paper_hand()
    angle = turns * 2 * np.pi / 3
    turn = rotation_matrices([angle], [0.0], [0.0])[0]
    positions = np.array([[x, y, z], turn @ [x, y, z]])
    rotations = np.broadcast_to(np.eye(3), (2, 3, 3))  # the position slice: R = I
    ik = inverse_kinematics(hand, positions, rotations)
    status = ik.finger_status
    np.testing.assert_array_equal(status[1], permute(status[0], turns))
    exercised["examples"] += 1
    assert ik.reachable[0] == ik.reachable[1]
    if not ik.reachable[0]:
        return  # the finger statuses above are the whole property here; counted below
    exercised["reached"] += 1
    _, result = solve(hand, positions, rotations, load=Load(PAPER_LOAD.wrench, point))
    theta = ik.joint_angles.reshape(2, 3, 3)
    expected = permute(theta[0], turns)
    expected[:, 0] += angle
    difference = np.angle(np.exp(1j * (theta[1] - expected)))
    assert np.abs(difference).max() < 1e-9
    assert result.singular[0] == result.singular[1]
    if result.singular[0]:
        return
    exercised["regular"] += 1
    torques = result.actuation_torques.reshape(2, 3, 2)
    np.testing.assert_allclose(torques[1], permute(torques[0], turns), atol=1e-9)
    np.testing.assert_allclose(
        result.max_actuation_torque[1], result.max_actuation_torque[0], rtol=1e-9
    )
    # Feasibility is the same unless the pose sits within round-off of a boundary.
    margins = np.concatenate(
        [result.actuation_torques[:, 1::2], result.friction_margin[:, None]], axis=1
    )
    if np.abs(margins).min() > 1e-9:
        exercised["away_from_a_boundary"] += 1
        assert result.feasible[0] == result.feasible[1]


def test_rotating_a_position_pose_by_120_degrees_permutes_the_fingers():
    exercised.update(dict.fromkeys(exercised, 0))
    rotating_a_position_pose_permutes_the_fingers()
    # The property must have been tested on grasps, not only on poses the IK cannot reach:
    # at least a quarter of the examples reached and solved (about 60 % are reachable).
    assert exercised["examples"] >= ROTATION_EXAMPLES, exercised
    assert exercised["away_from_a_boundary"] >= ROTATION_EXAMPLES // 4, exercised


def test_design_defaults_are_the_models_eq_14():
    design = hand_design(paper_hand())
    assert design.describe() == {
        "K1": 0.0, "K2": 0.5, "K3": 2.0, "delta1": 0.0, "delta2": 0.0, "delta3": 0.0,
        "r": 1.0, "mu": 0.7,
    }  # fmt: skip
    changed = hand_design(paper_hand(), {"K2": 1.5, "delta3": 0.3, "r": 2.0, "mu": None})
    np.testing.assert_allclose(changed.stiffness, np.tile([0.0, 1.5, 2.0], 3))
    np.testing.assert_allclose(changed.rest_angles, np.tile([0.0, 0.0, 0.3], 3))
    assert changed.ratio == 2.0 and changed.friction == pytest.approx(0.7)


@pytest.mark.parametrize(
    ("overrides", "error", "pattern"),
    [
        ({"K2": -0.1}, InvalidParameter, "a stiffness must be >= 0"),
        ({"mu": 0.0}, InvalidParameter, "a friction coefficient must be positive"),
        ({"mu": -1.0}, InvalidParameter, "a friction coefficient must be positive"),
        ({"r": 0.0}, InvalidParameter, "a transmission ratio must be positive"),
        ({"ratio": -2.0}, InvalidParameter, "a transmission ratio must be positive"),
        ({"delta2": -0.1}, InvalidParameter, r"outside the joint limits \[0, 3.14"),
        ({"delta3": 3.5}, InvalidParameter, "outside the joint limits"),
        ({"delta1": 7.0}, InvalidParameter, "outside the joint limits"),
        ({"K2": float("nan")}, InvalidParameter, "not finite"),
        ({"K7": 1.0}, UnknownParameter, "unknown parameter 'K7'"),
    ],
)
def test_bad_designs_are_rejected(overrides, error, pattern):
    with pytest.raises(error, match=pattern):
        hand_design(paper_hand(), overrides)


@pytest.mark.parametrize(
    ("wrench", "point", "pattern"),
    [
        ([0, 0, np.nan, 0, 0, 0], "object", "NaN or infinite"),
        ([0, 0, -1, np.inf, 0, 0], "palm", "NaN or infinite"),
        ([0, 0, -1], "object", "expected 6 values"),
        ([0, 0, -1, 0, 0, 0], "centre", "expected 'object' or 'palm'"),
    ],
)
def test_bad_loads_are_rejected(wrench, point, pattern):
    with pytest.raises(InvalidInput, match=pattern):
        Load(np.array(wrench, dtype=float), point)


def test_bad_statics_arrays_are_rejected(grasps):
    hand, positions, rotations = grasps
    ik = inverse_kinematics(hand, positions[:2], rotations[:2])
    screws, _ = screw_jacobian(hand, ik.joint_angles)
    with pytest.raises(InvalidInput, match=r"expected shape \(2, 6, 9\)"):
        solve_statics(hand, ik.joint_angles, screws[:, :, :6], positions[:2], ik.contact_points)
    with pytest.raises(InvalidInput, match="NaN or infinite"):
        solve_statics(hand, np.full((2, 9), np.nan), screws, positions[:2], ik.contact_points)
