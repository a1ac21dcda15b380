"""The general grasp problem: any contact model, any transmission, torque limits.

The equilibrium equations ``A [lambda; e] = b`` (:meth:`.problem.GraspProblem.equality_system`)
leave a family ``x = x0 + N y`` (:mod:`.reduction`). With no freedom (``N`` empty: the square
case) the solution is unique and is tested as it is. Otherwise the hand is statically
indeterminate (a soft finger's moments, a fully actuated hand's internal forces) and a grasp
is feasible when some member has every contact wrench inside its cone, every cable pulling
and every torque within the limit. Among those we report the one that minimises the largest
|actuation torque|. Both questions are small second-order cone programs in y, solved for all
grasps at once (:mod:`.barrier`): a phase I looks for a strictly feasible y (or proves there
is none), a phase II minimises the largest torque from there.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from . import barrier
from .problem import GraspProblem
from .reduction import reduce_equalities
from .result import StaticsResult, assemble

# Phase I stops once every constraint holds with this slack (in units of the largest load or
# spring torque); a grasp that is feasible only more tightly still ends feasible when phase I
# converges with a negative slack.
PHASE_ONE_SLACK = 1e-6
# Phase I looks for contact normal forces and actuation torques up to this many times the
# largest load or spring torque (without a bound, squeezing internal forces has no end and the
# barrier no centre). The square solver calls a grasp singular at the same scale
# (cond(J_a^T) > 1e6): beyond it no equilibrium could be promised to 1e-9 either.
SEARCH_BOUND = 1e6
# Phase II starts at this multiple of the smallest multiple of phase I's point that is
# feasible (at most the point itself). Phase II Newton steps per full-actuation grasp of the
# orientation slice (at GROWTH 16) with 1.5, 2 or 3: 51, 51, 51 without the first-weight
# rule, 45, 47, 50 with it; from the point itself, 67.
PULL_BACK = 1.5
# Phase II's bound t on the torques starts this share above the largest torque at phase I's
# point. Phase II Newton steps per grasp of the orientation slice (full actuation; soft
# fingers, gamma 0.05) with 0.001: 35, 36; 0.01: 32, 32; 0.03: 30, 30; 0.05: 30, 30. Nearer
# the largest torque, those torques' constraints are nearly active and the start is far from
# the central path.
START_SLACK = 0.03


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


def _pieces(problem: GraspProblem, x0: np.ndarray, null: np.ndarray, scale: np.ndarray):
    """Cones, cables and torques as affine maps of y (offset, matrix), and the scaled limit.

    The limit is in the units of the scaled problem (``None`` for none).
    """
    n, q = problem.finger_count, problem.components
    c = n * q
    scales = problem.contact.cone_scales()
    cone = (
        (x0[:, :c].reshape(len(x0), n, q) * scales),
        (null[:, :c].reshape(len(x0), n, q, null.shape[-1]) * scales[:, None]),
    )
    actuation = problem.actuation
    pulls = np.flatnonzero(actuation.pull_only)
    cables = (x0[:, c + pulls], null[:, c + pulls])
    reduction = actuation.first_reduction
    limit = problem.limits
    if limit is not None:  # torques in units of the largest limit: then one bound for all
        reduction = reduction * (limit.max() / limit)  # (exactly 1 where they are equal)
        limit = limit.max() / scale
    torques = (x0[:, c:] * reduction, null[:, c:] * reduction[:, None])
    return cone, cables, torques, limit


def _feasible_points(
    problem: GraspProblem, x0: np.ndarray, null: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Phase I then phase II; returns which grasps are feasible and their y (zeros elsewhere)."""
    cone, cables, torques, limit = _pieces(problem, x0, null, scale)
    batch, d = null.shape[0], null.shape[2]
    found, z, program = _phase_one_solve(cone, cables, torques, limit)
    y = np.zeros((batch, d))
    rows = np.flatnonzero(found)
    if rows.size:
        if rows.size == batch:  # every grasp (full actuation, mostly): views, not copies
            rows = slice(None)
        start = _pulled_back(program.take(rows), z[rows, :d])
        y[rows] = _phase_two(start, cone, cables, torques, limit, rows)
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


