"""The paper's square special case, eq. (6): the fast path of the grasp problem.

Point contacts, fingers whose fingertip Jacobian is square (three joints) and as many
actuators as the object's six DoF: the finger forces are ``F_k = J_k^-T tau_k``, the screw
Jacobian is ``J^T = G J_h^-T`` and ``J_a^T e = -F_ext - J^T c_tau`` with ``J_a^T = J^T T``
has the unique solution tested against the cones. The general solver
(:mod:`.general`) gives the same answer, grasp for grasp (tests hold them to it).
"""

from __future__ import annotations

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


def solve_square(problem: GraspProblem) -> StaticsResult:
    """Eq. (6) for every grasp of a square problem with known screws J^T.

    Raises:
        InvalidInput: the problem is not square, or has no screws.
    """
    if not problem.is_square or problem.screws is None:
        raise InvalidInput(
            "solver",
            "the square solve of eq. (6) needs point contacts, three joints a finger, "
            "six actuators and the screw Jacobian",
        )
    screws = problem.screws
    batch, n = problem.batch, problem.finger_count
    finite = np.all(np.isfinite(screws), axis=(1, 2))
    screws_safe = np.where(np.isfinite(screws), screws, 0.0)
    ja = screws_safe @ problem.transmission  # (N, 6, 6)
    rhs = -problem.external_wrench - np.einsum("nij,nj->ni", screws_safe, problem.spring_torques)
    efforts, regular = solve_nonsingular(ja, rhs[..., None])
    singular = ~finite | ~regular
    joint_torques = efforts[..., 0] @ problem.transmission.T + problem.spring_torques
    s = screws.shape[2] // n  # explicit sizes: -1 is ambiguous for an empty batch
    force_columns = screws_safe[:, :3, :].reshape(batch, 3, n, s)
    forces = np.einsum("nikj,nkj->nki", force_columns, joint_torques.reshape(batch, n, s))
    wrenches = np.einsum("nkci,nki->nkc", problem.frames, forces)
    det_ja = np.where(finite, np.linalg.det(ja), np.nan)
    return assemble(problem, efforts[..., 0], wrenches, singular, ~singular, "square", det_ja)
