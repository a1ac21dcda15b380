"""Manipulation: the forward problem inverts the IK, paths stay feasible, motors replay them."""

import functools

import numpy as np
import pytest

from parallelgrasp import contact_constraint_residual, inverse_kinematics, loop_residual
from parallelgrasp.kinematics import euler_angles, rotation_matrices, transforms_to_poses
from parallelgrasp.manipulation import (
    ClosedLoop,
    Conditions,
    ForwardFailure,
    actuator_coordinates,
    evaluate_path,
    forward,
    map_graph,
    plan_on_map,
    plan_path,
    play_actuators,
    pose_distance,
    solve_loop,
    straight_path,
)
from parallelgrasp.manipulation.search import densify, edge_checker, polyline_length, shortcut
from parallelgrasp.workspace import make_slice, map_workspace

from .builders import paper_hand, random_reachable_poses, variant_hand
from .paths import check_path

HOME = np.array([0.0, 0.0, 1.15, 0.0, 0.0, 0.0])
HANDS = {
    "paper, cables": (lambda: paper_hand(), "cable"),
    "four fingers, cables": (lambda: variant_hand(finger_count=4), "cable"),
    "paper, a motor a joint": (lambda: paper_hand(), "full"),
}


def loop_of(hand, actuation="cable"):
    conditions = Conditions(actuation=actuation).for_hand(hand)
    return ClosedLoop(hand, conditions.actuators(hand)), conditions


# ---------------------------------------------------------------------------------------------
# actuator coordinates and the closed loop's equations


def test_actuator_coordinates_pair_with_the_efforts_by_virtual_work():
    # s = T^T theta for T of the model's transmissions: e . ds = (T e) . dtheta for every e
    hand = variant_hand(transmission_ratio=1.5)
    conditions = Conditions().for_hand(hand)
    actuation = conditions.actuators(hand)
    rng = np.random.default_rng(0)
    theta, dtheta = rng.uniform(0, 2, (2, hand.joint_count))
    efforts = rng.uniform(-1, 1, actuation.count)
    ds = actuator_coordinates(actuation, theta + dtheta) - actuator_coordinates(actuation, theta)
    assert efforts @ ds == pytest.approx((actuation.coupling @ efforts) @ dtheta, abs=1e-12)
    # the paper's reading, finger by finger: theta_k1 and theta_k2 + r theta_k3
    s = actuator_coordinates(actuation, theta).reshape(3, 2)
    by_finger = theta.reshape(3, 3)
    np.testing.assert_allclose(s[:, 0], by_finger[:, 0], atol=1e-15)
    np.testing.assert_allclose(s[:, 1], by_finger[:, 1] + 1.5 * by_finger[:, 2], atol=1e-15)
    full = Conditions(actuation="full").for_hand(hand).actuators(hand)
    np.testing.assert_array_equal(actuator_coordinates(full, theta), theta)


@pytest.mark.parametrize("name", HANDS)
def test_loop_jacobian_matches_finite_differences(name):
    make, actuation = HANDS[name]
    hand = make()
    loop, _ = loop_of(hand, actuation)
    p, r = random_reachable_poses(hand, 3, seed=2)
    ik = inverse_kinematics(hand, p, r)
    rng = np.random.default_rng(1)
    import pinocchio as pin

    for k in range(3):
        q = loop.configuration(ik.joint_angles[k] + 0.05, p[k], r[k])  # off the loop
        targets = rng.uniform(-1, 1, loop.actuation.count)
        residual, jacobian = loop.evaluate(q, targets)
        step = 1e-6
        numeric = np.empty_like(jacobian)
        for j in range(loop.model.nv):
            dv = np.zeros(loop.model.nv)
            dv[j] = step
            plus, _ = loop.evaluate(pin.integrate(loop.model, q, dv), targets)
            minus, _ = loop.evaluate(pin.integrate(loop.model, q, -dv), targets)
            numeric[:, j] = (plus - minus) / (2 * step)
        # The loop rows are expressed in the tip frame, which turns with q: away from the
        # loop (gap ~0.1) their exact derivative differs from Pinocchio's constraint
        # Jacobian by omega x gap. On the loop the two agree; here the gap bounds the term.
        gap = np.linalg.norm(residual[: loop.loop_rows].reshape(-1, 3), axis=1).max()
        assert np.abs(numeric - jacobian).max() < 5 * gap + 1e-6
        # the actuator rows are linear: exact up to the difference quotient's rounding
        rows = slice(loop.loop_rows, None)
        assert np.abs(numeric[rows] - jacobian[rows]).max() < 1e-8


