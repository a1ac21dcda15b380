"""The general grasp problem: any contact model, any transmission, torque limits.

The equilibrium equations ``A [lambda; e] = b`` (:meth:`.problem.GraspProblem.equality_system`)
leave a family ``x = x0 + N y`` (:mod:`.reduction`). With no freedom (``N`` empty: the square
case) the solution is unique and is tested as it is. Otherwise the hand is statically
indeterminate (a soft finger's moments, a fully actuated hand's internal forces) and a grasp
is feasible when some member has every contact wrench inside its cone, every cable pulling
and every torque within the limit. Among those we report the one the problem's objective
picks (:mod:`.objectives`: by default the one that minimises the largest |actuation torque|).
Both questions are small second-order cone programs in y, solved for all grasps at once
(:mod:`.barrier`): a phase I looks for a strictly feasible y (or proves there is none), a
phase II optimises the objective from there.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from . import barrier
from .constraints import family_constraints, strictly_feasible
from .problem import GraspProblem
from .reduction import reduce_equalities
from .result import StaticsResult, assemble

# Phase II starts at this multiple of the smallest multiple of phase I's point that is
# feasible (at most the point itself). Phase II Newton steps per full-actuation grasp of the
# orientation slice (at GROWTH 16) with 1.5, 2 or 3: 51, 51, 51 without the first-weight
# rule, 45, 47, 50 with it; from the point itself, 67.
PULL_BACK = 1.5


def solve_conic(problem: GraspProblem) -> StaticsResult:
    """Solve every grasp of the problem by its null space and, if it has one, cone programs."""
    matrix, rhs = problem.equality_system()
    if matrix.shape[1] > matrix.shape[2]:
        from ..errors import InvalidInput

        raise InvalidInput(
            "grasp problem",
            f"{matrix.shape[1]} equilibrium equations but only "
            f"{matrix.shape[2]} unknown wrench components and efforts: statically "
            "overdetermined (add actuators or a contact model with more components)",
        )
    scale = np.abs(rhs).max(axis=1)
    scale = np.where(scale > 0, scale, 1.0)
    x0, null, regular = reduce_equalities(matrix, rhs / scale[:, None])
    solution = x0.copy()
    solved = regular.copy()
    blocked = None
    rows = np.flatnonzero(regular)
    if null.shape[2]:
        problem.objective.check(problem)
    if null.shape[2] and rows.size:
        found, y = _feasible_points(problem, x0[rows], null[rows], scale[rows])
        solved[:] = False
        solved[rows[found]] = True
        solution[rows] = x0[rows] + np.einsum("nqd,nd->nq", null[rows], y)
        if problem.torque_limit is not None:  # would the grasps be held without the limit?
            blocked = np.zeros(problem.batch, dtype=bool)
            lost = rows[~found]
        if problem.torque_limit is not None and lost.size:
            free = dataclasses.replace(problem, torque_limit=None)
            blocked[lost] = _strictly_feasible(free, x0[lost], null[lost], scale[lost])
    solution *= scale[:, None]
    c = problem.finger_count * problem.components
    wrenches = solution[:, :c].reshape(problem.batch, problem.finger_count, problem.components)
    return assemble(
        problem, solution[:, c:], wrenches, ~regular, solved, "conic", limit_blocks=blocked
    )


def _feasible_points(
    problem: GraspProblem, x0: np.ndarray, null: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Phase I then phase II; returns which grasps are feasible and their y (zeros elsewhere)."""
    constraints = family_constraints(problem, x0, null, scale)
    batch, d = null.shape[0], null.shape[2]
    found, z, program = strictly_feasible(constraints)
    y = np.zeros((batch, d))
    rows = np.flatnonzero(found)
    if rows.size:
        if rows.size == batch:  # every grasp (full actuation, mostly): views, not copies
            rows = slice(None)
        start = _pulled_back(program.take(rows), z[rows, :d])
        y[rows] = problem.objective.optimise(start, constraints.take(rows))
    return found, y


def _pulled_back(program: barrier.ConeProgram, y: np.ndarray) -> np.ndarray:
    """Phase I's points moved toward y = 0 to :data:`PULL_BACK` times where they enter.

    Phase I stops at its first strictly feasible point, often a single Newton step that
    squeezes the internal forces to near :data:`SEARCH_BOUND`; from there phase II would
    spend its first centring steps coming back.
    """
    inner = np.c_[y, np.zeros(len(y))]  # s = 0: phase I's constraints unrelaxed
    alpha = barrier.entry(program, inner, np.zeros_like(inner))
    return np.minimum(1.0, PULL_BACK * alpha)[:, None] * y


def _strictly_feasible(problem, x0, null, scale) -> np.ndarray:
    """``(N,)`` phase I only: some member of the family meets every constraint."""
    return strictly_feasible(family_constraints(problem, x0, null, scale))[0]
