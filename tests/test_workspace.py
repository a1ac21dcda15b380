"""Workspace slices: pose grids, kinematic and feasible sets, singular poses, convergence."""

import json

import numpy as np
import pytest

from parallelgrasp.errors import InvalidInput
from parallelgrasp.kinematics import inverse_kinematics, poses_to_transforms
from parallelgrasp.model import load_hand
from parallelgrasp.statics import PAPER_LOAD, Load
from parallelgrasp.workspace import (
    DEFAULT_RESOLUTION,
    default_position_box,
    make_slice,
    map_workspace,
    orientation_slice,
    position_slice,
    reachable_grasps,
)

from .builders import paper_hand

SUMMARY_KEYS = {
    "slice", "grid_shape", "sample_count", "kinematic_count", "feasible_count",
    "feasible_percent", "singular_count", "max_actuation_torque", "parameters", "seconds",
    "limit_blocked_count", "contact_model", "actuation",
}  # fmt: skip


def test_orientation_slice_is_the_papers():
    grid = orientation_slice(5)
    assert grid.grid_shape == (5, 5) and grid.sample_count == 25
    np.testing.assert_allclose(grid.poses[:, :4], np.tile([0, 0, 1.15, 0], (25, 1)))
    np.testing.assert_allclose(grid.axes["pitch"], np.linspace(-np.pi / 2, np.pi / 2, 5))
    assert grid.poses[:, 4].min() == -np.pi / 2 and grid.poses[:, 4].max() == np.pi / 2
    assert set(np.round(grid.poses[:, 5], 12)) == set(np.round(grid.axes["roll"], 12))
    narrow = orientation_slice(3, z=0.9, pitch_range=(0, 0.2), roll_range=(-0.1, 0.1))
    np.testing.assert_allclose(narrow.axes["pitch"], [0, 0.1, 0.2])
    assert np.all(narrow.poses[:, 2] == 0.9)


def test_auto_method_is_resolved_before_it_is_recorded():
    hand = paper_hand()
    grid = orientation_slice(5)
    auto = map_workspace(hand, grid, method="auto")
    closed = map_workspace(hand, grid, method="closed_form")
    assert auto.method == "closed_form" and auto.parameters()["method"] == "closed_form"
    np.testing.assert_array_equal(auto.feasible, closed.feasible)
    np.testing.assert_array_equal(auto.grasps.joint_angles, closed.grasps.joint_angles)


def test_position_slice_grid_includes_the_ends():
    hand = paper_hand()
    grid = position_slice(hand, 3, box=(-1, 1, -0.5, 0.5, 0, 2))
    assert grid.grid_shape == (3, 3, 3) and grid.sample_count == 27
    np.testing.assert_allclose(grid.axes["z"], [0, 1, 2])
    assert np.all(grid.poses[:, 3:] == 0)  # R = I
    assert {tuple(p) for p in grid.poses[:, :3]} >= {(-1, -0.5, 0), (1, 0.5, 2), (0, 0, 1)}


def test_default_box_holds_every_reachable_position():
    hand = paper_hand()
    box = np.array(default_position_box(hand)).reshape(3, 2)
    centre, half = box.mean(axis=1), 0.5 * (box[:, 1] - box[:, 0])
    rng = np.random.default_rng(61)
    positions = centre + rng.uniform(-1.6, 1.6, (20000, 3)) * half  # 1.6 times the box
    for joint_limits in (True, False):
        ik = inverse_kinematics(
            hand, positions, np.broadcast_to(np.eye(3), (20000, 3, 3)), joint_limits=joint_limits
        )
        reached = positions[ik.reachable]
        assert len(reached) > 1000
        assert np.all((reached >= box[:, 0] - 1e-12) & (reached <= box[:, 1] + 1e-12))
    # And the box is not much larger than the reachable set (at R = I the object's top is
    # below l + d, the box's: its contacts sit 0.625 inside the bases).
    extent = reached.max(axis=0) - reached.min(axis=0)
    assert np.all(extent > 0.85 * (box[:, 1] - box[:, 0]))


@pytest.fixture(scope="module")
def orientation_map():
    hand = paper_hand()
    return hand, map_workspace(hand, orientation_slice(41))