def test_loop_jacobian_is_exact_on_the_loop():
    # on the loop (gap 0) the constraint Jacobian is the derivative of the residual: central
    # differences agree to O(step^2)
    import pinocchio as pin

    hand = paper_hand()
    loop, _ = loop_of(hand)
    p, r = random_reachable_poses(hand, 1, seed=4)
    ik = inverse_kinematics(hand, p, r)
    q = loop.configuration(ik.joint_angles[0], p[0], r[0])
    targets = actuator_coordinates(loop.actuation, ik.joint_angles)[0]
    residual, jacobian = loop.evaluate(q, targets)
    assert np.abs(residual).max() < 1e-12
    for j in range(loop.model.nv):
        dv = np.zeros(loop.model.nv)
        dv[j] = 1e-5
        plus, _ = loop.evaluate(pin.integrate(loop.model, q, dv), targets)
        minus, _ = loop.evaluate(pin.integrate(loop.model, q, -dv), targets)
        assert np.abs((plus - minus) / 2e-5 - jacobian[:, j]).max() < 1e-7


# ---------------------------------------------------------------------------------------------
# the forward problem


@pytest.mark.parametrize("name", HANDS)
def test_forward_inverts_the_ik_on_a_thousand_random_reachable_poses(name):
    make, actuation = HANDS[name]
    hand = make()
    loop, _ = loop_of(hand, actuation)
    count = 1000
    p, r = random_reachable_poses(hand, count, seed=3)
    ik = inverse_kinematics(hand, p, r)
    targets = actuator_coordinates(loop.actuation, ik.joint_angles)
    rng = np.random.default_rng(0)
    # Start from a neighbouring configuration (every joint angle and the position off by up
    # to 1e-3, a fraction of a path step): near a direct-kinematic singularity the same
    # actuator coordinates hold a second assembly of the object close by, and a far start may
    # find that one (test_a_far_start_may_find_another_assembly_that_also_solves).
    errors, residuals, angles = [], [], []
    for k in range(count):
        start = loop.configuration(
            ik.joint_angles[k] + rng.uniform(-1e-3, 1e-3, hand.joint_count),
            p[k] + rng.uniform(-1e-3, 1e-3, 3),
            r[k],
        )
        solution = solve_loop(loop, targets[k], start)
        errors.append(max(np.abs(solution.position - p[k]).max(),
                          np.abs(solution.rotation - r[k]).max()))  # fmt: skip
        residuals.append(solution.loop_residual)
        angles.append(solution.joint_angles)
    # 1e-10: the required bound; Newton ends at |F| <= 1e-12 and cond(J) is below 1e2 here
    assert max(errors) < 1e-10
    assert max(residuals) < 1e-10
    # the loop residual checked another way: the contact-pair distances of eq. (2)
    assert np.abs(loop_residual(hand, np.array(angles))).max() < 1e-10


def test_forward_loop_residual_agrees_with_the_kinematics_constraint_residual():
    hand = paper_hand()
    p, r = random_reachable_poses(hand, 5, seed=8)
    ik = inverse_kinematics(hand, p, r)
    actuation = Conditions().for_hand(hand).actuators(hand)
    for k in range(5):
        s = actuator_coordinates(actuation, ik.joint_angles[k])
        near = transforms_to_poses(p[k : k + 1] + 0.01, r[k : k + 1])[0]
        result = forward(hand, s, near=near)
        solution = result.solution
        gaps = contact_constraint_residual(
            hand, solution.joint_angles, solution.position, solution.rotation
        )
        assert np.linalg.norm(gaps, axis=-1).max() < 1e-10
        assert abs(np.linalg.norm(gaps, axis=-1).max() - solution.loop_residual) < 1e-14
        np.testing.assert_allclose(solution.actuator_positions, s, atol=0)
        assert result.statics.equilibrium_residual()[0] < 1e-9


