"""Redundant actuation (eq. 5), full actuation, torque limits, and hands beyond the paper's."""

import json

import numpy as np
import pytest
from scipy.optimize import linprog

from parallelgrasp import InvalidInput, load_hand, orientation_slice, position_slice
from parallelgrasp.cli import main
from parallelgrasp.kinematics import fingertip_jacobians, has_closed_form
from parallelgrasp.model import default_model_path
from parallelgrasp.screws import screw_jacobian
from parallelgrasp.statics import (
    PAPER_LOAD,
    hand_actuation,
    hand_design,
    solve_statics,
    spring_torques,
)
from parallelgrasp.workspace import map_workspace, reachable_grasps

from .builders import paper_hand, variant_hand

TILTED = default_model_path().parent / "tilted_hand.urdf.xacro"


def _grasps(hand, resolution=21, method="closed_form"):
    return reachable_grasps(hand, orientation_slice(resolution).poses, method)[1]


def _solve(hand, grasps, **options):
    return solve_statics(
        hand,
        grasps.joint_angles,
        grasps.screws,
        grasps.positions,
        grasps.contact_points,
        jacobians=grasps.jacobians,
        **options,
    )


def test_full_actuation_solutions_are_in_equilibrium_and_inside_the_cones():
    hand = paper_hand()
    result = _solve(hand, _grasps(hand), actuation="full")
    ok = result.feasible
    assert ok.sum() > 100
    assert result.equilibrium_residual()[ok].max() < 1e-9
    # exact cone of eq. (8), no tolerance: the conic program keeps a 1e-7 force margin
    assert np.all(result.tangential_forces[ok] <= hand.friction * result.normal_forces[ok])
    assert np.all(result.normal_forces[ok] > 0)
    assert result.fingertip_wrench_residual()[ok].max() < 1e-9


def _polygon_minmax(hand, grasps, i, facets, inner):
    """min max |tau| with each cone replaced by a polygon (inscribed or circumscribed), HiGHS."""
    design = hand_design(hand)
    n, s, m = hand.finger_count, hand.joints_per_finger, hand.joint_count
    screws = grasps.screws[i]
    springs = spring_torques(design, grasps.joint_angles[i : i + 1])[0]
    external = PAPER_LOAD.about_palm(grasps.positions[i : i + 1])[0]
    normals = grasps.positions[i] - grasps.contact_points[i]
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    rows, rhs = [], []
    radius = hand.friction * (np.cos(np.pi / facets) if inner else 1.0 / 1.0)
    scale = 1.0 if inner else 1.0 / np.cos(np.pi / facets)
    for k in range(n):
        helper = np.array([0.0, 0.0, 1.0]) if abs(normals[k, 2]) < 0.9 else np.array([1.0, 0, 0])
        t1 = np.cross(normals[k], helper)
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(normals[k], t1)
        force_rows = np.zeros((3, m))
        force_rows[:, k * s : (k + 1) * s] = screws[:3, k * s : (k + 1) * s]
        for phi in 2 * np.pi * np.arange(facets) / facets:
            direction = np.cos(phi) * t1 + np.sin(phi) * t2
            row = (direction - radius * scale * normals[k]) @ force_rows
            rows.append(np.r_[row, 0.0])
            rhs.append(-row @ springs)
    box = np.vstack([np.c_[np.eye(m), -np.ones(m)], np.c_[-np.eye(m), -np.ones(m)]])
    result = linprog(
        np.r_[np.zeros(m), 1.0],
        A_ub=np.vstack([rows, box]),
        b_ub=np.r_[rhs, np.zeros(2 * m)],
        A_eq=np.c_[screws, np.zeros(6)],
        b_eq=-external - screws @ springs,
        bounds=[(None, None)] * (m + 1),
        method="highs",
    )
    return result.fun if result.status == 0 else np.inf


def test_min_max_torque_is_sandwiched_by_polygonal_cones():
    # Inscribed polygons shrink each cone (an upper bound on the optimum), circumscribed ones
    # enlarge it (a lower bound): an independent check of the conic program's optimality.
    hand = paper_hand()
    grasps = _grasps(hand, 11)
    result = _solve(hand, grasps, actuation="full")
    rng = np.random.default_rng(3)
    for i in rng.choice(np.flatnonzero(result.feasible), 8, replace=False):
        ours = result.max_actuation_torque[i]
        lower = _polygon_minmax(hand, grasps, i, 64, inner=False)
        upper = _polygon_minmax(hand, grasps, i, 64, inner=True)
        assert lower <= ours * (1 + 1e-6) and ours <= upper * (1 + 1e-6)
        # 64 facets: the cone radius changes by 1 - cos(pi/64) ~ 0.12 %
        assert upper - lower < 0.02 * ours