def test_workspace_masks_are_consistent(orientation_map):
    hand, result = orientation_map
    positions, rotations = poses_to_transforms(result.slice.poses)
    ik = inverse_kinematics(hand, positions, rotations)
    np.testing.assert_array_equal(result.kinematic, ik.reachable)
    assert np.all(result.kinematic[result.feasible])
    assert not np.any(result.feasible & result.singular)
    assert np.all(np.isnan(result.max_actuation_torque[~result.kinematic]))
    assert np.isfinite(result.max_actuation_torque[result.feasible]).all()
    summary = result.summary()
    assert set(summary) == SUMMARY_KEYS
    assert summary["feasible_percent"] == pytest.approx(
        100 * result.feasible.sum() / result.kinematic.sum()
    )
    assert 0 < summary["feasible_count"] < summary["kinematic_count"] < summary["sample_count"]
    torque = result.max_actuation_torque[result.feasible]
    assert summary["max_actuation_torque"] == {"min": torque.min(), "max": torque.max()}
    assert summary["parameters"]["load_point"] == "object"
    json.dumps(summary, allow_nan=False)


def test_reused_grasps_give_the_same_map(orientation_map):
    hand, result = orientation_map
    again = map_workspace(hand, result.slice, grasps=result.grasps)
    np.testing.assert_array_equal(again.feasible, result.feasible)
    np.testing.assert_array_equal(again.max_actuation_torque, result.max_actuation_torque)


@pytest.mark.parametrize("name", ["orientation", "position"])
def test_pinocchio_path_maps_the_same_workspace(name):
    hand = paper_hand()
    grid = make_slice(hand, name, 31 if name == "orientation" else 13)
    closed = map_workspace(hand, grid, method="closed_form")
    pinocchio = map_workspace(hand, grid, method="pinocchio")
    np.testing.assert_array_equal(pinocchio.kinematic, closed.kinematic)
    np.testing.assert_array_equal(pinocchio.feasible, closed.feasible)
    np.testing.assert_array_equal(pinocchio.singular, closed.singular)
    ok = closed.kinematic & ~closed.singular
    # Same grasps to 1e-12 rad (numeric IK stops at 1e-13 of fingertip error): torques agree
    # to the screws' conditioning times that, well below 1e-8.
    np.testing.assert_allclose(
        pinocchio.max_actuation_torque[ok], closed.max_actuation_torque[ok], atol=1e-8
    )


def test_singular_poses_are_counted_and_never_feasible():
    hand = paper_hand()
    # x = -0.625 on the palm (z = 0) is an actuation singularity, det(J_a^T) = 0; the grid
    # holds it exactly (-0.75 + 2 * 0.0625).
    grid = position_slice(hand, 5, box=(-0.75, -0.5, -0.1, 0.1, 0.0, 0.1))
    result = map_workspace(hand, grid)
    singular_pose = np.flatnonzero(np.all(grid.poses[:, :3] == [-0.625, 0.0, 0.0], axis=1))
    assert singular_pose.size == 1
    assert result.kinematic[singular_pose].all() and result.singular[singular_pose].all()
    assert not result.feasible[singular_pose].any()
    summary = result.summary()
    assert summary["singular_count"] == result.singular.sum() >= 1
    assert not np.any(result.feasible & result.singular)
    text = json.dumps(summary, allow_nan=False)  # raises on NaN or infinity
    assert "NaN" not in text and "Infinity" not in text


def test_load_reading_is_stated_and_changes_the_position_map():
    hand = paper_hand()
    grid = position_slice(hand, 11)
    _, grasps = reachable_grasps(hand, grid.poses)
    by_object = map_workspace(hand, grid, load=PAPER_LOAD, grasps=grasps)
    by_palm = map_workspace(hand, grid, load=Load(PAPER_LOAD.wrench, "palm"), grasps=grasps)
    assert by_palm.summary()["parameters"]["load_point"] == "palm"
    np.testing.assert_array_equal(by_object.kinematic, by_palm.kinematic)
    assert by_object.feasible_count != by_palm.feasible_count
    on_axis = np.all(grid.poses[:, :2] == 0, axis=1)
    np.testing.assert_array_equal(by_object.feasible[on_axis], by_palm.feasible[on_axis])


