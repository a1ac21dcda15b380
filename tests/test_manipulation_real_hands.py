"""Manipulation on the bundled real hands: paths planned near their home grasps, and replayed.

The TriFinger (three 3-joint fingers, a motor a joint: nine actuator coordinates for the cube's
six DoF) and the Allegro hand (four 4-joint fingers, sixteen) are read from example-robot-data's
installed share folder. Their grasps are solved as the command line solves them: under the
torque limit the model declares.
"""

import functools
import json

import numpy as np
import pytest

from parallelgrasp import load_hand
from parallelgrasp.cli import main
from parallelgrasp.manipulation import (
    Conditions,
    map_graph,
    plan_on_map,
    plan_path,
    pose_distance,
    straight_path,
)
from parallelgrasp.workspace import home_pose, make_slice, map_workspace

from .paths import check_path

HANDS = ("trifinger", "allegro")
# A small move from the home grasp whose straight path holds (a few mm, a few degrees).
NEAR_HOME = np.array([0.004, -0.003, -0.005, 0.08, -0.06, 0.05])
# Two feasible grasps of each hand near its home grasp whose straight path crosses the
# kinematic boundary (found by sampling poses around the home grasp and pairing feasible ones;
# the allegro's with its pads anchored at the start, as every motion takes them):
# the planner has to search.
BLOCKED = {
    "trifinger": (
        [0.0056, -0.0171, 0.2976, -0.9981, -0.7406, -0.7676],
        [-0.0216, 0.0027, 0.2945, 0.6899, 0.7871, -0.5049],
    ),
    "allegro": (
        [0.0048, -0.0073, 0.0861, -0.1943, 0.3043, 0.0053],
        [-0.0026, 0.0136, 0.0725, -0.2368, -0.0106, 0.6237],
    ),
}
# Edges are cut at the step bound; 1e-9 of it is edge_poses' rounding slack (as for the paper
# hand's searched paths).
SLACK = 1e-9


@functools.cache
def bundled(name):
    hand = load_hand(name)
    return hand, Conditions(torque_limit=hand.torque_limit)


def check_searched(hand, path):
    check_path(hand, path, tolerance=SLACK * path.step_bound + 1e-12)
    # the length is the sum of the steps, and shortcutting never lengthens the search's path
    # (the pose metric's triangle inequality); 1e-12: rounding of the sums
    assert path.path_length == pytest.approx(path.step_lengths.sum(), abs=1e-15)
    assert path.raw_length is not None and path.path_length <= path.raw_length + 1e-12


@pytest.mark.parametrize("name", HANDS)
def test_the_straight_path_near_the_home_grasp(name):
    hand, conditions = bundled(name)
    start = home_pose(hand)
    goal = start + NEAR_HOME
    path = plan_path(hand, start, goal, conditions, steps=12)
    assert path.planner == "straight" and path.count == 13
    np.testing.assert_allclose(path.poses[[0, -1]], [start, goal], atol=0)
    lengths = check_path(hand, path)
    # twelve equal steps of the geodesic
    np.testing.assert_allclose(lengths, pose_distance(hand, start, goal)[0] / 12, rtol=1e-9)
    assert path.actuator_positions.shape == (13, hand.joint_count)  # a motor a joint
    assert path.raw_length is None and np.all(path.max_torque <= hand.torque_limit)


@pytest.mark.parametrize("name", HANDS)
def test_the_roadmap_goes_round_where_the_straight_path_leaves_the_workspace(name):
    hand, conditions = bundled(name)
    start, goal = BLOCKED[name]
    straight = straight_path(hand, start, goal, conditions, steps=20)
    assert straight.feasible[[0, -1]].all() and not straight.reached
    assert "kinematic boundary" in straight.blocking_kinds()
    path = plan_path(hand, start, goal, conditions, steps=20, samples=100, seed=0)
    assert path.planner == "sampling"
    np.testing.assert_allclose(path.poses[[0, -1]], [start, goal], atol=0)
    check_searched(hand, path)
    # the same search without shortcutting: its path is the raw one, feasible as well
    raw = plan_path(hand, start, goal, conditions, steps=20, samples=100, seed=0,
                    shortcut_path=False)  # fmt: skip
    check_searched(hand, raw)
    assert raw.path_length == pytest.approx(raw.raw_length, rel=1e-12)
    assert raw.raw_length == pytest.approx(path.raw_length, rel=1e-12)  # one search, one seed


@functools.cache
def trifinger_map():
    hand, conditions = bundled("trifinger")
    result = map_workspace(hand, make_slice(hand, "position", 9), method="auto",
                           torque_limit=conditions.torque_limit)  # fmt: skip
    return hand, conditions, result


