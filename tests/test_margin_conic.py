"""The disturbance margin of problems that are not square: rays through the loads held."""

import dataclasses
import functools
import json

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.statics import Load, SoftContact, disturbance_margin, solve_problem
from parallelgrasp.statics.margin import MARGIN_PARTS
from parallelgrasp.statics.margin_conic import TOLERANCE, ray_margin
from parallelgrasp.workspace import make_slice, map_workspace
from tests.builders import paper_hand, variant_hand

NOMINAL = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
PROBLEMS = {
    "full": {"actuation": "full", "torque_limit": 2.0},
    "soft": {"contact": SoftContact(0.05)},
    "square": {},
    "four fingers": {},  # twelve joints, eight cables: not square
}
# Each ray is one barrier solve to a relative gap of 1e-9, and the general solver decides a
# load held to the same precision: a bisection meets a ray's length to ~1e-8. 1e-6 leaves room.
ROUNDING = 1e-6


@functools.cache
def statics(name):
    hand = variant_hand(finger_count=4) if name == "four fingers" else paper_hand()
    slice_ = make_slice(hand, "orientation", 11)
    return map_workspace(hand, slice_, load=Load(NOMINAL), **PROBLEMS[name]).statics


def held(result, row, offsets, axes):
    """``(K,)`` the general solver holds grasp ``row`` under the nominal load + offsets."""
    problem = result.problem.rows(np.full(len(offsets), row))
    wrenches = np.tile(NOMINAL, (len(offsets), 1))
    wrenches[:, list(axes)] += offsets
    palm = np.array([Load(w).about_palm(p[None])[0] for w, p in zip(wrenches, problem.positions,
                                                                    strict=True)])  # fmt: skip
    return solve_problem(dataclasses.replace(problem, external_wrench=palm), "conic").feasible


def bisect(result, row, directions, axes, high):
    """``(K,)`` the largest offset along each unit direction held (to 2^-28 of the bracket)."""
    low, high = np.zeros(len(directions)), np.full(len(directions), high)
    for _ in range(28):
        middle = 0.5 * (low + high)
        ok = held(result, row, middle[:, None] * directions, axes)
        low, high = np.where(ok, middle, low), np.where(ok, high, middle)
    return low


@pytest.mark.parametrize(
    ("name", "part"),
    [("full", "force"), ("full", "moment"), ("soft", "force"), ("soft", "moment"),
     ("four fingers", "force")],
)  # fmt: skip
def test_the_conic_margin_agrees_with_a_bisection_over_loads_on_the_ball(name, part):
    result = statics(name)
    assert result.solver == "conic"
    axes = MARGIN_PARTS[part]
    rows = np.flatnonzero(result.feasible)[::5][:2]
    assert rows.size == 2
    lower, upper, nearest = ray_margin(result.problem.rows(rows), np.ones(2, bool), axes)
    assert np.all(upper - lower <= TOLERANCE * upper) and np.all(lower > 0)
    rng = np.random.default_rng(4)
    for i, row in enumerate(rows):
        directions = rng.normal(size=(16, 3))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        directions = np.vstack([directions, nearest[i]])
        lengths = bisect(result, row, directions, axes, 4 * upper[i] + 1)
        assert lengths.min() >= lower[i] * (1 - ROUNDING)  # no nearer boundary: the ball is held
        assert lengths[-1] <= upper[i] * (1 + ROUNDING)  # and a load just beyond is lost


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