def test_default_orientation_resolution_has_converged():
    # The full study of both slices is benchmarks/convergence.py; the orientation slice is
    # cheap enough (0.3 s + 1.3 s) to check the claim itself against a grid twice as fine.
    hand = paper_hand()
    default = map_workspace(hand, make_slice(hand, "orientation")).feasible_percent
    finer = map_workspace(hand, orientation_slice(2 * DEFAULT_RESOLUTION["orientation"] - 1))
    assert abs(default - finer.feasible_percent) < 0.3


def test_position_percentage_settles_with_resolution():
    # Weaker than the benchmark: the gap between successive grids shrinks toward the default.
    hand = paper_hand()
    grid_default = DEFAULT_RESOLUTION["position"]
    percent = {
        res: map_workspace(hand, position_slice(hand, res)).feasible_percent
        for res in (21, 41, grid_default)
    }
    assert abs(percent[41] - percent[grid_default]) < 1.0
    assert abs(percent[41] - percent[grid_default]) < abs(percent[21] - percent[grid_default])


@pytest.mark.parametrize(
    ("build", "pattern"),
    [
        (lambda hand: orientation_slice(1), "need an integer >= 2"),
        (lambda hand: orientation_slice(2.5), "need an integer >= 2"),
        (lambda hand: position_slice(hand, 0), "need an integer >= 2"),
        (lambda hand: orientation_slice(5, pitch_range=(0.5, 0.5)), r"empty range \[0.5, 0.5\]"),
        (lambda hand: orientation_slice(5, roll_range=(1, -1)), "empty range"),
        (lambda hand: orientation_slice(5, roll_range=(0, np.nan)), "two finite numbers"),
        (lambda hand: orientation_slice(5, z=np.inf), "not finite"),
        (lambda hand: position_slice(hand, 5, box=(0, 1, 0, 1, 1, 1)), "box z: empty range"),
        (lambda hand: position_slice(hand, 5, box=(1, 0, 0, 1, 0, 1)), "box x: empty range"),
        (lambda hand: position_slice(hand, 5, box=(0, 1, 0, 1)), "got 4 values"),
        (lambda hand: make_slice(hand, "diagonal"), "expected one of orientation, position"),
        (lambda hand: reachable_grasps(hand, np.zeros((1, 6)), "numeric"), "'closed_form' or"),
    ],
)
def test_bad_slices_are_rejected(build, pattern):
    with pytest.raises(InvalidInput, match=pattern):
        build(paper_hand())


@pytest.mark.parametrize("point", ["object", "palm"])
def test_every_reported_solution_of_a_map_is_in_equilibrium(point):
    # The position grid reaches near the singular surfaces: cond(J_a^T) up to 7e4 at 21^3.
    hand = paper_hand()
    for grid in (orientation_slice(41), position_slice(hand, 21)):
        result = map_workspace(hand, grid, load=Load(PAPER_LOAD.wrench, point))
        statics = result.statics
        reported = ~statics.singular
        assert reported.sum() > 100
        # A solve with cond(J_a^T) <= 1e6 leaves at most ~1e-16 * 1e6 of a unit load.
        assert np.all(statics.equilibrium_residual()[reported] < 1e-9)
        assert np.all(statics.fingertip_wrench_residual()[reported] < 1e-9)
        assert np.all(np.isnan(statics.actuation_torques[~reported]))


@pytest.mark.parametrize("actuation", ["cable", "full"])
def test_a_hand_that_reaches_no_pose_maps_to_empty_workspaces(actuation):
    # a palm so wide that no finger reaches the orientation slice's object (a sweep's edge)
    hand = load_hand(params={"palm_diameter": 3.6, "object_diameter": 0.5})
    result = map_workspace(hand, make_slice(hand, "orientation", 7), actuation=actuation)
    assert result.kinematic_count == 0 and result.feasible_count == 0
    assert result.feasible_percent == 0.0
    assert result.statics.equilibrium_residual().shape == (0,)
