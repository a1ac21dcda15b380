import contextlib
import dataclasses
import io
import json

import numpy as np
import pytest

from parallelgrasp import PAPER_LOAD, Load, hand_design, make_slice, solve_statics
from parallelgrasp.cli import main
from parallelgrasp.design import PAPER_DESIGNS
from parallelgrasp.design.affine import affine_solution
from parallelgrasp.design.stable import affine_stiffness, check_stable_search
from parallelgrasp.design.stable_kernel import count_stable
from parallelgrasp.errors import InvalidInput
from parallelgrasp.statics import hand_actuation
from parallelgrasp.stiffness import actuator_models, default_length_scale, grasp_stability
from parallelgrasp.workspace import reachable_grasps

from .builders import paper_hand

HAND = paper_hand()
BASES_HELD = "position,force,position,force,position,force"
HAND_ACTUATION = hand_actuation(HAND, "cable", 1.0)


def slice_grasps(name, resolution):
    _, grasps = reachable_grasps(HAND, make_slice(HAND, name, resolution).poses)
    return grasps


def one_grasp_affine(grasps, row, ratio, load):
    pick = [row]
    return affine_solution(
        HAND, grasps.joint_angles[pick], grasps.screws[pick], grasps.positions[pick],
        grasps.contact_points[pick], ratio, load, hand_design(HAND),
        jacobians=grasps.jacobians[pick],
    )  # fmt: skip


def reference(grasps, rows, parameters, models):
    design = hand_design(HAND, parameters)
    statics = solve_statics(
        HAND, grasps.joint_angles[rows], grasps.screws[rows], grasps.positions[rows],
        grasps.contact_points[rows], design, PAPER_LOAD, jacobians=grasps.jacobians[rows],
    )  # fmt: skip
    stability = grasp_stability(statics, models)
    return statics, stability, default_length_scale(statics)


@pytest.mark.parametrize(
    ("slice_name", "resolution", "spec"),
    [
        ("position", 15, "position,elastic:10,position,elastic:10,position,elastic:10"),
        ("position", 15, "elastic:10"),
        ("orientation", 41, "elastic:3,position,elastic:3,force,elastic:3,position"),
    ],
)
def test_stable_count_agrees_with_grasp_stability_pair_by_pair(slice_name, resolution, spec):
    rng = np.random.default_rng(20)
    grasps = slice_grasps(slice_name, resolution)
    outcomes = {"stable": 0, "unstable": 0, "infeasible": 0}
    sets = [PAPER_DESIGNS["eq15" if slice_name == "orientation" else "eq16"]]
    for _ in range(3):
        k2, k3 = rng.uniform(0, 3, 2)
        d2, d3 = rng.uniform(0, np.pi / 2, 2)
        sets.append({"K2": k2, "K3": k3, "delta2": d2, "delta3": d3, "r": rng.uniform(0.1, 3)})
    everywhere = reference(grasps, slice(None), sets[0], actuator_models(spec, HAND_ACTUATION))
    # half of the grasps feasible under the paper's set: the stability test is exercised
    feasible_rows = np.flatnonzero(everywhere[0].feasible)
    rows = np.r_[
        rng.choice(feasible_rows, 10, replace=False),
        rng.choice(len(grasps.indices), 10, replace=False),
    ]
    for parameters in sets:
        k2, k3, d2, d3, ratio = (parameters[k] for k in ("K2", "K3", "delta2", "delta3", "r"))
        models = actuator_models(spec, hand_actuation(HAND, "cable", ratio))
        statics, stability, scale = reference(grasps, rows, parameters, models)
        for position, row in enumerate(rows):
            affine = one_grasp_affine(grasps, row, ratio, PAPER_LOAD)
            stiffness = affine_stiffness(affine, models, scale)
            counts, torques = count_stable(
                affine.statics(), stiffness, [k2], [d2], [k3], [d3], workers=1
            )
            expected = statics.feasible[position] and stability.stable[position]
            assert counts.sum() == int(expected)
            if expected:
                overall = np.abs(statics.actuation_torques[position]).sum()
                assert abs(torques.sum() - overall) <= 1e-9
            # the numpy reference of the kernel agrees on stability alone
            sets = np.array([[k2, d2, k3, d3]])
            if not statics.singular[position]:
                assert stiffness.stable(sets)[0, 0] == stability.stable[position]
            key = "infeasible" if not statics.feasible[position] else (
                "stable" if expected else "unstable"
            )  # fmt: skip
            outcomes[key] += 1
    assert outcomes["stable"] >= 2 and outcomes["unstable"] + outcomes["infeasible"] >= 2


