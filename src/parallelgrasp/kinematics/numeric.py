"""Numeric inverse kinematics through Pinocchio, for any hand whose fingers have three joints.

Each finger is solved by Newton on its fingertip position, multi-started from a table of
fingertip samples over the finger's assembly-mode box (the model's ``ik_lower``/``ik_upper``);
a Lipschitz bound on the table proves which parts of the box hold no solution
(:mod:`.multistart`). Along a grid of poses, a pose starts instead from its neighbour's
solution, in waves.
"""

from __future__ import annotations

import numpy as np

from ..model import HandModel
from .batched import least_squares_steps
from .chains import fingertip_jacobians
from .multistart import SeedTable, into_box, newton, seed_table, solve_cold


def _levels(neighbours: np.ndarray) -> np.ndarray:
    """``(N,)`` how many warm starts lead to each pose from one solved cold."""
    levels = np.zeros(len(neighbours), dtype=int)
    has = neighbours >= 0
    for _ in range(len(neighbours)):
        updated = np.where(has, levels[np.maximum(neighbours, 0)] + 1, 0)
        if np.array_equal(updated, levels):
            return levels
        levels = updated
    raise ValueError("neighbours form a cycle")


def _warm_start(
    hand: HandModel,
    table: SeedTable,
    targets: np.ndarray,
    from_contacts: np.ndarray,
    from_angles: np.ndarray,
    from_jacobians: np.ndarray,
    warm: np.ndarray,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Newton from each neighbour's solution moved by one step with the neighbour's Jacobian.

    Args:
        hand: the hand.
        table: its seed table (the box a solution must lie in).
        targets: ``(R, n, 3)`` the contacts to reach, palm frame.
        from_contacts: ``(R, n, 3)`` the neighbours' contacts.
        from_angles: ``(R, n, s)`` the neighbours' solutions [rad].
        from_jacobians: ``(R, n, 3, s)`` the neighbours' fingertip position Jacobians.
        warm: ``(R, n)`` the fingers to solve (their neighbour's was solved).
        tolerance: Newton's on the fingertip position error.
        max_iterations: Newton's.

    Returns:
        ``(R, n, s)`` the angles found (moved into the box) and ``(R, n)`` the fingers whose
        Newton converged inside the box.
    """
    previous = np.where(warm[..., None], from_angles, 0.0)
    step = np.zeros_like(previous)
    error = targets - from_contacts
    step[warm] = least_squares_steps(from_jacobians[warm], error[warm])
    found, converged, _ = newton(hand, targets, previous + step, warm, tolerance, max_iterations)
    found, inside = into_box(found, table)
    return found, warm & converged & inside.all(axis=-1)


def _solve_waves(
    hand: HandModel,
    table: SeedTable,
    contacts: np.ndarray,
    neighbours: np.ndarray,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The waves of :func:`solve_fingers`: warm starts from the poses solved the wave before.

    The first wave (poses without a neighbour) is solved cold; a finger a later wave's warm
    start misses is deferred to the caller's one cold search.

    Returns:
        ``(N, n, s)`` angles, ``(N, n)`` solved, ``(N, n, 6, s)`` Jacobians at the solutions
        (NaN where unsolved) and ``(N, n)`` the fingers deferred.
    """
    levels = _levels(neighbours)
    batch, n = contacts.shape[:2]
    s = hand.joints_per_finger
    angles = np.full((batch, n, s), np.nan)
    solved = np.zeros((batch, n), dtype=bool)
    jacobians = np.full((batch, n, 6, s), np.nan)
    deferred = np.zeros((batch, n), dtype=bool)
    for level in range(int(levels.max()) + 1):
        rows = np.flatnonzero(levels == level)
        done = np.zeros((rows.size, n), dtype=bool)
        near = np.maximum(neighbours[rows], 0)
        warm = (neighbours[rows] >= 0)[:, None] & solved[near]
        if warm.any():
            found, done = _warm_start(
                hand, table, contacts[rows], contacts[near], angles[near],
                jacobians[near, :, :3], warm, tolerance, max_iterations,
            )  # fmt: skip
            angles[rows] = np.where(done[..., None], found, angles[rows])
        if level == 0:  # the seeds, solved cold; later waves defer their cold work
            more, found = solve_cold(hand, table, contacts[rows], ~done, tolerance, max_iterations)
            angles[rows] = np.where(found[..., None], more, angles[rows])
            done |= found
        else:
            deferred[rows] = ~done
        solved[rows] = done
        # Pinocchio's Jacobians at the solutions: the result's, and the next wave's predictor.
        known = np.where(done[..., None], angles[rows], 0.0).reshape(rows.size, -1)
        jacobians[rows] = fingertip_jacobians(hand, known, True, done, with_tips=False)[0]
    return angles, solved, jacobians, deferred


def solve_fingers(
    hand: HandModel,
    contacts: np.ndarray,
    tolerance: float,
    max_iterations: int,
    joint_limits: bool = True,
    neighbours: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Newton on each fingertip position, multi-started inside the assembly-mode box.

    Contacts farther from a finger's base than its length, or nearer than its folded length,
    are out of reach. The box (the model's ``ik_lower``/``ik_upper``, narrowed by the joint
    limits when asked) is split in half along every joint. In each half-box the sample of a
    precomputed table whose fingertip is nearest the contact seeds one attempt, nearest
    first; a half-box whose nearest sample is farther than the table's Lipschitz bound holds
    no solution and is skipped. An attempt counts when it converges to a solution inside the
    box. A finger that failed near its first joint's axis (see :func:`_attempts`) is tried
    again from more samples of every half-box.

    With ``neighbours`` ``(N,)`` (the index of a pose solved before, -1 for none: a grid's
    previous sample along an axis), a finger whose neighbour was solved starts instead from
    the neighbour's solution moved by one Newton step with the neighbour's Jacobian, and
    takes the multi-start search only when that fails. Poses are then solved in waves, each
    seeded by the one before; the fingers no warm start solved are searched at the end, in
    one batch.

    Returns:
        ``(N, m)`` angles, ``(N, n)`` solved, ``(N, n, 6, s)`` fingertip Jacobians at the
        solutions (NaN where unsolved).
    """
    table = seed_table(hand, joint_limits)
    batch, n = contacts.shape[:2]
    if neighbours is None:
        angles, solved = solve_cold(
            hand, table, contacts, np.ones((batch, n), dtype=bool), tolerance, max_iterations
        )
        angles = angles.reshape(batch, -1)
        return angles, solved, fingertip_jacobians(hand, angles, True, solved, with_tips=False)[0]
    angles, solved, jacobians, deferred = _solve_waves(
        hand, table, contacts, np.asarray(neighbours, dtype=int), tolerance, max_iterations
    )
    # What warm starts missed (unreachable fingers, mostly): one multi-start search for all.
    cold = np.flatnonzero(deferred.any(axis=1))
    if cold.size:
        more, found = solve_cold(
            hand, table, contacts[cold], deferred[cold], tolerance, max_iterations
        )
        angles[cold] = np.where(found[..., None], more, angles[cold])
        solved[cold] |= found
        known = np.where(found[..., None], more, 0.0).reshape(cold.size, -1)
        fresh = fingertip_jacobians(hand, known, True, found, with_tips=False)[0]
        jacobians[cold] = np.where(found[..., None, None], fresh, jacobians[cold])
    return angles.reshape(batch, -1), solved, jacobians