def test_the_map_graph_joins_two_trifinger_grasps_the_straight_path_cannot():
    hand, conditions, result = trifinger_map()
    nodes, edges = map_graph(result)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), (nodes.size,) * 2)
    labels = connected_components(graph, directed=False)[1]
    rng = np.random.default_rng(0)
    for _ in range(40):  # two grasps of one region whose straight path leaves the workspace
        a, b = rng.choice(nodes.size, 2, replace=False)
        start, goal = result.slice.poses[nodes[[a, b]]]
        if labels[a] == labels[b] and not straight_path(hand, start, goal, conditions, 10).reached:
            break
    else:
        pytest.fail("no pair of map grasps with a blocked straight path")
    raw = plan_on_map(hand, result, start, goal, shortcut_path=False)
    assert raw.planner == "map"
    check_searched(hand, raw)
    grid = result.slice.poses[nodes]  # without shortcuts every step is a map pose
    assert np.abs(raw.poses[:, None, :] - grid[None]).max(axis=2).min(axis=1).max() < 1e-12
    path = plan_on_map(hand, result, start, goal)
    check_searched(hand, path)
    assert path.step_bound == raw.step_bound  # the grid's step
    assert path.raw_length == pytest.approx(raw.path_length, rel=1e-12)


@pytest.mark.parametrize("name", HANDS)
def test_no_path_names_the_blocking_region(name):
    hand, conditions = bundled(name)
    start = home_pose(hand)
    far = plan_path(hand, start, start + [0, 0, 0.5, 0, 0, 0], conditions, samples=10)
    assert not far.reached
    assert far.blocked_by.startswith("the goal pose is not feasible: kinematic boundary")
    # both ends feasible, the straight path blocked, no search
    begin, end = BLOCKED[name]
    stuck = plan_path(hand, begin, end, conditions, steps=20, planner="straight")
    assert not stuck.reached and stuck.feasible[[0, -1]].all()
    assert stuck.blocked_by.startswith("the straight path leaves the feasible workspace at step")
    assert stuck.blocked_by.endswith("(blocking regions met along it: kinematic boundary)")


def test_a_search_too_small_to_go_round_escalates_and_says_what_it_tried():
    # one sample gives a roadmap of the two ends alone: before "no path" the planner samples
    # again with 4 (then 16) samples and goes round
    hand, conditions = bundled("allegro")
    begin, end = BLOCKED["allegro"]
    straight = plan_path(hand, begin, end, conditions, steps=20, planner="straight")
    assert "(blocking regions met along it: kinematic boundary)" in straight.blocked_by
    found = plan_path(hand, begin, end, conditions, steps=20, samples=1)
    assert found.reached and found.planner == "sampling"
    attempts = found.search_attempts
    assert attempts[0] == {"samples": 1, "seed": 0, "feasible": 0}
    assert [a["samples"] for a in attempts] == [4**i for i in range(len(attempts))]


def test_a_torque_limit_the_home_grasp_exceeds_blocks_the_trifinger():
    hand, _ = bundled("trifinger")
    start = home_pose(hand)
    limited = plan_path(hand, start, start + NEAR_HOME, Conditions(torque_limit=1e-3))
    assert limited.blocked_by.startswith("the start pose is not feasible: torque limit")


def test_manipulate_json_and_playback_on_the_trifinger(capfd, tmp_path):
    hand, _ = bundled("trifinger")
    start, goal = home_pose(hand), home_pose(hand) + NEAR_HOME
    csv = tmp_path / "path.csv"
    argv = ["manipulate", "--model", "trifinger", "--from", *map(repr, start.tolist()),
            "--to", *map(repr, goal.tolist()), "--steps", "10", "--out", str(csv)]  # fmt: skip
    assert main([*argv, "--json"]) == 0
    out, err = capfd.readouterr()
    data = json.loads(out)
    assert err == ""
    assert {"poses", "actuator_positions", "actuator_efforts", "feasible", "reached"} <= set(data)
    assert np.array(data["poses"]).shape == (11, 6)
    assert np.array(data["actuator_positions"]).shape == (11, 9)
    assert np.array(data["actuator_efforts"]).shape == (11, 9)
    assert data["feasible"] == [True] * 11 and data["reached"] is True
    assert data["parameters"]["torque_limit"] == hand.torque_limit
    # the straight path is not shortcut: its raw length is its length
    assert data["path_length"] == data["raw_path_length"] > 0
    near = ["--near", *map(repr, start.tolist())]
    assert main(["manipulate", "--model", "trifinger", "--actuator-path", str(csv), *near,
                 "--json"]) == 0  # fmt: skip
    played = json.loads(capfd.readouterr()[0])
    assert played["reached"] is True and played["first_failure"] is None
    # 1e-8: poses replayed from the CSV's actuator coordinates (full double precision)
    np.testing.assert_allclose(played["poses"], data["poses"], atol=1e-8)


def test_manipulate_searches_round_on_the_trifinger(capfd):
    start, goal = BLOCKED["trifinger"]
    argv = ["manipulate", "--model", "trifinger", "--from", *map(repr, start), "--to",
            *map(repr, goal), "--steps", "20", "--samples", "100", "--json"]  # fmt: skip
    assert main(argv) == 0
    data = json.loads(capfd.readouterr()[0])
    assert data["planner"] == "sampling" and data["reached"] is True and all(data["feasible"])
    assert data["largest_step"] <= data["step_bound"] * (1 + SLACK)
    assert data["path_length"] <= data["raw_path_length"] + 1e-12