def _phase_one_solve(cone, cables, torques, limit):
    """Which grasps have a strictly feasible y, and phase I's points (y, s)."""
    program, start = _phase_one(cone, cables, torques, limit)
    z, status = barrier.minimise(program, start, stop_below=-PHASE_ONE_SLACK, certify_above=0.0)
    found = (status == barrier.BELOW) | ((status == barrier.CONVERGED) & (z[:, -1] < 0))
    return found, z, program


def _strictly_feasible(problem, x0, null, scale) -> np.ndarray:
    """``(N,)`` phase I only: some member of the family meets every constraint."""
    return _phase_one_solve(*_pieces(problem, x0, null, scale))[0]


def _cable_and_torque_rows(cables, torques, margin, extra: int):
    """Linear rows of z = (y, last): cables pull, ``margin + last -/+ torque >= 0``.

    Returns ``L (B, rows, d + 1)`` and ``l (B, rows)`` with ``extra`` zero rows at the end
    for the caller to fill (the torque rows have 1 in the last column, the cables 0), and
    the index of the first extra row.
    """
    (cable_offset, cable_matrix), (torque_offset, torque_matrix) = cables, torques
    batch, pulls, d = cable_matrix.shape
    count = torque_offset.shape[1]
    first = pulls + 2 * count
    linear = np.zeros((batch, first + extra, d + 1))
    offset = np.zeros(linear.shape[:2])
    linear[:, :pulls, :d], offset[:, :pulls] = cable_matrix, cable_offset
    below, above = slice(pulls, pulls + count), slice(pulls + count, first)
    linear[:, below, :d], offset[:, below] = -torque_matrix, margin - torque_offset
    linear[:, above, :d], offset[:, above] = torque_matrix, margin + torque_offset
    linear[:, pulls:first, d] = 1.0
    return linear, offset, first


def _phase_one(cone, cables, torques, limit):
    """Min s: every constraint relaxed by s; z = (y, s), started at y = 0."""
    cone_offset, cone_matrix = cone
    batch, n, q, d = cone_matrix.shape
    bound = SEARCH_BOUND if limit is None else np.minimum(SEARCH_BOUND, limit)[:, None]
    # rows, each relaxed by s: cables pull, |torque| <= bound, mu f_n <= SEARCH_BOUND
    linear, offset, normals = _cable_and_torque_rows(cables, torques, bound, n)
    linear[:, normals:, :d] = -cone_matrix[..., 0, :]
    offset[:, normals:] = SEARCH_BOUND - cone_offset[..., 0]
    linear[..., d] = 1.0
    cones = np.zeros((batch, n, q, d + 1))
    cones[..., :d] = cone_matrix
    cones[:, :, 0, d] = 1.0
    violation = np.maximum(
        (np.linalg.norm(cone_offset[..., 1:], axis=2) - cone_offset[..., 0]).max(
            axis=1, initial=-np.inf
        ),
        (-offset).max(axis=1, initial=-np.inf),
    )
    start = np.zeros((batch, d + 1))
    start[:, -1] = np.maximum(violation, 0.0) + 1.0
    return barrier.ConeProgram(linear, offset, cones, cone_offset), start


def _phase_two(y, cone, cables, torques, limit, rows):
    """Min t with |actuation torque i| <= t, from the strictly feasible y of phase I."""
    cone_offset, cone_matrix = (part[rows] for part in cone)
    batch, n, q, d = cone_matrix.shape
    torque_offset, torque_matrix = (part[rows] for part in torques)
    # rows: cables pull, t - torque >= 0, t + torque >= 0 and, with a limit, limit - t >= 0
    linear, offset, _ = _cable_and_torque_rows(
        (cables[0][rows], cables[1][rows]), (torque_offset, torque_matrix), 0.0,
        int(limit is not None),
    )  # fmt: skip
    if limit is not None:
        linear[:, -1, d], offset[:, -1] = -1.0, limit[rows]
    cones = np.zeros((batch, n, q, d + 1))
    cones[..., :d] = cone_matrix
    program = barrier.ConeProgram(linear, offset, cones, cone_offset)
    largest = np.abs(torque_offset + np.einsum("nad,nd->na", torque_matrix, y)).max(axis=1)
    start_t = largest + START_SLACK * np.maximum(largest, 1e-3)
    if limit is not None:
        start_t = np.minimum(start_t, 0.5 * (largest + limit[rows]))
    z, _ = barrier.minimise(program, np.c_[y, start_t], centred_start=True)
    return z[:, :d]