def test_stable_counts_over_many_grasps_do_not_depend_on_threads_and_match_numpy():
    grasps = slice_grasps("position", 15)
    affine = affine_solution(
        HAND, grasps.joint_angles, grasps.screws, grasps.positions, grasps.contact_points, 1.7,
        PAPER_LOAD, hand_design(HAND), jacobians=grasps.jacobians,
    )  # fmt: skip
    models = actuator_models(BASES_HELD, affine.problem.actuation)
    stiffness = affine_stiffness(affine, models, 0.375)
    statics = affine.statics()
    grid = (np.linspace(0, 3, 3), np.linspace(0, 1.5, 2), np.linspace(0, 3, 4), [0.0, 0.7])
    counts, torques = count_stable(statics, stiffness, *grid)
    single, single_torques = count_stable(statics, stiffness, *grid, workers=1)
    assert np.array_equal(counts, single) and np.array_equal(torques, single_torques)
    sets = np.array(
        [[a, b, c, d] for a in grid[0] for b in grid[1] for c in grid[2] for d in grid[3]]
    )
    feasible, _, _ = statics.evaluate(sets)
    expected = (feasible & stiffness.stable(sets)).sum(axis=0).reshape(counts.shape)
    assert np.array_equal(counts, expected)
    assert 0 < counts.sum() < feasible.sum()


def run_cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


SMALL = ["--steps", "K2=3,K3=3,delta2=2,delta3=2,r=3", "--resolution", "21"]


def test_explore_require_stable_counts_no_more_than_feasible():
    code, out, _ = run_cli(["explore", "position", *SMALL, "--json"])
    assert code == 0
    plain = json.loads(out)
    code, out, _ = run_cli(
        ["explore", "position", *SMALL, "--require", "stable", "--actuator-model", "elastic:10",
         "--json"]
    )  # fmt: skip
    assert code == 0
    stable = json.loads(out)
    assert stable["require"] == "stable" and plain["require"] == "feasible"
    assert stable["actuator_model"] == ["elastic:10"] * 6
    assert 0 < stable["best"]["feasible_count"] <= plain["best"]["feasible_count"]
    assert stable["best_percent"] <= plain["best_percent"] + 1e-9


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--require", "stable", "--load-point", "palm"], "force at the object centre"),
        (["--require", "stable", "--load", "0", "0", "-1", "0.1", "0", "0"], "no moment"),
        (["--actuator-model", "position"], "changes nothing without --require stable"),
        (["--require", "stable", "--refine"], "not searched with --refine"),
    ],
)
def test_explore_require_stable_refusals_are_one_line(extra, match):
    code, _, err = run_cli(["explore", "position", *SMALL, *extra])
    assert code == 2
    assert match in err and len(err.strip().splitlines()) == 1


def test_require_takes_only_feasible_or_stable():
    code, _, err = run_cli(["explore", "position", *SMALL, "--require", "robust"])
    assert code == 2 and "invalid choice: 'robust'" in err


@pytest.mark.parametrize(
    ("change", "match"),
    [({"contact_model": "soft"}, "soft contacts"), ({"fingers": "four"}, "three joints")],
)
def test_stable_search_refuses_soft_contacts_and_non_square_fingers(change, match):
    hand = HAND
    if "contact_model" in change:
        hand = dataclasses.replace(HAND, contact_model="soft")
    else:
        finger = HAND.fingers[0]
        longer = dataclasses.replace(finger, joint_names=(*finger.joint_names, "extra"))
        hand = dataclasses.replace(HAND, fingers=(longer, *HAND.fingers[1:]))
    with pytest.raises(InvalidInput, match=match):
        check_stable_search(hand, PAPER_LOAD)
    with pytest.raises(InvalidInput, match="palm"):
        check_stable_search(HAND, Load(PAPER_LOAD.wrench, "palm"))
