import contextlib
import dataclasses
import functools
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import parallelgrasp
from parallelgrasp import PAPER_LOAD, Load, hand_design, make_slice, map_workspace, solve_statics
from parallelgrasp.cli import main
from parallelgrasp.design import (
    PAPER_DESIGNS,
    ResumeMismatch,
    design_grid,
    design_space,
    explore,
    parse_ranges,
    parse_steps,
)
from parallelgrasp.design import kernel as kernel_module
from parallelgrasp.design.affine import affine_statics
from parallelgrasp.design.checkpoint import Checkpoint, read_checkpoint
from parallelgrasp.design.grid_search import pick_best, search_designs
from parallelgrasp.design.kernel import count_feasible
from parallelgrasp.design.sample import lattice_mask, sample_grasps, sector_mask
from parallelgrasp.errors import InvalidInput, InvalidParameter, UnknownParameter
from parallelgrasp.kinematics import inverse_kinematics, rotation_matrices
from parallelgrasp.model.hand import Actuator
from parallelgrasp.screws import screw_jacobian
from parallelgrasp.workspace import WorkspaceSlice, reachable_grasps

from .builders import paper_hand, variant_hand

PAPER_SPACE = design_space(paper_hand())
paper_grid = functools.partial(design_grid, space=PAPER_SPACE)

PALM_LOAD = Load(PAPER_LOAD.wrench, "palm")
SUMMARY_KEYS = {
    "slice",
    "grid",
    "parameter_sets",
    "sample_count",
    "evaluations",
    "seconds",
    "evaluations_per_second",
    "best",
    "baseline_percent",
    "best_percent",
    "gain_percent",
    "paper_parameter_percents",
}


def slice_grasps(hand, name, resolution):
    workspace_slice = make_slice(hand, name, resolution)
    _, grasps = reachable_grasps(hand, workspace_slice.poses)
    return workspace_slice, grasps


def statics_of(hand, grasps, rows, parameters, load):
    design = hand_design(hand, parameters)
    return solve_statics(
        hand,
        grasps.joint_angles[rows],
        grasps.screws[rows],
        grasps.positions[rows],
        grasps.contact_points[rows],
        design,
        load,
    )


def random_sets(rng, count):
    """Random parameter sets inside the paper's ranges, plus eqs. (14)-(16)."""
    sets = [dict(v) for v in PAPER_DESIGNS.values()]
    for _ in range(count):
        k2, k3 = rng.uniform(0, 3, 2)
        d2, d3 = rng.uniform(0, np.pi / 2, 2)
        sets.append({"K2": k2, "K3": k3, "delta2": d2, "delta3": d3, "r": rng.uniform(0.1, 3)})
    return sets


# --- the fast path against solve_statics ---------------------------------------------------------


@pytest.mark.parametrize(
    ("hand_name", "slice_name", "resolution", "load"),
    [
        ("paper", "orientation", 41, PAPER_LOAD),
        ("paper", "position", 15, PAPER_LOAD),
        ("paper", "position", 15, PALM_LOAD),
        ("springy_joint1", "position", 15, PAPER_LOAD),
    ],
)
def test_kernel_agrees_with_solve_statics_pair_by_pair(hand_name, slice_name, resolution, load):
    hand = (
        paper_hand()
        if hand_name == "paper"
        else variant_hand(joint1_stiffness="0.4", joint1_rest_angle="0.3")
    )
    rng = np.random.default_rng(11)
    _, grasps = slice_grasps(hand, slice_name, resolution)
    rows = rng.choice(len(grasps.indices), 40, replace=False)
    fixed = hand_design(hand)
    feasible_pairs = infeasible_pairs = 0
    for parameters in random_sets(rng, 12):
        # a 2 x 2 x 2 x 2 spring grid around the random set, at its ratio
        k2 = np.array([parameters["K2"], rng.uniform(0, 3)])
        d2 = np.array([parameters["delta2"], rng.uniform(0, np.pi / 2)])
        k3 = np.array([parameters["K3"], rng.uniform(0, 3)])
        d3 = np.array([parameters["delta3"], rng.uniform(0, np.pi / 2)])
        affine = affine_statics(
            hand,
            grasps.joint_angles[rows],
            grasps.screws[rows],
            grasps.positions[rows],
            grasps.contact_points[rows],
            parameters["r"],
            load,
            fixed,
        )
        # one grasp at a time: the kernel's counts are then the feasibility of each pair
        single = [
            count_feasible(
                affine_statics(
                    hand,
                    grasps.joint_angles[[row]],
                    grasps.screws[[row]],
                    grasps.positions[[row]],
                    grasps.contact_points[[row]],
                    parameters["r"],
                    load,
                    fixed,
                ),
                k2,
                d2,
                k3,
                d3,
            )
            for row in rows
        ]
        for index in np.ndindex(2, 2, 2, 2):
            chosen = {
                "K2": k2[index[0]],
                "delta2": d2[index[1]],
                "K3": k3[index[2]],
                "delta3": d3[index[3]],
                "r": parameters["r"],
            }
            reference = statics_of(hand, grasps, rows, chosen, load)
            kernel_feasible = np.array([counts[index] for counts, _ in single])
            assert np.array_equal(kernel_feasible == 1, reference.feasible)
            overall = np.abs(reference.actuation_torques).sum(axis=1)
            kernel_torque = np.array([torques[index] for _, torques in single])
            ok = reference.feasible
            # 1e-9 absolute: the two paths differ only by the rounding of the superposed
            # right-hand sides (below 1e-11 on these grasps)
            assert np.all(np.abs(kernel_torque[ok] - overall[ok]) <= 1e-9)
            assert np.all(kernel_torque[~ok] == 0)
            sets = np.array([[chosen[k] for k in ("K2", "delta2", "K3", "delta3")]])
            feasible, actuation, _ = affine.evaluate(sets)
            assert np.array_equal(feasible[:, 0], reference.feasible)
            good = ~reference.singular
            error = np.abs(actuation[good, 0] - reference.actuation_torques[good]).max()
            assert error <= 1e-9
            feasible_pairs += int(ok.sum())
            infeasible_pairs += int((~ok).sum())
    # the sample must exercise both outcomes
    assert feasible_pairs > 20 and infeasible_pairs > 20