def test_a_far_start_may_find_another_assembly_that_also_solves():
    # From the home grasp, the continuation reaches some poses' actuator coordinates on
    # another assembly of the object: a different pose whose loop and actuators still hold.
    hand = paper_hand()
    loop, conditions = loop_of(hand)
    p, r = random_reachable_poses(hand, 60, seed=1)
    ik = inverse_kinematics(hand, p, r)
    targets = actuator_coordinates(loop.actuation, ik.joint_angles)
    home = loop.configuration(inverse_kinematics(hand, HOME[None, :3], np.eye(3)[None])
                              .joint_angles[0], HOME[:3], np.eye(3))  # fmt: skip
    same = other = 0
    for k in range(60):
        try:
            solution = solve_loop(loop, targets[k], home)
        except ForwardFailure:
            continue
        assert solution.loop_residual < 1e-10 and solution.actuator_residual < 1e-10
        if np.abs(solution.position - p[k]).max() < 1e-9:
            same += 1
        else:
            other += 1
    assert same > 40 and other > 0


def test_forward_from_the_home_grasp_by_default():
    hand = paper_hand()
    pose = np.array([0.03, -0.02, 1.12, 0.05, 0.1, -0.08])
    path = evaluate_path(hand, pose[None])
    result = forward(hand, path.actuator_positions[0])
    np.testing.assert_allclose(result.solution.pose, pose, atol=1e-10)
    assert result.feasible and result.reasons == ()
    # the statics there are the statics of the IK grasp of that pose
    np.testing.assert_allclose(result.statics.efforts, path.statics.efforts, atol=1e-9)


def test_forward_starts_from_the_model_own_home_grasp():
    from parallelgrasp import load_hand
    from parallelgrasp.workspace import home_pose

    hand = load_hand("trifinger")  # its home grasp is far from the paper's (0, 0, 1.15)
    pose = home_pose(hand) + np.array([0.0025, 0.0, 0.0, 0.0, 0.0, 0.02])
    path = evaluate_path(hand, pose[None])
    result = forward(hand, path.actuator_positions[0])
    np.testing.assert_allclose(result.solution.pose, pose, atol=1e-10)


def test_forward_says_no_solution_or_singular():
    hand = paper_hand()
    with pytest.raises(ForwardFailure, match="no solution") as info:
        forward(hand, [0, 9, 2.1, 9, -2.1, 9])  # cables wound past any closed loop
    assert info.value.kind == "no solution"
    # a grasp where det J_a^T = 0 (the singular statics pose of test_cli): not isolated
    singular = evaluate_path(hand, np.array([[-0.625, 0, 0, 0, 0, 0]]))
    assert singular.reasons[0][0].startswith("singular configuration")
    with pytest.raises(ForwardFailure, match="singular Jacobian"):
        forward(hand, singular.actuator_positions[0], near=[-0.6, 0, 0.05, 0, 0, 0])


def test_forward_marks_a_solution_beyond_the_palm_as_not_feasible():
    hand = paper_hand()
    result = forward(hand, [0, 5, 2.1, 5, -2.1, 5])
    assert result.solution.loop_residual < 1e-10
    assert not result.feasible
    assert any("below the palm" in reason for reason in result.reasons)


# ---------------------------------------------------------------------------------------------
# paths


def test_straight_path_when_it_is_feasible():
    hand = paper_hand()
    goal = [0.05, 0.02, 1.1, 0.1, 0.2, -0.1]
    path = plan_path(hand, HOME, goal, steps=60)
    assert path.planner == "straight" and path.count == 61
    np.testing.assert_allclose(path.poses[[0, -1]], [HOME, goal], atol=0)
    lengths = check_path(hand, path)
    total = pose_distance(hand, HOME, goal)[0]
    # equal steps of the geodesic: each is the 60th of the whole (up to rounding)
    np.testing.assert_allclose(lengths, total / 60, rtol=1e-9)
    # efforts and margins are the statics' own
    assert np.all(path.max_torque == np.abs(path.actuation_torques).max(axis=1))
    assert np.all(path.friction_margin > 0)


