"""The paper's square special case, eq. (6): the fast path of the grasp problem.

Point contacts, fingers whose fingertip Jacobian is square (three joints) and as many
actuators as the object's six DoF: the finger forces are ``F_k = J_k^-T tau_k``, the screw
Jacobian is ``J^T = G J_h^-T`` and ``J_a^T e = -F_ext - J^T c_tau`` with ``J_a^T = J^T T``
has the unique solution tested against the cones. The general solver
(:mod:`.conic`) gives the same answer, grasp for grasp (tests hold them to it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from .problem import GraspProblem
from .result import StaticsResult, assemble
from .singular import regular_rows, settled


def _inverse_with_bound(ja: np.ndarray, rhs: np.ndarray):
    """``ja^-1 rhs``, ``ja^-1`` and an upper bound of cond_2(ja) (inf where the solve fails)."""
    size = ja.shape[1]
    identity = np.broadcast_to(np.eye(size), ja.shape)
    safe = np.where(np.all(np.isfinite(ja), axis=(1, 2))[:, None, None], ja, identity)
    try:
        both = np.linalg.solve(safe, np.concatenate([rhs, identity], axis=2))
    except np.linalg.LinAlgError:  # an exactly singular matrix: row by row
        both = np.full((len(ja), size, rhs.shape[2] + size), np.nan)
        for g in range(len(ja)):
            try:
                both[g] = np.linalg.solve(safe[g], np.concatenate([rhs[g], np.eye(size)], 1))
            except np.linalg.LinAlgError:
                pass
    inverse = both[:, :, -size:]
    bound = np.linalg.norm(ja, axis=(1, 2)) * np.linalg.norm(inverse, axis=(1, 2))
    return both[:, :, :-size], inverse, np.where(np.isfinite(bound), bound, np.inf)


@dataclass(frozen=True)
class SquareSolution:
    """Eq. (6) solved for the nominal load and, optionally, load directions and torques.

    Every quantity is affine in the load and in added joint torques: at ``F_ext + D c``
    (``D`` the directions, palm frame) with joint torques ``c_tau + B k`` added (``B`` the
    torque columns, a spring basis say) the efforts are
    ``efforts + efforts_per_load @ c + efforts_per_torque @ k``, the contact wrenches alike.

    Attributes:
        efforts: ``(N, a)`` under the nominal load.
        wrenches: ``(N, n, 3)`` contact-frame force components under the nominal load.
        efforts_per_load: ``(N, a, k)`` response to each direction.
        wrenches_per_load: ``(N, n, 3, k)``.
        efforts_per_torque: ``(N, a, b)`` response to each joint torque column.
        wrenches_per_torque: ``(N, n, 3, b)``.
        singular: ``(N,)`` the grasp is singular (:mod:`.singular`).
        det_ja: ``(N,)`` det(J_a^T), NaN where the screws are not finite.
    """

    efforts: np.ndarray
    wrenches: np.ndarray
    efforts_per_load: np.ndarray
    wrenches_per_load: np.ndarray
    efforts_per_torque: np.ndarray
    wrenches_per_torque: np.ndarray
    singular: np.ndarray
    det_ja: np.ndarray


def _check_square(problem: GraspProblem) -> None:
    if not problem.is_square or problem.screws is None:
        raise InvalidInput(
            "solver",
            "the square solve of eq. (6) needs point contacts, three joints a finger, "
            "six actuators and the screw Jacobian",
        )


def _finger_blocks(problem: GraspProblem, screws: np.ndarray) -> np.ndarray:
    """``(N, n, 3, 3)`` J_k^-T in palm axes: the force rows of each finger's screws."""
    batch, n = problem.batch, problem.finger_count
    s = screws.shape[2] // n  # joints a finger (explicit: N = 0 has no -1 to infer)
    return screws[:, :3, :].reshape(batch, 3, n, s).transpose(0, 2, 1, 3)


def _contact_forces(blocks: np.ndarray, frames: np.ndarray, joint_torques: np.ndarray):
    """``(N, n, 3, b)`` contact-frame forces ``R_k J_k^-T tau_k`` of torques ``(N, m, b)``."""
    batch, n = blocks.shape[:2]
    torques = joint_torques.reshape(batch, n, 3, joint_torques.shape[-1])
    return frames @ (blocks @ torques)