def test_counts_over_many_grasps_match_and_do_not_depend_on_threads(monkeypatch):
    hand = paper_hand()
    _, grasps = slice_grasps(hand, "orientation", 31)
    grid = paper_grid({"K2": 3, "K3": 4, "delta2": 2, "delta3": 3, "r": 1})
    values = grid.values
    ratio = 0.8
    affine = affine_statics(
        hand,
        grasps.joint_angles,
        grasps.screws,
        grasps.positions,
        grasps.contact_points,
        ratio,
        PAPER_LOAD,
        hand_design(hand),
    )
    counts, torques = count_feasible(
        affine, values["K2"], values["delta2"], values["K3"], values["delta3"], workers=2
    )
    serial = count_feasible(
        affine, values["K2"], values["delta2"], values["K3"], values["delta3"], workers=1
    )
    assert np.array_equal(serial[0], counts) and np.array_equal(serial[1], torques)
    every = np.arange(len(grasps.indices))
    for index in np.ndindex(counts.shape):
        parameters = {
            "K2": values["K2"][index[0]],
            "delta2": values["delta2"][index[1]],
            "K3": values["K3"][index[2]],
            "delta3": values["delta3"][index[3]],
            "r": ratio,
        }
        reference = statics_of(hand, grasps, every, parameters, PAPER_LOAD)
        assert counts[index] == reference.feasible.sum()
        overall = np.abs(reference.actuation_torques[reference.feasible]).sum()
        assert abs(torques[index] - overall) <= 1e-9 * max(1.0, overall)
    assert counts.max() > 0
    # the generic loop (any actuator layout) gives the same counts as the fused one
    monkeypatch.setattr(kernel_module, "FUSED_FINGERS", None)
    generic = count_feasible(affine, values["K2"], values["delta2"], values["K3"], values["delta3"])
    assert np.array_equal(generic[0], counts)
    assert np.allclose(generic[1], torques, rtol=1e-12, atol=0)


def test_full_spring_grid_counts_match_the_unpruned_numpy_evaluation():
    hand = paper_hand()
    rng = np.random.default_rng(3)
    _, grasps = slice_grasps(hand, "orientation", 41)
    rows = rng.choice(len(grasps.indices), 60, replace=False)
    values = paper_grid().values
    for ratio in (0.3, 0.6, 2.5):
        affine = affine_statics(
            hand,
            grasps.joint_angles[rows],
            grasps.screws[rows],
            grasps.positions[rows],
            grasps.contact_points[rows],
            ratio,
            PAPER_LOAD,
            hand_design(hand),
        )
        counts, torques = count_feasible(
            affine, values["K2"], values["delta2"], values["K3"], values["delta3"]
        )
        sets = np.array(
            list(np.ndindex(13, 7, 13, 7)), dtype=float
        )  # (K2, delta2, K3, delta3) indices
        for column, name in enumerate(("K2", "delta2", "K3", "delta3")):
            sets[:, column] = values[name][sets[:, column].astype(int)]
        feasible, _, overall = affine.evaluate(sets)
        assert np.array_equal(counts.reshape(-1), feasible.sum(axis=0))
        expected = np.where(feasible, overall, 0.0).sum(axis=0)
        assert np.allclose(torques.reshape(-1), expected, rtol=1e-9, atol=1e-9)
        assert 0 < counts.max() and counts.min() < counts.max()


def test_singular_grasps_are_never_counted():
    hand = paper_hand()
    _, grasps = slice_grasps(hand, "orientation", 21)
    rows = np.arange(5)
    screws = grasps.screws[rows].copy()
    screws[0] = np.nan  # a singular finger
    screws[1][:, 1] = screws[1][:, 2] = 0.0  # finger 1's cable column vanishes: J_a^T singular
    affine = affine_statics(
        hand,
        grasps.joint_angles[rows],
        screws,
        grasps.positions[rows],
        grasps.contact_points[rows],
        1.0,
        PAPER_LOAD,
        hand_design(hand),
    )
    assert not affine.valid[0] and not affine.valid[1]
    counts, _ = count_feasible(affine, [0.5, 1], [0.0], [2.0], [0.0, 0.3])
    reference = solve_statics(
        hand,
        grasps.joint_angles[rows],
        screws,
        grasps.positions[rows],
        grasps.contact_points[rows],
        hand_design(hand, {"K2": 0.5, "K3": 2, "r": 1}),
    )
    assert reference.singular[0] and reference.singular[1]
    assert counts[0, 0, 0, 0] == reference.feasible.sum()


