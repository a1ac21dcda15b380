"""The paper's square special case, eq. (6): the fast path of the grasp problem.

Point contacts, fingers whose fingertip Jacobian is square (three joints) and as many
actuators as the object's six DoF: the finger forces are ``F_k = J_k^-T tau_k``, the screw
Jacobian is ``J^T = G J_h^-T`` and ``J_a^T e = -F_ext - J^T c_tau`` with ``J_a^T = J^T T``
has the unique solution tested against the cones. The general solver
(:mod:`.general`) gives the same answer, grasp for grasp (tests hold them to it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from .problem import GraspProblem
from .result import StaticsResult, assemble

# cond(J_a^T) above this: a singular configuration. A solve in double precision leaves a
# residual of about 1e-16 cond(J_a^T) |F_ext| (the torques grow like cond |F_ext|), so beyond
# 1e6 the equilibrium of a unit load could no longer be promised to 1e-9.
SINGULAR_CONDITION = 1e6


def solve_nonsingular(ja: np.ndarray, rhs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve ``ja x = rhs`` ``(N, 6, 6)``, ``(N, 6, b)``; flag cond_2(ja) <= SINGULAR_CONDITION.

    The 2-norm condition number (an SVD) is computed only where the cheap bound
    cond_2 <= |ja|_F |ja^-1|_F does not settle it; singular rows are solved with the identity.
    """
    size = ja.shape[1]
    identity = np.broadcast_to(np.eye(size), ja.shape)
    try:
        both = np.linalg.solve(ja, np.concatenate([rhs, identity], axis=2))
        bound = np.linalg.norm(ja, axis=(1, 2)) * np.linalg.norm(both[:, :, -size:], axis=(1, 2))
        # 1e-6: room for the rounding of the computed inverse, far above its size here
        unsure = ~(bound <= SINGULAR_CONDITION * (1.0 - 1e-6))
    except np.linalg.LinAlgError:  # an exactly singular matrix: decide every row by SVD
        both, unsure = None, np.ones(len(ja), dtype=bool)
    valid = np.ones(len(ja), dtype=bool)
    if unsure.any():
        valid[unsure] = np.linalg.cond(ja[unsure]) <= SINGULAR_CONDITION
    if both is None or not valid.all():
        safe = np.where(valid[:, None, None], ja, identity)
        return np.linalg.solve(safe, rhs), valid
    return both[:, :, :-size], valid


@dataclass(frozen=True)
class SquareSolution:
    """Eq. (6) solved for the nominal load and, optionally, unit load directions.

    Every quantity is affine in the load: at ``F_ext + D c`` (``D`` the directions, palm
    frame) the efforts are ``efforts + efforts_per_load @ c`` and the contact wrenches
    ``wrenches + wrenches_per_load @ c``.

    Attributes:
        efforts: ``(N, a)`` under the nominal load.
        wrenches: ``(N, n, 3)`` contact-frame force components under the nominal load.
        efforts_per_load: ``(N, a, k)`` response to each direction.
        wrenches_per_load: ``(N, n, 3, k)``.
        singular: ``(N,)`` non-finite screws or cond(J_a^T) above :data:`SINGULAR_CONDITION`.
        det_ja: ``(N,)`` det(J_a^T), NaN where the screws are not finite.
    """

    efforts: np.ndarray
    wrenches: np.ndarray
    efforts_per_load: np.ndarray
    wrenches_per_load: np.ndarray
    singular: np.ndarray
    det_ja: np.ndarray


def _check_square(problem: GraspProblem) -> None:
    if not problem.is_square or problem.screws is None:
        raise InvalidInput(
            "solver",
            "the square solve of eq. (6) needs point contacts, three joints a finger, "
            "six actuators and the screw Jacobian",
        )


def _contact_forces(problem: GraspProblem, screws: np.ndarray, joint_torques: np.ndarray):
    """``(N, n, 3, b)`` contact-frame forces ``J_k^-T tau_k`` of joint torques ``(N, m, b)``."""
    batch, n = problem.batch, problem.finger_count
    s = screws.shape[2] // n  # joints a finger (explicit: N = 0 has no -1 to infer)
    force_columns = screws[:, :3, :].reshape(batch, 3, n, s)
    torques = joint_torques.reshape(batch, n, s, joint_torques.shape[-1])
    forces = np.einsum("nikj,nkjb->nkib", force_columns, torques)
    return np.einsum("nkci,nkib->nkcb", problem.frames, forces)


def square_solution(problem: GraspProblem, directions: np.ndarray | None = None) -> SquareSolution:
    """One 6 x 6 solve per grasp for the nominal load and every load direction.

    Args:
        problem: a square problem with screws.
        directions: ``(N, 6, k)`` load directions, palm frame, moments about the palm origin
            (none when omitted).

    Raises:
        InvalidInput: the problem is not square, or has no screws.
    """
    _check_square(problem)
    screws = problem.screws
    batch = problem.batch
    directions = np.zeros((batch, 6, 0)) if directions is None else directions
    finite = np.all(np.isfinite(screws), axis=(1, 2))
    screws_safe = np.where(np.isfinite(screws), screws, 0.0)
    ja = screws_safe @ problem.transmission  # (N, 6, 6)
    rhs = -problem.external_wrench - np.einsum("nij,nj->ni", screws_safe, problem.spring_torques)
    solved, regular = solve_nonsingular(ja, np.concatenate([rhs[..., None], -directions], 2))
    joint_torques = np.einsum("ja,nab->njb", problem.transmission, solved)
    joint_torques[..., 0] += problem.spring_torques
    wrenches = _contact_forces(problem, screws_safe, joint_torques)
    return SquareSolution(
        solved[..., 0],
        wrenches[..., 0],
        solved[..., 1:],
        wrenches[..., 1:],
        ~finite | ~regular,
        np.where(finite, np.linalg.det(ja), np.nan),
    )


def solve_square(problem: GraspProblem) -> StaticsResult:
    """Eq. (6) for every grasp of a square problem with known screws J^T.

    Raises:
        InvalidInput: the problem is not square, or has no screws.
    """
    solution = square_solution(problem)
    singular = solution.singular
    return assemble(
        problem,
        solution.efforts,
        solution.wrenches,
        singular,
        ~singular,
        "square",
        solution.det_ja,
    )
