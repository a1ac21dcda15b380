"""Objectives: which member of an indeterminate grasp's family the statics report.

Held to an independent conic solver (clarabel, :mod:`tests.conic_reference`): the smallest
sum of squared normal forces as a quadratic program, the largest smallest friction margin by
a bisection on the margin as :func:`parallelgrasp.statics.friction_margin` defines it (not
the ratio the barrier iterates on).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from parallelgrasp import load_hand, make_slice
from parallelgrasp.errors import InvalidInput
from parallelgrasp.statics import (
    OBJECTIVES,
    MaxMargin,
    MinForce,
    MinTorque,
    Objective,
    SoftContact,
    objective,
    solve_problem,
)
from parallelgrasp.workspace import reachable_grasps

from . import conic_reference

OBJECTIVE_CLASSES = (MinTorque(), MaxMargin(), MinForce())
# Torque limits of the cases: with full actuation between the smallest largest torques of
# the slice's grasps (about 1.7 to 2.6: some held, the limit bites on others); with soft
# fingers and cables above all of them (about 2.7 to 2.9: the cables leave the freedom).
FULL_LIMIT = 2.5
SOFT_LIMIT = 3.0
# Margins are scale-free, in [-1 - mu, mu]; the barrier and the bisection both end within
# about 1e-9 of the optimum, a margin within a few 1e-9: 1e-7 tests them, not rounding.
MARGIN_TOLERANCE = 1e-7
# The barrier stops at a relative duality gap of 1e-9 and clarabel at 1e-10: the optimum of
# a quadratic program of well-scaled data agrees to about 1e-8 relative.
FORCE_TOLERANCE = 1e-6


@pytest.fixture(scope="module")
def paper():
    hand = load_hand()
    _, grasps = reachable_grasps(hand, make_slice(hand, "orientation", 9).poses)
    return hand, grasps


def _solve(paper, objective_, **options):
    hand, grasps = paper
    return grasps.statics(hand, objective=objective_, **options)


CASES = {
    "full actuation": {"actuation": "full", "torque_limit": FULL_LIMIT},
    "soft contact": {"contact": SoftContact(0.05), "torque_limit": SOFT_LIMIT},
}


def test_words_round_trip_and_unknown_words_are_refused():
    assert [objective(name).describe() for name in OBJECTIVES] == list(OBJECTIVES)
    assert {o.describe() for o in OBJECTIVE_CLASSES} == {"min-torque", "max-margin", "min-force"}
    with pytest.raises(InvalidInput, match="objective: expected one of min-torque"):
        objective("max_margin")


def test_a_problem_refuses_what_is_not_an_objective(paper):
    with pytest.raises(InvalidInput, match="expected an Objective"):
        _solve(paper, "max-margin")
    with pytest.raises(InvalidInput, match="expected an Objective"):
        _solve(paper, Objective())  # the base class optimises nothing


def test_square_problems_give_one_answer_whatever_the_objective(paper):
    """The paper's hand (six cables, point contacts): eq. (6) and the conic path agree."""
    square = _solve(paper, MinTorque())
    assert square.solver == "square" and square.feasible.any()
    for chosen in OBJECTIVE_CLASSES:
        conic = _solve(paper, chosen, solver="conic")
        assert conic.describe()["objective"] == chosen.describe()
        np.testing.assert_array_equal(conic.feasible, square.feasible)
        held = square.feasible
        scale = np.abs(square.efforts[held]).max()
        np.testing.assert_allclose(conic.efforts[held], square.efforts[held], atol=1e-9 * scale)


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_max_margin_raises_the_smallest_margin_within_the_limits(paper, case):
    torque = _solve(paper, MinTorque(), **CASES[case])
    margin = _solve(paper, MaxMargin(), **CASES[case])
    assert margin.describe()["objective"] == "max-margin"
    np.testing.assert_array_equal(margin.feasible, torque.feasible)
    held = torque.feasible
    assert held.sum() >= 5 and (~held).any()  # held somewhere, not everywhere
    before, after = torque.friction_margin[held], margin.friction_margin[held]
    assert np.all(after >= before - MARGIN_TOLERANCE)
    edge = before < MARGIN_TOLERANCE  # min-torque presses these onto a cone's edge
    assert edge.any()
    assert np.all(after[edge] > before[edge] + MARGIN_TOLERANCE)
    # every torque within its limit, and the equilibrium still held
    assert np.all(margin.over_limit()[held] <= 1e-9 * CASES[case]["torque_limit"])
    assert np.all(margin.equilibrium_residual()[held] < 1e-9)


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_min_force_gives_the_smallest_squared_normal_forces(paper, case):
    forces = _solve(paper, MinForce(), **CASES[case])
    held = np.flatnonzero(forces.feasible)
    assert held.size >= 5
    ours = (forces.normal_forces[held] ** 2).sum(axis=1)
    problem = forces.problem
    system = problem.equality_system()
    for row, value in zip(held, ours, strict=True):
        feasible, optimum, normals = conic_reference.min_force(problem, int(row), system)
        assert feasible
        assert value == pytest.approx(optimum, rel=FORCE_TOLERANCE)
        # strictly convex in the normal forces: they are unique
        np.testing.assert_allclose(
            forces.normal_forces[row], normals, atol=1e-4 * np.abs(normals).max()
        )
    for other in (MinTorque(), MaxMargin()):  # the others press harder
        squares = (_solve(paper, other, **CASES[case]).normal_forces[held] ** 2).sum(axis=1)
        assert np.all(squares >= ours * (1 - FORCE_TOLERANCE))


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_max_margin_matches_a_bisection_on_the_margin(paper, case):
    margin = _solve(paper, MaxMargin(), **CASES[case])
    held = np.flatnonzero(margin.feasible)
    rows = held[:: max(1, held.size // 6)]  # a few grasps: each is a 30-step bisection
    for row in rows:
        low, high = conic_reference.max_margin(margin.problem, int(row))
        assert high - low < 1e-5, (row, low, high)  # the bisection settled
        assert low - MARGIN_TOLERANCE <= margin.friction_margin[row] <= high + MARGIN_TOLERANCE


def test_max_margin_needs_a_torque_limit_where_the_problem_has_freedom(paper):
    with pytest.raises(InvalidInput, match="max-margin: needs a torque limit"):
        _solve(paper, MaxMargin(), actuation="full")
    square = _solve(paper, MaxMargin())  # no freedom: nothing to choose, nothing refused
    assert square.feasible.any()


def test_max_margin_refuses_a_cone_of_linear_rows(paper):
    from .test_contact_models import PyramidContact

    with pytest.raises(InvalidInput, match="one second-order cone"):
        _solve(paper, MaxMargin(), actuation="full", torque_limit=FULL_LIMIT,
               contact=PyramidContact())  # fmt: skip


def test_the_objective_travels_with_the_problem(paper):
    result = _solve(paper, MinForce(), actuation="full")
    again = solve_problem(result.problem.rows(np.arange(3)))
    assert again.problem.objective == MinForce()
    replaced = dataclasses.replace(result.problem, objective=MinTorque())
    assert solve_problem(replaced).describe()["objective"] == "min-torque"


OBJECTIVE_COMMANDS = {
    "statics": ["--pose", "0", "0", "1.15", "0", "0", "0"],
    "stiffness": ["--pose", "0", "0", "1.15", "0", "0", "0"],
    "simulate": ["--pose", "0", "0", "1.15", "0", "0", "0", "--duration", "0.005"],
    "workspace": ["orientation", "--resolution", "5"],
    "indices": ["orientation", "--resolution", "5"],
    "manipulate": ["--from", "0", "0", "1.15", "0", "0", "0", "--to", "0.05", "0.02", "1.1",
                   "0.1", "0.2", "-0.1", "--steps", "3"],
}  # fmt: skip


def test_the_commands_that_solve_statics_offer_the_objectives():
    from parallelgrasp.cli import build_parser

    commands = next(a for a in build_parser()._actions if a.dest == "command").choices
    offering = {
        name
        for name, command in commands.items()
        for action in command._actions
        if action.dest == "objective" and tuple(action.choices) == tuple(OBJECTIVES)
    }
    assert offering == set(OBJECTIVE_COMMANDS)


@pytest.mark.parametrize("command", OBJECTIVE_COMMANDS)
def test_every_command_records_the_objective_it_was_given(capfd, command):
    import json

    from parallelgrasp.cli import main

    argv = [command, *OBJECTIVE_COMMANDS[command], "--actuation", "full", "--torque-limit", "5"]
    assert main([*argv, "--objective", "min-force", "--json"]) == 0
    out, err = capfd.readouterr()
    assert json.loads(out)["objective"] == "min-force", err