def test_a_blocked_straight_path_names_the_region_and_the_sampling_search_goes_round():
    # two feasible samples of the 15^3 position map (R = I) whose straight path leaves the
    # feasible workspace: the roadmap finds a way round it
    hand = paper_hand()
    start, goal = [-0.6996, 0, 0.7144, 0, 0, 0], [0.3274, 0.1608, 0.2381, 0, 0, 0]
    straight = straight_path(hand, start, goal, steps=50)
    assert not straight.reached and straight.feasible[[0, -1]].all()
    assert "force out of cone" in straight.blocking_kinds()
    path = plan_path(hand, start, goal, steps=50, seed=0)
    assert path.planner == "sampling"
    np.testing.assert_allclose(path.poses[[0, -1]], [start, goal], atol=0)
    # edges are cut at the straight path's step: the 1e-9 slack is edge_poses' rounding
    check_path(hand, path, tolerance=1e-9 * path.step_bound + 1e-12)
    # the roadmap's path is shortcut: shorter than the search found it (1e-12: sums' rounding)
    assert path.path_length == pytest.approx(np.sum(path.step_lengths), abs=1e-12)
    assert path.path_length < path.raw_length - 1e-12


def test_shortcut_replaces_a_detour_by_the_straight_edge_where_it_holds():
    hand = paper_hand()
    conditions = Conditions().for_hand(hand)
    goal = HOME + [0.05, 0.02, -0.05, 0.1, 0.2, -0.1]
    detour = np.array([HOME, HOME + [0.08, 0, 0, 0, 0, 0], HOME + [0.08, 0.06, 0, 0, 0.1, 0], goal])
    bound = 0.02
    # a feasible polyline, its edges checked at the bound as the searches check theirs
    assert edge_checker(hand, detour, conditions, bound)([(0, 1), (1, 2), (2, 3)]).all()
    short = shortcut(hand, detour, conditions, bound)
    np.testing.assert_array_equal(short, detour[[0, 3]])  # the straight edge holds here
    assert polyline_length(hand, short) < polyline_length(hand, detour)


def test_a_shortcut_path_that_does_not_hold_falls_back_to_the_path_found(monkeypatch):
    # should the shortcut path's evaluation find a step that does not hold, the raw path is
    # returned: a stand-in shortcut through a pose whose forces leave their cones
    from parallelgrasp.manipulation import planner

    hand = paper_hand()
    conditions = Conditions().for_hand(hand)
    goal = HOME + [0.05, 0.02, -0.05, 0.1, 0.2, -0.1]
    found = np.array([HOME, HOME + [0.08, 0, 0, 0, 0, 0], HOME + [0.08, 0.06, 0, 0, 0.1, 0], goal])
    tilted = HOME + [0, 0, 0, 0, 0.9, 0]
    monkeypatch.setattr(planner, "shortcut", lambda *args: np.array([HOME, tilted, goal]))
    path = planner.searched_path(hand, found, conditions, 0.02, "sampling")
    check_path(hand, path, tolerance=1e-9 * path.step_bound + 1e-12)
    assert path.path_length == pytest.approx(path.raw_length, rel=1e-12)
    np.testing.assert_allclose(path.poses, densify(hand, found, 0.02), atol=0)
    # without the stand-in the straight edge holds here and the path is shortened
    monkeypatch.undo()
    short = planner.searched_path(hand, found, conditions, 0.02, "sampling")
    assert short.path_length < short.raw_length
    check_path(hand, short, tolerance=1e-9 * short.step_bound + 1e-12)