def test_cable_feasible_implies_full_feasible_and_full_torques_are_no_larger():
    hand = paper_hand()
    grasps = _grasps(hand)
    cable = _solve(hand, grasps)
    full = _solve(hand, grasps, actuation="full")
    assert cable.feasible.any()
    assert not np.any(cable.feasible & ~full.feasible)
    both = cable.feasible
    assert np.all(full.max_actuation_torque[both] <= cable.max_actuation_torque[both] * (1 + 1e-6))


def test_torque_limit_is_honoured_by_both_solvers():
    hand = paper_hand()
    grasps = _grasps(hand)
    for actuation in ("cable", "full"):
        free = _solve(hand, grasps, actuation=actuation)
        limit = float(np.median(free.max_actuation_torque[free.feasible]))
        limited = _solve(hand, grasps, actuation=actuation, torque_limit=limit)
        assert limited.feasible.sum() < free.feasible.sum()
        assert np.all(limited.max_actuation_torque[limited.feasible] <= limit * (1 + 1e-9))
        assert not np.any(limited.feasible & ~free.feasible)


def test_kinematic_workspaces_do_not_depend_on_actuation():
    hand = paper_hand()
    workspace_slice = position_slice(hand, 9)
    cable = map_workspace(hand, workspace_slice)
    full = map_workspace(hand, workspace_slice, actuation="full")
    assert np.array_equal(cable.kinematic, full.kinematic)
    assert set(cable.summary()) == set(full.summary())


def test_four_finger_hand_screws_match_closed_form_and_solve_redundantly():
    hand = variant_hand(finger_count=4)
    grasps = _grasps(hand, 15)
    closed, _ = screw_jacobian(hand, grasps.joint_angles, "closed_form")
    assert np.abs(grasps.screws - closed).max() < 1e-9
    assert hand_actuation(hand).count == 8
    result = _solve(hand, grasps)
    assert result.feasible.any()
    assert result.equilibrium_residual()[result.feasible].max() < 1e-9
    assert np.all(result.actuation_torques[result.feasible][:, 1::2] >= 0)  # cables pull


def test_tilted_model_has_no_closed_form_but_consistent_pinocchio_screws():
    hand = load_hand(TILTED)
    assert not has_closed_form(hand)
    grasps = _grasps(hand, 15, method="pinocchio")
    assert len(grasps.indices) > 20
    jacobians, tips = fingertip_jacobians(hand, grasps.joint_angles)
    assert np.abs(tips - grasps.contact_points).max() < 1e-9  # numeric IK closed the loops
    n, s = hand.finger_count, hand.joints_per_finger
    forces = grasps.screws[:, :3, :].reshape(len(tips), 3, n, s).transpose(0, 2, 1, 3)
    reciprocity = np.einsum("nkij,nkil->nkjl", jacobians, forces) - np.eye(s)
    assert np.abs(reciprocity).max() < 1e-9
    # central differences of the fingertip positions, step 1e-6: truncation ~1e-12, rounding ~1e-10
    step = 1e-6
    angles = grasps.joint_angles[:5]
    for j in range(hand.joint_count):
        shift = np.zeros(hand.joint_count)
        shift[j] = step
        _, ahead = fingertip_jacobians(hand, angles + shift)
        _, behind = fingertip_jacobians(hand, angles - shift)
        k, column = divmod(j, s)
        numeric = (ahead[:, k] - behind[:, k]) / (2 * step)
        assert np.abs(numeric - jacobians[:5, k, :, column]).max() < 1e-7


def test_cli_full_actuation_and_bad_torque_limit(capsys):
    assert (
        main(["workspace", "orientation", "--resolution", "9", "--actuation", "full", "--json"])
        == 0
    )
    assert '"actuation": "full"' in capsys.readouterr().out
    assert main(["statics", "--pose", "0", "0", "1", "0", "0", "0", "--torque-limit", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "torque limit" in err[0]
    with pytest.raises(InvalidInput, match="actuation"):
        hand_actuation(paper_hand(), "hydraulic")


def test_workspace_json_keys_are_the_same_for_every_model_and_actuation(capsys):
    keys = []
    variants = ([], ["--model", str(TILTED)], ["--set", "finger_count=4"], ["--actuation", "full"])
    for extra in variants:
        assert main(["workspace", "orientation", "--resolution", "7", "--json", *extra]) == 0
        summary = json.loads(capsys.readouterr().out)
        keys.append((set(summary), set(summary["parameters"])))
    assert all(k == keys[0] for k in keys)