def _equilibrium_bound(problem, blocks, ja_inverse, screws) -> tuple[np.ndarray, np.ndarray]:
    """Upper bounds of cond_2(A) and of cond_2(J_h) from the pieces of eq. (6).

    With ``S = J^T`` and ``X = T J_a^-T``, ``A^-1 = [[J_h^-T X, J_h^-T (I - X S)],
    [J_a^-T, -J_a^-T S]]`` (rows lambda then e, columns object then joint equations);
    ``J_h^-T`` is block diagonal with blocks ``R_k J_k^-T``. Bounding each block by products
    of Frobenius norms (``|J_h^-T|_F`` ignores the rotations ``R_k``), with ``a = |J_a^-T|``,
    ``s = |S|``, ``h = |J_h^-T|``, ``t = |T|``: ``|A^-1|^2 <= a^2 (1 + s^2)
    + h^2 (t^2 a^2 + (sqrt(m) + t a s)^2)``; cond_2(A) <= |A|_F |A^-1|_F. A grasp the bound
    does not settle is decided by an SVD (:func:`.singular.regular_rows`).
    """
    batch, m = len(screws), screws.shape[2]

    def squares(values):  # |.|_F^2 of each grasp's block (N = 0 has no -1 to infer)
        return np.square(values).reshape(batch, int(np.prod(values.shape[1:]))).sum(axis=1)

    a, s = np.sqrt(squares(ja_inverse)), np.sqrt(squares(screws))
    hand_sq, blocks_sq = squares(problem.hand_jacobian), squares(blocks)
    t = np.sqrt(np.sum(problem.transmission**2))
    inverse_sq = a**2 * (1 + s**2) + blocks_sq * (t**2 * a**2 + (np.sqrt(m) + t * a * s) ** 2)
    a_sq = squares(problem.grasp_matrix) + hand_sq + t**2
    with np.errstate(invalid="ignore", over="ignore"):
        return np.sqrt(a_sq * inverse_sq), np.sqrt(hand_sq * blocks_sq)


def square_solution(
    problem: GraspProblem,
    directions: np.ndarray | None = None,
    torque_columns: np.ndarray | None = None,
) -> SquareSolution:
    """One 6 x 6 solve per grasp for the nominal load, every load direction and torque column.

    Singular grasps are those of :mod:`.singular` (cond_2 of the equilibrium matrix); a
    regular grasp whose pieces of eq. (6) cannot be trusted (non-finite screws, an
    ill-conditioned J_a^T or finger) is solved on the equilibrium matrix itself.

    Args:
        problem: a square problem with screws.
        directions: ``(N, 6, k)`` load directions, palm frame, moments about the palm origin
            (none when omitted).
        torque_columns: ``(N, m, b)`` joint torques added to the springs (none when omitted).

    Raises:
        InvalidInput: the problem is not square, or has no screws.
    """
    _check_square(problem)
    batch, m = problem.batch, problem.transmission.shape[0]
    directions = np.zeros((batch, 6, 0)) if directions is None else directions
    torque_columns = np.zeros((batch, m, 0)) if torque_columns is None else torque_columns
    finite = np.all(np.isfinite(problem.screws), axis=(1, 2))
    screws = np.where(finite[:, None, None], problem.screws, 0.0)
    k, b = directions.shape[2], torque_columns.shape[2]
    # column 0 the nominal grasp, then the load directions, then the torque columns
    loads = np.concatenate(
        [-problem.external_wrench[..., None], -directions, np.zeros((batch, 6, b))], axis=2
    )
    torques = np.concatenate(  # joint torques beside the efforts'
        [problem.spring_torques[..., None], np.zeros((batch, m, k)), torque_columns], axis=2
    )
    ja = screws @ problem.transmission  # (N, 6, 6)
    efforts, inverse, ja_bound = _inverse_with_bound(ja, loads - screws @ torques)
    blocks = _finger_blocks(problem, screws)
    bound, hand_bound = _equilibrium_bound(problem, blocks, inverse, screws)
    fast = finite & settled(bound) & settled(ja_bound) & settled(hand_bound)
    matrix = problem.equality_system()[0]
    finite_matrix = np.all(np.isfinite(matrix), axis=(1, 2))
    regular = regular_rows(matrix, np.where(fast, bound, np.inf), finite_matrix)
    joint_torques = problem.transmission @ efforts + torques
    wrenches = _contact_forces(blocks, problem.frames, joint_torques)
    slow = np.flatnonzero(regular & ~fast)
    if slow.size:  # the equilibrium matrix itself: square and regular there
        x = np.linalg.solve(matrix[slow], np.concatenate([loads[slow], torques[slow]], axis=1))
        c = 3 * problem.finger_count
        wrenches[slow] = x[:, :c].reshape(slow.size, problem.finger_count, 3, -1)
        efforts[slow] = x[:, c:]
    k += 1
    return SquareSolution(
        efforts[..., 0],
        wrenches[..., 0],
        efforts[..., 1:k],
        wrenches[..., 1:k],
        efforts[..., k:],
        wrenches[..., k:],
        ~regular,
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
