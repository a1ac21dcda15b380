"""The grasp problem's inequalities on a family of equilibrium solutions, for every conic consumer.

The equilibrium solutions form a family ``x = x0 + N y`` (:mod:`.reduction`); every
inequality of the grasp problem is an affine map of ``y``: the contact model's cones
(:meth:`.contact.ContactModel.cone`: second-order cones on ``S lambda`` and linear rows
``L lambda >= 0``), pulling cables (``e > 0``) and actuation torques (bounded by the limit).
This module builds them once, and the programs built on them: the conic solver (:mod:`.conic`)
and the conic disturbance margin (:mod:`.margin_conic`) both read them from here.

Phase I (:func:`phase_one`) looks for a member that meets every constraint strictly: min s
with every constraint relaxed by s, inside search bounds on the torques and normal forces.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import barrier

if TYPE_CHECKING:  # the problem carries an objective, which reads these constraints
    from .problem import GraspProblem

# Phase I stops once every constraint holds with this slack (in units of the largest load or
# spring torque); a grasp that is feasible only more tightly still ends feasible when phase I
# converges with a negative slack.
PHASE_ONE_SLACK = 1e-6
# Phase I looks for contact normal forces and actuation torques up to this many times the
# largest load or spring torque (without a bound, squeezing internal forces has no end and the
# barrier no centre). Beyond it no equilibrium could be promised to 1e-9 either: the
# singularity threshold (:data:`.singular.SINGULAR_CONDITION`) is at the same scale.
SEARCH_BOUND = 1e6

Affine = tuple[np.ndarray, np.ndarray]  # (offset (B, ...), matrix (B, ..., d)) of y


@dataclass(frozen=True)
class Constraints:
    """Every inequality of B grasps' families as affine maps of y, in the scaled problem.

    Attributes:
        cones: ``(B, n, p)``, ``(B, n, p, d)`` the second-order cones ``S lambda_k`` (``p = 0``
            for a contact model without one).
        linear: ``(B, r)``, ``(B, r, d)`` rows that must be ``> 0``: pulling cables, then the
            contact model's linear rows.
        torques: ``(B, a)``, ``(B, a, d)`` the actuation torques, in units of the largest limit
            where there is one (then one bound serves every actuator).
        normals: ``(B, n)``, ``(B, n, d)`` mu times each normal force (the search bound's).
        limit: ``(B,)`` the torque limit in the scaled problem's units; None for none.
    """

    cones: Affine
    linear: Affine
    torques: Affine
    normals: Affine
    limit: np.ndarray | None

    def take(self, rows) -> Constraints:
        """The constraints of some grasps."""
        pick = lambda pair: (pair[0][rows], pair[1][rows])  # noqa: E731
        return Constraints(
            pick(self.cones),
            pick(self.linear),
            pick(self.torques),
            pick(self.normals),
            None if self.limit is None else self.limit[rows],
        )


def family_constraints(
    problem: GraspProblem, x0: np.ndarray, null: np.ndarray, scale: np.ndarray
) -> Constraints:
    """The constraints of the families ``x0 (B, c + a)`` + ``null (B, c + a, d) y``.

    ``scale (B,)``: the unit of the scaled problem (the largest load or spring torque).
    """
    n, q = problem.finger_count, problem.components
    c = n * q
    batch, d = len(x0), null.shape[-1]
    soc, rows = problem.cone()
    wrench_offset = x0[:, :c].reshape(batch, n, q)
    wrench_matrix = null[:, :c].reshape(batch, n, q, d)
    cones = (wrench_offset @ soc.T, np.einsum("pq,nkqd->nkpd", soc, wrench_matrix))
    pulls = np.flatnonzero(problem.actuation.pull_only)
    cone_rows = (
        (wrench_offset @ rows.T).reshape(batch, n * len(rows)),
        np.einsum("rq,nkqd->nkrd", rows, wrench_matrix).reshape(batch, n * len(rows), d),
    )
    linear = (
        np.concatenate([x0[:, c + pulls], cone_rows[0]], axis=1),
        np.concatenate([null[:, c + pulls], cone_rows[1]], axis=1),
    )
    reduction = problem.actuation.first_reduction
    limit = problem.limits
    if limit is not None:  # torques in units of the largest limit: then one bound for all
        reduction = reduction * (limit.max() / limit)  # (exactly 1 where they are equal)
        limit = limit.max() / scale
    torques = (x0[:, c:] * reduction, null[:, c:] * reduction[:, None])
    mu = problem.friction
    normals = (mu * wrench_offset[..., 0], mu * wrench_matrix[..., 0, :])
    return Constraints(cones, linear, torques, normals, limit)


def torque_rows(constraints: Constraints, margin, extra: int, last: bool):
    """Linear rows of z: the linear rows, then ``margin [+ last] -/+ torque >= 0``.

    ``z = (y, last)`` with ``last`` (one more column, read by the torque rows with
    coefficient 1: phase II's bound t, or phase I's s), else ``z = y``. Returns
    ``L (B, rows, width)`` and ``l (B, rows)`` with ``extra`` zero rows at the end for the
    caller to fill, and the index of the first extra row.
    """
    (linear_offset, linear_matrix), (torque_offset, torque_matrix) = (
        constraints.linear,
        constraints.torques,
    )
    batch, pulls, d = linear_matrix.shape
    count = torque_offset.shape[1]
    first = pulls + 2 * count
    linear = np.zeros((batch, first + extra, d + int(last)))
    offset = np.zeros(linear.shape[:2])
    linear[:, :pulls, :d], offset[:, :pulls] = linear_matrix, linear_offset
    below, above = slice(pulls, pulls + count), slice(pulls + count, first)
    linear[:, below, :d], offset[:, below] = -torque_matrix, margin - torque_offset
    linear[:, above, :d], offset[:, above] = torque_matrix, margin + torque_offset
    if last:
        linear[:, pulls:first, d] = 1.0
    return linear, offset, first


def bounded_program(constraints: Constraints, relax: bool = False, extra: int = 0):
    """Every constraint, with the search bounds on the torques and the normal forces.

    ``z = (y, s)`` with ``relax`` (phase I: every row and every cone's head relaxed by s),
    else ``z = y``. ``extra`` zero rows are left at the end of the linear rows for the caller
    to fill; returns the program and the index of the first of them.
    """
    normal_offset, normal_matrix = constraints.normals
    n, d = normal_matrix.shape[1:]
    limit = constraints.limit
    bound = SEARCH_BOUND if limit is None else np.minimum(SEARCH_BOUND, limit)[:, None]
    linear, offset, normals = torque_rows(constraints, bound, n + extra, relax)
    linear[:, normals : normals + n, :d] = -normal_matrix
    offset[:, normals : normals + n] = SEARCH_BOUND - normal_offset
    cones, heads = cone_block(constraints, linear.shape[2])
    if relax:
        linear[:, : normals + n, d] = 1.0
        cones[:, :, 0, d] = 1.0
    return barrier.ConeProgram(linear, offset, cones, heads), normals + n


def cone_block(constraints: Constraints, width: int) -> tuple[np.ndarray, np.ndarray]:
    """The cones' matrices ``(B, K, p, width)`` (y's columns first) and offsets ``(B, K, p)``.

    A contact model without a second-order cone gives K = 0 cones (of one row, unread).
    """
    cone_offset, cone_matrix = constraints.cones
    batch, n, p, d = cone_matrix.shape
    if p == 0:
        return np.zeros((batch, 0, 1, width)), np.zeros((batch, 0, 1))
    cones = np.zeros((batch, n, p, width))
    cones[..., :d] = cone_matrix
    return cones, cone_offset


def phase_one(constraints: Constraints) -> tuple[barrier.ConeProgram, np.ndarray]:
    """Min s with every constraint relaxed by s; z = (y, s), its start at y = 0."""
    program = bounded_program(constraints, relax=True)[0]
    cone_offset = program.cone_offset
    violation = np.maximum(
        (np.linalg.norm(cone_offset[..., 1:], axis=2) - cone_offset[..., 0]).max(
            axis=1, initial=-np.inf
        )
        if cone_offset.shape[1]
        else np.full(len(cone_offset), -np.inf),
        (-program.linear_offset).max(axis=1, initial=-np.inf),
    )
    start = np.zeros((len(violation), program.linear.shape[2]))
    start[:, -1] = np.maximum(violation, 0.0) + 1.0
    return program, start


def strictly_feasible(constraints: Constraints):
    """Phase I: which grasps have a strictly feasible y, phase I's points (y, s), its program."""
    program, start = phase_one(constraints)
    z, status = barrier.minimise(program, start, stop_below=-PHASE_ONE_SLACK, certify_above=0.0)
    found = (status == barrier.BELOW) | ((status == barrier.CONVERGED) & (z[:, -1] < 0))
    return found, z, program