# --- grid, selection, sample --------------------------------------------------------------------


def test_default_grid_is_the_papers():
    grid = paper_grid()
    assert grid.shape == (13, 13, 7, 7, 30)
    assert grid.parameter_sets == 248_430
    assert grid.values["delta2"][-1] == pytest.approx(np.pi / 2)
    assert grid.values["r"][0] == pytest.approx(0.1) and grid.values["r"][-1] == pytest.approx(3)
    small = paper_grid(parse_steps("K2=3,r=1", PAPER_SPACE), parse_ranges("K2=1:2", PAPER_SPACE))
    assert list(small.values["K2"]) == [1.0, 1.5, 2.0]
    assert list(small.values["r"]) == [0.1]


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: parse_steps("K4=3", PAPER_SPACE), UnknownParameter, "unknown parameter 'K4'"),
        (lambda: parse_ranges("mu=0:1", PAPER_SPACE), UnknownParameter, "unknown parameter 'mu'"),
        (lambda: parse_steps("K2=0", PAPER_SPACE), InvalidParameter, "must be >= 1"),
        (lambda: parse_steps("K2=two", PAPER_SPACE), InvalidInput, "expected an integer"),
        (lambda: parse_steps("K2", PAPER_SPACE), InvalidInput, "NAME=VALUE"),
        (lambda: parse_ranges("K2=3:1", PAPER_SPACE), InvalidParameter, "inverted"),
        (lambda: parse_ranges("K2=1", PAPER_SPACE), InvalidInput, "LO:HI"),
        (lambda: paper_grid({"r": 0}), InvalidParameter, "must be >= 1"),
        (lambda: paper_grid(ranges={"K3": (2, 1)}), InvalidParameter, "inverted"),
        (lambda: paper_grid({"K2": 3}, {"K2": (1, 1)}), InvalidParameter, "one value"),
        (lambda: paper_grid({"Kx": 3}), UnknownParameter, "known parameters"),
    ],
)
def test_bad_grid_input_raises(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_winner_is_most_feasible_then_least_torque():
    counts = np.array([[3, 5], [5, 1]])
    torques = np.array([[0.1, 9.0], [2.0, 0.0]])
    assert pick_best(counts, torques) == (1, 0)
    assert pick_best(np.array([4, 4, 4]), np.array([1.0, 1.0, 2.0])) == (0,)


def test_lattice_sample_is_a_spread_subset():
    hand = paper_hand()
    workspace_slice, grasps = slice_grasps(hand, "orientation", 61)
    mask = lattice_mask(workspace_slice, 3)
    assert mask.sum() == 21 * 21
    pitch = workspace_slice.poses[mask, 4]
    assert pitch.min() == workspace_slice.poses[:, 4].min()  # both ends kept
    assert pitch.max() == workspace_slice.poses[:, 4].max()
    whole = sample_grasps(hand, workspace_slice, grasps, "whole", 3)
    third = sample_grasps(hand, workspace_slice, grasps, "third", 3)
    assert set(third.indices) <= set(whole.indices) <= set(grasps.indices)
    assert np.all(mask[whole.indices]) and len(whole.indices) == np.sum(mask[grasps.indices])
    assert 0.25 < len(third.indices) / len(whole.indices) < 0.45
    with pytest.raises(InvalidInput, match="sample stride"):
        lattice_mask(workspace_slice, 0)
    with pytest.raises(InvalidInput, match="expected one of whole, third"):
        sample_grasps(hand, workspace_slice, grasps, "half")


def _rotate_grasp(hand, positions, rotations, turns):
    """The same grasps turned by ``turns`` x 120 degrees about the palm normal."""
    angle = 2 * np.pi * turns / hand.finger_count
    turn = rotation_matrices(np.array([angle]), np.zeros(1), np.zeros(1))[0]
    return positions @ turn.T, turn @ rotations @ turn.T


def test_third_is_exact_on_the_position_slice_and_not_on_the_orientation_slice():
    hand = paper_hand()
    rng = np.random.default_rng(5)
    workspace_slice, grasps = slice_grasps(hand, "position", 15)
    in_sector = sector_mask(hand, workspace_slice)[grasps.indices]
    rows = np.flatnonzero(in_sector)
    parameters = random_sets(rng, 4)
    base = [statics_of(hand, grasps, rows, p, PAPER_LOAD) for p in parameters]
    assert sum(b.feasible.sum() for b in base) > 0
    for turns in (1, 2):
        positions, rotations = _rotate_grasp(
            hand, grasps.positions[rows], grasps.rotations[rows], turns
        )
        # the turned grasp is again on the R = I slice, and off the axis outside the sector
        assert np.allclose(rotations, np.eye(3))
        turned_slice = WorkspaceSlice(
            "position", np.c_[positions, np.zeros((len(rows), 3))], (len(rows),)
        )
        off_axis = np.hypot(positions[:, 0], positions[:, 1]) > 1e-9
        assert not sector_mask(hand, turned_slice)[off_axis].any()
        ik = inverse_kinematics(hand, positions, rotations)
        assert ik.reachable.all()
        screws, _ = screw_jacobian(hand, ik.joint_angles)
        for parameters_set, reference in zip(parameters, base, strict=True):
            turned = solve_statics(
                hand,
                ik.joint_angles,
                screws,
                positions,
                ik.contact_points,
                hand_design(hand, parameters_set),
                PAPER_LOAD,
            )
            assert np.array_equal(turned.feasible, reference.feasible)
            total = np.abs(turned.actuation_torques).sum(axis=1)
            expected = np.abs(reference.actuation_torques).sum(axis=1)
            good = ~reference.singular
            assert np.allclose(total[good], expected[good], rtol=1e-9, atol=1e-9)
    # the orientation slice: a turned grasp has yaw != 0, off the slice
    orientation, _ = slice_grasps(hand, "orientation", 15)
    pose = orientation.poses[np.argmax(np.abs(orientation.poses[:, 4]) > 0.3)]
    rotation = rotation_matrices(pose[3:4], pose[4:5], pose[5:6])
    _, turned = _rotate_grasp(hand, pose[None, :3], rotation, 1)
    yaw = np.arctan2(turned[0, 1, 0], turned[0, 0, 0])
    assert abs(yaw) > 0.1


# --- explore end to end ---------------------------------------------------------------------------


SMALL_STEPS = {"K2": 4, "K3": 4, "delta2": 3, "delta3": 2, "r": 3}


def test_explore_reports_the_winner_and_the_paper_sets_on_the_whole_slice():
    hand = paper_hand()
    workspace_slice = make_slice(hand, "orientation", 31)
    grid = paper_grid(SMALL_STEPS)
    result = explore(hand, workspace_slice=workspace_slice, grid=grid, stride=2)
    summary = result.summary()
    assert SUMMARY_KEYS <= set(summary)
    assert set(summary["best"]) == {
        "K2",
        "K3",
        "delta2",
        "delta3",
        "r",
        "feasible_count",
        "total_torque",
    }
    assert set(summary["paper_parameter_percents"]) == {"eq14", "eq15", "eq16"}
    assert summary["load_point"] == "object"
    assert result.best["feasible_count"] == result.feasible_counts.max()
    assert result.evaluations == grid.parameter_sets * result.sample_count
    # the whole-slice figures, computed again independently
    _, grasps = reachable_grasps(hand, workspace_slice.poses)

    def percent(parameters):
        design = hand_design(hand, parameters)
        return map_workspace(hand, workspace_slice, design, grasps=grasps).feasible_percent

    best = {k: result.best[k] for k in ("K2", "K3", "delta2", "delta3", "r")}
    assert result.best_percent == percent(best)
    for name, parameters in PAPER_DESIGNS.items():
        assert result.paper_parameter_percents[name] == percent(parameters)
    assert result.gain_percent == pytest.approx(
        100 * (result.best_percent / result.baseline_percent - 1)
    )
    # the per-set counts are the sample's feasible counts
    index = np.unravel_index(np.argmin(result.total_torques), grid.shape)
    sampled = sample_grasps(hand, workspace_slice, grasps, "whole", 2)
    reference = statics_of(
        hand, sampled, np.arange(len(sampled.indices)), grid.point(index), PAPER_LOAD
    )
    assert result.feasible_counts[index] == reference.feasible.sum()


def test_the_grid_search_is_pure_resumable_and_is_what_explore_runs(tmp_path, capfd, monkeypatch):
    hand = paper_hand()
    workspace_slice, grasps = slice_grasps(hand, "orientation", 21)
    sampled = sample_grasps(hand, workspace_slice, grasps, "whole", 2)
    grid = paper_grid(SMALL_STEPS)
    ratios = len(grid.values["r"])
    calls = []

    def search(state):
        calls.clear()
        mu, limit = hand.friction, None
        return search_designs(
            hand, sampled, grid, mu, PAPER_LOAD, limit, state, on_ratio=lambda: calls.append(1)
        )

    fresh = Checkpoint({}, np.zeros(ratios, bool), np.zeros(grid.shape, np.int64),
                       np.zeros(grid.shape), 0.0)  # fmt: skip
    monkeypatch.chdir(tmp_path)  # anything written to the working folder would show up here
    outcome = search(fresh)
    assert list(tmp_path.iterdir()) == [] and capfd.readouterr() == ("", "")
    assert len(calls) == ratios and outcome.state.done.all() and not fresh.done.any()
    counts, torques = outcome.state.counts, outcome.state.torques
    index = pick_best(counts, torques)
    assert outcome.best == {
        **grid.point(index),
        "feasible_count": int(counts[index]),
        "total_torque": float(torques[index]),
    }
    # resumed with the first ratio done: only the others are counted, to the same numbers
    first = np.arange(ratios) == 0
    partial = Checkpoint({}, first, np.where(first, counts, 0), np.where(first, torques, 0), 0.0)
    resumed = search(partial)
    assert len(calls) == ratios - 1
    np.testing.assert_array_equal(resumed.state.counts, counts)
    assert resumed.best == outcome.best
    result = explore(hand, workspace_slice=workspace_slice, grid=grid, stride=2)
    np.testing.assert_array_equal(result.feasible_counts, counts)
    assert result.best == outcome.best


def test_explore_rejects_grid_values_the_model_forbids():
    hand = paper_hand()
    with pytest.raises(InvalidParameter, match="ratio must be positive"):
        explore(hand, "orientation", grid=paper_grid(ranges={"r": (0, 1)}))
    with pytest.raises(InvalidParameter, match="joint limits"):
        explore(hand, "orientation", grid=paper_grid(ranges={"delta3": (-1, 1)}))


def test_refine_never_loses_to_the_grid_winner():
    hand = paper_hand()
    workspace_slice = make_slice(hand, "orientation", 31)
    result = explore(
        hand,
        workspace_slice=workspace_slice,
        grid=paper_grid(SMALL_STEPS),
        stride=2,
        refine=True,
    )
    refined = result.refined
    assert refined["feasible_count"] >= result.best["feasible_count"]
    bounds = result.grid.bounds()
    for name, value in refined["parameters"].items():
        assert bounds[name][0] <= value <= bounds[name][1]
    assert refined["gain_points"] == pytest.approx(refined["best_percent"] - result.best_percent)


# --- command line, save and resume ---------------------------------------------------------------


SMALL_CLI = ["orientation", "--resolution", "31", "--sample-stride", "2"]
SMALL_STEPS_TEXT = "K2=4,K3=4,delta2=3,delta3=2,r=3"


def test_cli_json_is_the_only_output(capsys):
    assert main(["explore", *SMALL_CLI, "--steps", SMALL_STEPS_TEXT, "--json"]) == 0
    captured = capsys.readouterr()
    summary = json.loads(captured.out)
    assert captured.err == ""
    assert SUMMARY_KEYS <= set(summary)
    assert summary["parameter_sets"] == 4 * 4 * 3 * 2 * 3
    assert summary["grid"]["K2"] == [0.0, 1.0, 2.0, 3.0]


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--steps", "K5=3"], "unknown parameter 'K5'"),
        (["--ranges", "gamma=0:1"], "unknown parameter 'gamma'"),
        (["--steps", "r=0"], "must be >= 1"),
        (["--ranges", "r=3:0.1"], "inverted"),
        (["--sample-stride", "0"], "sample stride"),
        (["--resume", "does-not-exist.npz"], "no such file"),
        (["--save", "result.txt"], "expected a .npz file name"),
        (["--save", "no/such/folder/run.npz"], "no folder"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(capsys, extra, match):
    assert main(["explore", *SMALL_CLI, "--steps", SMALL_STEPS_TEXT, *extra]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and match in err


def test_resume_from_another_run_names_what_differs(tmp_path, capsys):
    saved = tmp_path / "run.npz"
    base = ["explore", *SMALL_CLI, "--steps", SMALL_STEPS_TEXT, "--json"]
    assert main([*base, "--save", str(saved)]) == 0
    capsys.readouterr()
    cases = [
        (["explore", "position", "--resolution", "11", "--steps", SMALL_STEPS_TEXT], "slice is"),
        ([*base[:-1], "--set", "friction=0.5"], "model is"),
        ([*base[:-1], "--load-point", "palm"], "load point is"),
        (["explore", *SMALL_CLI, "--steps", "K2=5,K3=4,delta2=3,delta3=2,r=3"], "grid.K2 is 4"),
        ([*base[:-1], "--sample", "third"], "sample is"),
    ]
    for argv, match in cases:
        assert main([*argv, "--resume", str(saved)]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1
        assert "different run" in err and match in err
    other = tmp_path / "workspace.npz"
    assert main(["workspace", "orientation", "--resolution", "11", "--save", str(other)]) == 0
    capsys.readouterr()
    assert main([*base, "--resume", str(other)]) == 2
    assert "the command is not 'explore'" in capsys.readouterr().err
    with pytest.raises(ResumeMismatch) as caught:
        read_checkpoint(saved, {"command": "explore", "mu": 0.5})
    assert caught.value.field == "mu" and caught.value.saved == "0.7"


def _subprocess_env():
    env = dict(os.environ)
    source = str(Path(parallelgrasp.__file__).resolve().parents[1])
    env["PYTHONPATH"] = source + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _stable(summary):
    return {k: v for k, v in summary.items() if k not in ("seconds", "evaluations_per_second")}


KILL_ARGV = [
    "explore",
    "orientation",
    "--resolution",
    "61",
    "--sample-stride",
    "2",
    "--steps",
    "r=40",
    "--json",
]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The answer and saved file of the run the killed runs must reproduce."""
    saved = tmp_path_factory.mktemp("reference") / "reference.npz"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main([*KILL_ARGV, "--save", str(saved)]) == 0
    return json.loads(out.getvalue()), saved


@pytest.mark.parametrize("stop_signal", [signal.SIGKILL, signal.SIGINT], ids=["kill", "ctrl-c"])
def test_a_killed_run_resumes_to_the_uninterrupted_answer(
    tmp_path, capsys, uninterrupted, stop_signal
):
    argv = KILL_ARGV
    reference, reference_file = uninterrupted
    checkpoint = tmp_path / "run.npz"
    process = subprocess.Popen(
        [sys.executable, "-m", "parallelgrasp", *argv, "--save", str(checkpoint)],
        env=_subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    done = 0
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if checkpoint.exists():
            with np.load(checkpoint) as data:
                done = int(data["done"].sum())
            if done >= 1:
                process.send_signal(stop_signal)
                break
        time.sleep(0.005)
    process.communicate(timeout=60)
    assert process.returncode != 0  # stopped, not finished
    with np.load(checkpoint) as data:
        stopped_at = int(data["done"].sum())
        assert str(data["result"]) == ""  # no final result in an interrupted file
    assert 1 <= stopped_at < 40
    assert main([*argv, "--resume", str(checkpoint)]) == 0
    resumed = json.loads(capsys.readouterr().out)
    assert _stable(resumed) == _stable(reference)
    with np.load(checkpoint) as ours, np.load(reference_file) as theirs:
        assert np.array_equal(ours["feasible_counts"], theirs["feasible_counts"])
        assert np.array_equal(ours["total_torques"], theirs["total_torques"])
        assert ours["done"].all()
        assert json.loads(str(ours["result"]))["best"] == reference["best"]


# --- torque limits -------------------------------------------------------------------------------

# The fast path and solve_statics differ only by the rounding of the superposed
# right-hand sides (below 1e-11 on these grasps, see above): a limit farther than this from every
# torque it is compared with cannot be judged differently by the two paths.
LIMIT_MARGIN = 1e-9


def limit_between(torques, quantile):
    """A limit near the ``quantile`` of ``torques``, midway in the widest gap nearby.

    Returns the limit and its distance to the nearest torque.
    """
    values = np.unique(torques)
    k = int(quantile * (len(values) - 1))
    window = range(max(0, k - 5), min(len(values) - 1, k + 5))
    widest = max(window, key=lambda i: values[i + 1] - values[i])
    return (values[widest] + values[widest + 1]) / 2, (values[widest + 1] - values[widest]) / 2


@pytest.mark.parametrize(
    ("slice_name", "resolution", "load"),
    [("orientation", 41, PAPER_LOAD), ("position", 15, PALM_LOAD)],
)
def test_kernel_with_a_torque_limit_agrees_with_solve_statics_pair_by_pair(
    monkeypatch, slice_name, resolution, load
):
    hand = paper_hand()
    rng = np.random.default_rng(29)
    _, grasps = slice_grasps(hand, slice_name, resolution)
    rows = rng.choice(len(grasps.indices), 30, replace=False)
    fixed = hand_design(hand)
    names = ("K2", "delta2", "K3", "delta3")
    highs = (3.0, np.pi / 2, 3.0, np.pi / 2)
    cases = []
    for parameters in random_sets(rng, 8):
        axes = [
            np.array([parameters[n], rng.uniform(0, h)]) for n, h in zip(names, highs, strict=True)
        ]
        cases.append((parameters["r"], axes))

    def chosen(ratio, axes, index):
        return {**{n: axes[k][index[k]] for k, n in enumerate(names)}, "r": ratio}

    def reference(ratio, axes, index, limit):
        return solve_statics(
            hand,
            grasps.joint_angles[rows],
            grasps.screws[rows],
            grasps.positions[rows],
            grasps.contact_points[rows],
            hand_design(hand, chosen(ratio, axes, index)),
            load,
            torque_limit=limit,
        )

    # the limit: near the median largest |torque| of the pairs feasible without one
    free = {
        (c, index): reference(ratio, axes, index, None)
        for c, (ratio, axes) in enumerate(cases)
        for index in np.ndindex(2, 2, 2, 2)
    }
    torques = np.concatenate([r.max_actuation_torque[r.feasible] for r in free.values()])
    limit, margin = limit_between(torques, 0.5)
    assert margin > LIMIT_MARGIN * max(1.0, limit)
    lost = kept = 0
    for c, (ratio, axes) in enumerate(cases):
        singles = [
            affine_statics(
                hand,
                grasps.joint_angles[[row]],
                grasps.screws[[row]],
                grasps.positions[[row]],
                grasps.contact_points[[row]],
                ratio,
                load,
                fixed,
            )
            for row in rows
        ]
        fused = [count_feasible(a, *axes, torque_limit=limit) for a in singles]
        with monkeypatch.context() as patch:
            patch.setattr(kernel_module, "FUSED_FINGERS", None)  # the generic loop
            generic = [count_feasible(a, *axes, torque_limit=limit) for a in singles]
        for index in np.ndindex(2, 2, 2, 2):
            limited = reference(ratio, axes, index, limit)
            for counts in (fused, generic):
                kernel_feasible = np.array([n[index] for n, _ in counts])
                assert np.array_equal(kernel_feasible == 1, limited.feasible)
                kernel_torque = np.array([t[index] for _, t in counts])
                overall = np.abs(limited.actuation_torques).sum(axis=1)
                ok = limited.feasible
                assert np.all(np.abs(kernel_torque[ok] - overall[ok]) <= 1e-9)  # as above
                assert np.all(kernel_torque[~ok] == 0)
            sets = np.array([[chosen(ratio, axes, index)[n] for n in names]])
            for a, row_feasible in zip(singles, limited.feasible, strict=True):
                assert a.evaluate(sets, limit)[0][0, 0] == row_feasible
            lost += int((free[c, index].feasible & ~limited.feasible).sum())
            kept += int(limited.feasible.sum())
    # the limit must bite and leave feasible pairs
    assert lost > 10 and kept > 10


def test_torque_limit_counts_shrink_with_the_limit_and_a_huge_limit_changes_nothing(monkeypatch):
    hand = paper_hand()
    rng = np.random.default_rng(31)
    _, grasps = slice_grasps(hand, "orientation", 41)
    rows = rng.choice(len(grasps.indices), 60, replace=False)
    values = paper_grid().values
    axes = [values[n] for n in ("K2", "delta2", "K3", "delta3")]
    sets = np.array(list(np.ndindex(13, 7, 13, 7)), dtype=float)
    for column, axis in enumerate(axes):
        sets[:, column] = axis[sets[:, column].astype(int)]
    pruned_by_torque = 0
    for ratio in (0.3, 1.2, 2.5):
        affine = affine_statics(
            hand,
            grasps.joint_angles[rows],
            grasps.screws[rows],
            grasps.positions[rows],
            grasps.contact_points[rows],
            ratio,
            PAPER_LOAD,
            hand_design(hand),
        )
        free_counts, free_torques = count_feasible(affine, *axes)
        huge = count_feasible(affine, *axes, torque_limit=1e300)
        assert np.array_equal(huge[0], free_counts) and np.array_equal(huge[1], free_torques)
        feasible, actuation, _ = affine.evaluate(sets)
        largest = np.abs(actuation).max(axis=2)
        previous_counts, previous_torques = free_counts, free_torques
        for quantile in (0.7, 0.3):  # decreasing limits
            limit, margin = limit_between(largest[feasible], quantile)
            assert margin > LIMIT_MARGIN * max(1.0, limit)
            counts, torques = count_feasible(affine, *axes, torque_limit=limit)
            # fewer feasible grasps, and the torque sum over a subset of them (rounding is
            # monotone and the order of summation is the same, so the bound is exact)
            assert np.all(counts <= previous_counts) and np.all(torques <= previous_torques)
            assert np.any(counts < previous_counts) and counts.max() > 0
            expected = affine.evaluate(sets, limit)[0]
            assert np.array_equal(counts.reshape(-1), expected.sum(axis=0))  # exact pruning
            with monkeypatch.context() as patch:
                patch.setattr(kernel_module, "FUSED_FINGERS", None)
                generic = count_feasible(affine, *axes, torque_limit=limit)
            assert np.array_equal(generic[0], counts)
            assert np.allclose(generic[1], torques, rtol=1e-12, atol=0)
            previous_counts, previous_torques = counts, torques
            # rows the torque bound prunes: none of their sets is feasible under the limit
            k2, d2 = (a.reshape(-1) for a in np.meshgrid(axes[0], axes[1], indexing="ij"))
            k3, d3 = (a.reshape(-1) for a in np.meshgrid(axes[2], axes[3], indexing="ij"))
            quantities = affine.coefficients.shape[1]
            shifted = np.empty((len(k2), quantities))
            second = np.empty((quantities, len(k3)))
            layout = (affine.cable_count, affine.actuator_count)
            by_row = expected.reshape(len(rows), len(k2), len(k3))
            for g in range(len(rows)):
                kernel_module._tables(
                    affine.coefficients, g, k2, k2 * d2, k3, k3 * d3, shifted, second
                )
                low, high = second.min(axis=1), second.max(axis=1)
                for i in range(len(k2)):
                    dead = kernel_module._row_is_dead(shifted[i], low, high, *layout, limit)
                    if dead and not kernel_module._row_is_dead(
                        shifted[i], low, high, *layout, np.inf
                    ):
                        pruned_by_torque += 1
                        assert not by_row[g, i].any()
    assert pruned_by_torque > 0


def test_explore_with_a_torque_limit_maps_the_whole_slice_under_it():
    hand = paper_hand()
    workspace_slice = make_slice(hand, "orientation", 31)
    grid = paper_grid(SMALL_STEPS)
    free = explore(hand, workspace_slice=workspace_slice, grid=grid, stride=2)
    limit = 3.0
    limited = explore(
        hand, workspace_slice=workspace_slice, grid=grid, stride=2, torque_limit=limit
    )
    assert free.summary()["torque_limit"] is None
    assert limited.summary()["torque_limit"] == limit
    assert np.all(limited.feasible_counts <= free.feasible_counts)
    assert np.any(limited.feasible_counts < free.feasible_counts)
    _, grasps = reachable_grasps(hand, workspace_slice.poses)
    for name, parameters in PAPER_DESIGNS.items():
        design = hand_design(hand, parameters)
        mapped = map_workspace(hand, workspace_slice, design, grasps=grasps, torque_limit=limit)
        assert limited.paper_parameter_percents[name] == mapped.feasible_percent
        assert mapped.feasible_percent <= free.paper_parameter_percents[name]
    best = hand_design(hand, {k: limited.best[k] for k in ("K2", "K3", "delta2", "delta3", "r")})
    mapped = map_workspace(hand, workspace_slice, best, grasps=grasps, torque_limit=limit)
    assert limited.best_percent == mapped.feasible_percent
    # the counts at both winners, against solve_statics and the limit applied afterwards
    sampled = sample_grasps(hand, workspace_slice, grasps, "whole", 2)
    bites = False
    for result in (limited, free):
        index = pick_best(result.feasible_counts, result.total_torques)
        reference = statics_of(
            hand, sampled, np.arange(len(sampled.indices)), grid.point(index), PAPER_LOAD
        )
        gap = np.abs(reference.max_actuation_torque[reference.feasible] - limit).min()
        assert gap > LIMIT_MARGIN * limit
        within = reference.feasible & (reference.max_actuation_torque <= limit)
        assert limited.feasible_counts[index] == within.sum()
        bites |= bool(within.sum() < reference.feasible.sum())
    assert bites


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf"])
def test_cli_bad_torque_limit_is_one_line_and_exit_2(capsys, value):
    argv = ["explore", *SMALL_CLI, "--steps", SMALL_STEPS_TEXT, "--torque-limit", value]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "torque limit: need a positive number" in err
    with pytest.raises(InvalidInput, match="torque limit"):
        explore(paper_hand(), torque_limit=float(value))


def test_resume_with_another_torque_limit_is_refused(tmp_path, capsys):
    base = ["explore", *SMALL_CLI, "--steps", SMALL_STEPS_TEXT, "--json"]
    unlimited, limited = tmp_path / "free.npz", tmp_path / "limited.npz"
    assert main([*base, "--save", str(unlimited)]) == 0
    assert main([*base, "--torque-limit", "2", "--save", str(limited)]) == 0
    capsys.readouterr()
    for saved, extra, match in (
        (unlimited, ["--torque-limit", "2"], "torque limit is null there, 2.0 here"),
        (limited, [], "torque limit is 2.0 there, null here"),
        (limited, ["--torque-limit", "2.5"], "torque limit is 2.0 there, 2.5 here"),
    ):
        assert main([*base, *extra, "--resume", str(saved)]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "different run" in err and match in err
    assert main([*base, "--torque-limit", "2", "--resume", str(limited)]) == 0
    assert json.loads(capsys.readouterr().out)["torque_limit"] == 2.0
    # a file written before the identity had a torque limit comes from a run without one
    with np.load(unlimited) as data:
        contents = {key: data[key] for key in data.files}
    identity = json.loads(str(contents["identity"]))
    del identity["torque limit"]
    contents["identity"] = np.array(json.dumps(identity, sort_keys=True))
    older = tmp_path / "older.npz"
    np.savez(older, **contents)
    assert read_checkpoint(older, {**identity, "torque limit": None}).identity["grid"]
    with pytest.raises(ResumeMismatch, match="torque limit is null there, 2.0 here"):
        read_checkpoint(older, {**identity, "torque limit": 2.0})


# --- the design space follows the model's cables --------------------------------------------------


def rerouted_hand(hand, joints):
    """The hand with each finger's cable over other joints (positions within the finger)."""
    from parallelgrasp.model.hand import Actuator

    actuators = []
    for actuator in hand.actuators:
        if actuator.is_cable:
            finger_start = actuator.joint_indices[0] - 1  # the paper's cable starts at joint 2
            actuators.append(
                Actuator(
                    actuator.name,
                    tuple(finger_start + j for j in joints),
                    actuator.reductions,
                )
            )
        else:  # the base motor moves to a joint the cable leaves
            finger_start = actuator.joint_indices[0]
            spare = next(j for j in range(3) if j not in joints)
            actuators.append(Actuator(actuator.name, (finger_start + spare,), actuator.reductions))
    return dataclasses.replace(hand, actuators=tuple(actuators))


def test_design_space_is_read_from_the_model_cables():
    hand = paper_hand()
    assert design_space(hand).names == ("K2", "K3", "delta2", "delta3", "r")
    rerouted = rerouted_hand(hand, (0, 1))
    space = design_space(rerouted)
    assert space.spring_joints == (0, 1)
    assert space.names == ("K1", "K2", "delta1", "delta2", "r")
    grid = design_grid(parse_steps("K1=2,K2=2,delta1=2,delta2=2,r=2", space), space=space)
    assert set(grid.values) == set(space.names)
    with pytest.raises(UnknownParameter, match="unknown parameter 'K3'"):
        parse_steps("K3=2", space)
    with pytest.raises(InvalidInput, match="K2, K3, delta2, delta3, r; the model's design space"):
        explore(rerouted, "orientation", grid=paper_grid(SMALL_STEPS))


def test_search_of_a_rerouted_cable_agrees_with_solve_statics_pair_by_pair():
    hand = rerouted_hand(paper_hand(), (0, 1))
    space = design_space(hand)
    rng = np.random.default_rng(5)
    _, grasps = slice_grasps(hand, "orientation", 31)
    rows = np.arange(len(grasps.indices))  # few grasps are feasible with this routing: all
    fixed = hand_design(hand)
    agreed = feasible = 0
    for _ in range(10):
        parameters = {
            "K1": rng.uniform(0, 3),
            "K2": rng.uniform(0, 3),
            "delta1": rng.uniform(0, np.pi / 2),
            "delta2": rng.uniform(0, np.pi / 2),
            "r": rng.uniform(0.1, 3),
        }
        affine = affine_statics(
            hand,
            grasps.joint_angles[rows],
            grasps.screws[rows],
            grasps.positions[rows],
            grasps.contact_points[rows],
            parameters["r"],
            PAPER_LOAD,
            fixed,
        )
        fast, _, _ = affine.evaluate(space.spring_values(parameters)[None, :])
        general = statics_of(hand, grasps, rows, parameters, PAPER_LOAD).feasible
        agreed += int((fast[:, 0] == general).sum())
        feasible += int(general.sum())
    assert agreed == 10 * len(rows)
    assert 0 < feasible < 10 * len(rows)  # both answers occur, so the comparison has teeth


def test_a_model_outside_the_compiled_search_is_refused_by_what_it_has():
    hand = paper_hand()
    motors = tuple(Actuator(f"motor{j}", (j,), (1.0,)) for j in range(hand.joint_count))
    with pytest.raises(InvalidInput, match="has no cable actuator"):
        explore(dataclasses.replace(hand, actuators=motors), "orientation")
    four = variant_hand(finger_count="4")
    with pytest.raises(InvalidInput, match="8 actuators: the design search solves eq. .6. square"):
        explore(four, "orientation")