def test_no_path_names_the_blocking_region():
    hand = paper_hand()
    # the goal tilts the object until two forces leave their cones
    path = plan_path(hand, HOME, [0, 0, 1.15, 0, 0.9, 0], samples=200)
    assert not path.reached
    assert path.blocked_by.startswith("the goal pose is not feasible: force out of cone")
    # an unreachable goal: the kinematic boundary
    far = plan_path(hand, HOME, [0, 0, 5, 0, 0, 0], samples=50)
    assert not far.reached and "kinematic boundary" in far.blocked_by
    assert "finger1 out of reach" in far.blocked_by
    # a torque limit that the home grasp itself exceeds
    limited = plan_path(hand, HOME, [0.05, 0, 1.15, 0, 0, 0],
                        Conditions(torque_limit=0.5), samples=50)  # fmt: skip
    assert limited.blocked_by.startswith("the start pose is not feasible: torque limit")
    # cable slack: a pose of the orientation map whose statics need a pushing cable
    result = orientation_map(25)
    statics = result.statics
    pushing = np.flatnonzero(~statics.cable_positive.all(axis=1) & ~statics.singular)[0]
    slack = evaluate_path(hand, result.slice.poses[result.grasps.indices[pushing]][None])
    assert not slack.feasible[0]
    assert any(reason.startswith("cable slack: finger") for reason in slack.reasons[0])


@functools.cache
def orientation_map(resolution):
    hand = paper_hand()
    return map_workspace(hand, make_slice(hand, "orientation", resolution))


def components(result):
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nodes, edges = map_graph(result)
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), (nodes.size,) * 2)
    return nodes, connected_components(graph, directed=False)[1]


def test_a_path_on_the_map_is_found_between_any_two_poses_of_one_region():
    hand = paper_hand()
    result = orientation_map(25)
    nodes, labels = components(result)
    rng = np.random.default_rng(0)
    for _ in range(6):
        a, b = rng.choice(nodes.size, 2, replace=False)
        start, goal = result.slice.poses[nodes[[a, b]]]
        path = plan_on_map(hand, result, start, goal, shortcut_path=False)
        assert (labels[a] == labels[b]) == path.reached
        if path.reached:
            assert path.planner == "map"
            check_path(hand, path, tolerance=1e-9 * path.step_bound + 1e-12)
            # every step is a map pose of the region
            grid = result.slice.poses[nodes[labels == labels[a]]]
            distance = np.abs(path.poses[:, None, :] - grid[None]).max(axis=2).min(axis=1)
            assert distance.max() < 1e-12


def test_regions_of_a_map_that_do_not_touch_are_not_joined():
    # a torque limit of 2.9 cuts the 15^3 position map into two regions: poses of different
    # regions have no path on the map's graph, and the message says so
    hand = paper_hand()
    result = map_workspace(hand, make_slice(hand, "position", 15), torque_limit=2.9)
    nodes, labels = components(result)
    assert labels.max() >= 1, "the limit should cut the map into several regions"
    a = int(np.flatnonzero(labels == 0)[0])
    b = int(np.flatnonzero(labels == 1)[0])
    start, goal = result.slice.poses[nodes[[a, b]]]
    path = plan_on_map(hand, result, start, goal)
    assert not path.reached
    assert "not connected on the map's graph" in path.blocked_by


def test_playing_motors_reports_the_first_failing_step():
    hand = paper_hand()
    path = plan_path(hand, HOME, [0.0, 0.0, 1.15, 0.0, 0.9, 0.0], steps=40, planner="straight")
    # the straight tilt runs out of the feasible workspace on the way: the motors replay the
    # same poses and the first failing step is the planner's
    played = play_actuators(hand, path.actuator_positions, near=HOME)
    assert played.first_failure == path.first_failure is not None
    assert np.abs(played.positions - path.positions).max() < 1e-8
    # coordinates no closed loop reaches: the play stops there, the step says why
    wound = np.vstack([path.actuator_positions[:3], [[0, 9, 2.1, 9, -2.1, 9]]])
    stopped = play_actuators(hand, wound, near=HOME)
    assert stopped.first_failure == 3
    assert stopped.reasons[3][0].startswith("no forward solution: no solution")
    assert np.isnan(stopped.poses[3]).all() and np.isfinite(stopped.poses[:3]).all()


def test_euler_angles_invert_the_rotations():
    rng = np.random.default_rng(0)
    angles = rng.uniform([-np.pi, -np.pi / 2, -np.pi], [np.pi, np.pi / 2, np.pi], (200, 3))
    rotations = rotation_matrices(angles[:, 0], angles[:, 1], angles[:, 2])
    np.testing.assert_allclose(euler_angles(rotations), angles, atol=1e-9)
