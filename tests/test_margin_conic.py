"""The disturbance margin of problems that are not square: rays through the loads held."""

import functools
import json

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.statics import Load, SoftContact, disturbance_margin
from parallelgrasp.statics.margin import MARGIN_PARTS
from parallelgrasp.statics.margin_conic import TOLERANCE, ray_margin
from parallelgrasp.workspace import make_slice, map_workspace
from tests import conic_reference
from tests.builders import paper_hand, variant_hand

NOMINAL = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
PROBLEMS = {
    "full": {"actuation": "full", "torque_limit": 2.0},
    "soft": {"contact": SoftContact(0.05)},
    "square": {},
    "four fingers": {},  # twelve joints, eight cables: not square
}
# Each ray is one barrier solve to a relative gap of 1e-9 (its upper bound adds that gap), and
# clarabel's to 1e-10: the two meet a ray's length to ~1e-8 (measured: the nearest ray's within
# 4.1e-8 of the upper bound, no clarabel ray below the lower bound). 1e-6 leaves room.
ROUNDING = 1e-6


@functools.cache
def statics(name):
    hand = variant_hand(finger_count=4) if name == "four fingers" else paper_hand()
    slice_ = make_slice(hand, "orientation", 11)
    return map_workspace(hand, slice_, load=Load(NOMINAL), **PROBLEMS[name]).statics


@functools.cache
def conic_margin(name, part):
    """Every feasible grasp of the case's slice and its ray margin (lower, upper, nearest)."""
    result = statics(name)
    rows = np.flatnonzero(result.feasible)
    problem = result.problem.rows(rows)
    return problem, ray_margin(problem, np.ones(len(rows), bool), MARGIN_PARTS[part])


@pytest.mark.parametrize("part", ["force", "moment"])
@pytest.mark.parametrize("name", ["full", "soft", "four fingers"])
def test_the_conic_margin_agrees_with_clarabel_rays_over_loads_on_the_ball(name, part):
    assert statics(name).solver == "conic"
    problem, (lower, upper, nearest) = conic_margin(name, part)
    assert problem.batch >= 11  # 11 (full), 23 (soft), 25 (four fingers): 59 grasps in all
    assert np.all(upper - lower <= TOLERANCE * upper) and np.all(lower > 0)
    axes, system = MARGIN_PARTS[part], problem.equality_system()
    rng = np.random.default_rng(4)
    for i in range(problem.batch):
        directions = rng.normal(size=(16, 3))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        directions = np.vstack([directions, nearest[i]])
        lengths = [  # clarabel's exact ray lengths: what a bisection on "held?" converges to
            conic_reference.ray_length(problem, i, axes, u, 4 * upper[i] + 1, system)
            for u in directions
        ]
        assert min(lengths) >= lower[i] * (1 - ROUNDING)  # no nearer boundary: the ball is held
        # and the nearest ray is the barrier's: a load just beyond the upper bound is lost
        assert lengths[-1] == pytest.approx(upper[i], rel=ROUNDING)


def test_on_a_square_problem_the_conic_rays_give_the_square_margin():
    result = statics("square")
    assert result.solver == "square"
    rows = np.flatnonzero(result.feasible)[::3]
    exact = disturbance_margin(result.rows(rows))
    assert exact.method == "square, exact"
    for part, axes in MARGIN_PARTS.items():
        lower, upper, _ = ray_margin(result.problem.rows(rows), np.ones(len(rows), bool), axes)
        truth = getattr(exact, part)
        # the bounds bracket the exact margin (up to the rays' 1e-9 gap) within the tolerance
        assert np.all(lower <= truth * (1 + 1e-8)) and np.all(upper >= truth * (1 - 1e-8))
        assert np.all(upper - lower <= TOLERANCE * upper)


@pytest.mark.parametrize("name", ["full", "soft"])
def test_the_conic_margin_is_zero_where_the_nominal_grasp_is_infeasible(name):
    result = statics(name)
    infeasible = ~result.feasible
    assert infeasible.any() and result.feasible.any()
    rows = np.r_[np.flatnonzero(infeasible)[:4], np.flatnonzero(result.feasible)[:2]]
    margin = disturbance_margin(result.rows(rows))
    assert margin.method.startswith("conic rays") and margin.tolerance == TOLERANCE
    for part in ("force", "moment"):
        values, uppers = getattr(margin, part), getattr(margin, f"{part}_upper")
        assert np.all(values[:4] == 0) and np.all(uppers[:4] == 0)
        assert np.all(values[4:] > 0) and np.all(uppers[4:] >= values[4:])
    assert np.isnan(margin.cone_jacobian).all()  # the closed form needs the square problem


def test_statics_json_reports_the_conic_margin_and_its_bounds(capsys):
    pose = ["--pose", "0", "0", "1.15", "0", "0.2", "0.1"]
    assert main(["statics", *pose, "--contact", "soft", "--torsional-friction", "0.05",
                 "--json"]) == 0  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    margin = out["disturbance_margin"]
    assert out["feasible"] and margin["method"].startswith("conic rays")
    assert margin["relative_tolerance"] == TOLERANCE
    for part in ("force", "moment"):
        assert 0 < margin[part] <= margin[f"{part}_upper"]
        assert margin[f"{part}_upper"] - margin[part] <= TOLERANCE * margin[f"{part}_upper"]
