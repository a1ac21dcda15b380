"""Numeric inverse kinematics through Pinocchio, for any hand whose fingers have three joints.

Each finger is solved by Newton on its fingertip position, multi-started from a table of
fingertip samples over the finger's assembly-mode box (the model's ``ik_lower``/``ik_upper``);
a Lipschitz bound on the table proves which parts of the box hold no solution.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..model import HandModel
from .chains import (
    LIMIT_SLACK,
    chain_arrays,
    chain_newton,
    fingertip_jacobians,
    joint_reach,
    least_squares_steps,
    pinocchio_fingertips,
)

TABLE_SPACING = np.pi / 16  # [rad] largest step between the numeric IK's seed samples
SEEDS_PER_HALF_BOX = 8  # numeric IK retries: nearest samples of each half-box
NEAR_AXIS = 0.25  # retry when the first joint moves the tip less than this x reach per rad


@dataclass(frozen=True)
class _SeedTable:
    """Fingertip positions sampled over each finger's assembly-mode box (numeric IK seeds).

    Attributes:
        lower, upper: ``(n, s)`` the box [rad]; joint limits included when asked.
        periodic: ``(n, s)`` revolute joints, whose angles are equal modulo 2 pi.
        angles: ``(G, n, s)`` cell-centre joint angles of the G samples (a grid).
        half_box: ``(G,)`` which half-box (one bit a joint) each sample lies in.
        trees: per finger and half-box, a KD-tree of the fingertip positions, palm frame.
        bound: ``(n,)`` a solution in a half-box has a sample of it within this distance.
        reach: ``(n, s)`` chain length from each joint's origin to the fingertip.
        inner_reach: ``(n,)`` the tip is at least this far from the first joint's origin.
    """

    lower: np.ndarray
    upper: np.ndarray
    periodic: np.ndarray
    angles: np.ndarray
    half_box: np.ndarray
    trees: tuple
    bound: np.ndarray
    reach: np.ndarray
    inner_reach: np.ndarray


@functools.lru_cache(maxsize=32)
def _seed_table(hand: HandModel, joint_limits: bool) -> _SeedTable:
    from scipy.spatial import cKDTree

    n, s = hand.finger_count, hand.joints_per_finger
    seed = np.array([f.ik_seed for f in hand.fingers])
    lower = np.array([f.ik_lower for f in hand.fingers])
    upper = np.array([f.ik_upper for f in hand.fingers])
    if joint_limits:
        lower = np.maximum(lower, hand.lower.reshape(n, s))
        upper = np.minimum(upper, hand.upper.reshape(n, s))
    reach, periodic, inner_reach = joint_reach(hand)
    # Samples cover the box, or one full turn about the seed where the box is wider.
    wide = ~np.isfinite(upper - lower) | (periodic & (upper - lower > 2.0 * np.pi))
    table_lower = np.where(wide, seed - np.pi, lower)
    table_upper = np.where(wide, seed + np.pi, upper)
    if np.any(~np.isfinite(table_upper - table_lower)):
        raise ModelError(hand.source, "numeric IK needs finite limits on prismatic joints")
    span = table_upper - table_lower
    # Samples a joint: even (they tile the half-boxes), spaced at most TABLE_SPACING apart.
    res = 2 * np.ceil(0.5 * span.max(axis=0) / TABLE_SPACING)
    res = np.maximum(res, 2).astype(int)
    axes = [(np.arange(r) + 0.5) / r for r in res]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, s)
    angles = table_lower + grid[:, None, :] * span  # (G, n, s)
    tips = pinocchio_fingertips(hand, angles.reshape(len(grid), -1))
    half_box = np.sum((grid >= 0.5) * (1 << np.arange(s)), axis=1)
    trees = tuple(tuple(cKDTree(tips[half_box == b, k]) for b in range(1 << s)) for k in range(n))
    # Every point of a half-box is within half a cell, per joint, of one of its samples, and
    # the fingertip moves at most reach_j per radian of a revolute joint j. A prismatic joint
    # changes the reach: no bound, every half-box is tried.
    bound = 0.5 * np.sum(reach * span / res, axis=1) * (1.0 + 1e-9)  # + tip round-off
    bound = np.where(periodic.all(axis=1), bound, np.inf)
    return _SeedTable(lower, upper, periodic, angles, half_box, trees, bound, reach, inner_reach)


def _into_box(angles: np.ndarray, table: _SeedTable) -> tuple[np.ndarray, np.ndarray]:
    """Revolute angles moved by whole turns into the box, and per joint whether that worked."""
    lower, upper = table.lower - LIMIT_SLACK, table.upper + LIMIT_SLACK
    with np.errstate(invalid="ignore"):
        wrapped = np.where(
            table.periodic & np.isfinite(lower),
            lower + np.mod(angles - lower, 2.0 * np.pi),
            angles,
        )
        inside = (wrapped >= lower) & (wrapped <= upper)
    return wrapped, inside


def _newton(
    hand: HandModel,
    contacts: np.ndarray,
    start: np.ndarray,
    solve: np.ndarray,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss-Newton on the fingertip positions ``(N, n, 3)`` from ``start`` ``(N, n, s)``.

    Unconstrained: a start near the box's edge may converge to a twin solution just outside
    it, which the caller rejects. A finger stops when converged or when its error has not
    shrunk by 10 % for four steps. Only the fingers of ``solve`` ``(N, n)`` are iterated,
    compiled on their chains (:func:`~.chains.chain_newton`).

    Returns:
        Angles ``(N, n, s)``, converged ``(N, n)``, and ``(N, n)`` the fingertip speed per
        unit speed of the first joint where each finger stopped.
    """
    return chain_newton(chain_arrays(hand), contacts, start, solve, tolerance, max_iterations)


def _ranked_starts(
    table: _SeedTable, contacts: np.ndarray, per_box: int, wanted: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Newton seeds from the ``per_box`` nearest samples of every half-box, nearest first.

    Only the fingers of ``wanted`` ``(N, n)`` are looked up (the others get no plausible seed).

    Returns:
        Seeds ``(N, n, A, s)`` and ``(N, n, A)`` whether each may lead to a solution (its
        half-box's nearest sample is within the Lipschitz bound).
    """
    batch, n = contacts.shape[:2]
    boxes, s = len(table.trees[0]), table.angles.shape[-1]
    distance = np.empty((batch, n, boxes * per_box))
    starts = np.empty((batch, n, boxes * per_box, s))
    distance.fill(np.inf)
    starts.fill(0.0)
    for k in range(n):
        rows = np.arange(batch) if wanted is None else np.flatnonzero(wanted[:, k])
        if not rows.size:
            continue
        for b in range(boxes):
            near, nearest = table.trees[k][b].query(contacts[rows, k], k=per_box)
            columns = slice(b * per_box, (b + 1) * per_box)
            distance[rows, k, columns] = near.reshape(rows.size, per_box)
            members = np.flatnonzero(table.half_box == b)[nearest.reshape(rows.size, per_box)]
            starts[rows, k, columns] = table.angles[members, k]
    order = np.argsort(distance, axis=2)
    distance = np.take_along_axis(distance, order, axis=2)
    starts = np.take_along_axis(starts, order[..., None], axis=2)
    return starts, distance <= table.bound[:, None]


def _attempts(
    hand: HandModel,
    table: _SeedTable,
    contacts: np.ndarray,
    wanted: np.ndarray,
    per_box: int,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Newton from each plausible seed in turn for the fingers of ``wanted`` ``(N, n)``.

    Returns:
        Angles ``(N, n, s)``, solved ``(N, n)`` (a solution inside the box), near axis
        ``(N, n)``: some attempt failed with the tip near the first joint's axis (moving
        less than ``NEAR_AXIS`` times the finger's reach per radian of that joint). There the
        finger turned by a half turn reaches nearly the same points: the nearest samples
        may lie on the wrong side and seed a twin solution outside the box, or none.
    """
    starts, plausible = _ranked_starts(table, contacts, per_box, wanted)
    batch, n, attempts, s = starts.shape
    solved = np.zeros((batch, n), dtype=bool)
    near_axis = np.zeros((batch, n), dtype=bool)
    angles = starts[:, :, 0].copy()
    for attempt in range(attempts):
        todo = wanted & ~solved & plausible[:, :, attempt]
        rows = np.flatnonzero(todo.any(axis=1))
        if rows.size == 0:
            break
        found, converged, lever = _newton(
            hand, contacts[rows], starts[rows, :, attempt], todo[rows], tolerance, max_iterations
        )
        found, inside = _into_box(found, table)
        accept = todo[rows] & converged & inside.all(axis=-1)
        angles[rows] = np.where(accept[..., None], found, angles[rows])
        solved[rows] |= accept
        near_axis[rows] |= todo[rows] & ~accept & (lever < NEAR_AXIS * table.reach[:, 0])
    return angles, solved, near_axis


def _solve_cold(
    hand: HandModel,
    table: _SeedTable,
    contacts: np.ndarray,
    fingers: np.ndarray,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, np.ndarray]:
    """The multi-start search of :func:`solve_fingers` for the fingers of ``fingers`` (N, n)."""
    # By the triangle inequality the tip stays within the chain's length of the first joint's
    # origin, and no nearer than its longest segment minus all the others.
    distance = np.linalg.norm(contacts - hand.base_points, axis=-1)
    slack = 1e-12 * table.reach[:, 0]
    wanted = (distance <= table.reach[:, 0] + slack) & (distance >= table.inner_reach - slack)
    wanted &= fingers
    angles, solved, near_axis = _attempts(
        hand, table, contacts, wanted, 1, tolerance, max_iterations
    )
    again = near_axis & ~solved
    if again.any():
        rows = np.flatnonzero(again.any(axis=1))
        more, found, _ = _attempts(
            hand,
            table,
            contacts[rows],
            again[rows],
            SEEDS_PER_HALF_BOX,
            tolerance,
            max_iterations,
        )
        angles[rows] = np.where(found[..., None], more, angles[rows])
        solved[rows] |= found
    return angles, solved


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
    table = _seed_table(hand, joint_limits)
    batch, n = contacts.shape[:2]
    if neighbours is None:
        angles, solved = _solve_cold(
            hand, table, contacts, np.ones((batch, n), dtype=bool), tolerance, max_iterations
        )
        angles = angles.reshape(batch, -1)
        return angles, solved, fingertip_jacobians(hand, angles, True, solved, with_tips=False)[0]
    neighbours = np.asarray(neighbours, dtype=int)
    levels = _levels(neighbours)
    s = hand.joints_per_finger
    angles = np.full((batch, n, s), np.nan)
    solved = np.zeros((batch, n), dtype=bool)
    jacobians = np.full((batch, n, 6, s), np.nan)
    deferred = np.zeros((batch, n), dtype=bool)
    for level in range(int(levels.max()) + 1):
        rows = np.flatnonzero(levels == level)
        done = np.zeros((rows.size, n), dtype=bool)
        near = neighbours[rows]
        warm = (near >= 0)[:, None] & solved[np.maximum(near, 0)]
        if warm.any():
            previous = np.where(warm[..., None], angles[np.maximum(near, 0)], 0.0)
            step = np.zeros_like(previous)
            jac = jacobians[np.maximum(near, 0), :, :3]
            error = contacts[rows] - contacts[np.maximum(near, 0)]
            step[warm] = least_squares_steps(jac[warm], error[warm])
            found, converged, _ = _newton(
                hand, contacts[rows], previous + step, warm, tolerance, max_iterations
            )
            found, inside = _into_box(found, table)
            done = warm & converged & inside.all(axis=-1)
            angles[rows] = np.where(done[..., None], found, angles[rows])
        if level == 0:  # the seeds, solved cold; later waves defer their cold work
            more, found = _solve_cold(hand, table, contacts[rows], ~done, tolerance, max_iterations)
            angles[rows] = np.where(found[..., None], more, angles[rows])
            done |= found
        else:
            deferred[rows] = ~done
        solved[rows] = done
        # Pinocchio's Jacobians at the solutions: the result's, and the next wave's predictor.
        known = np.where(done[..., None], angles[rows], 0.0).reshape(rows.size, -1)
        jacobians[rows] = fingertip_jacobians(hand, known, True, done, with_tips=False)[0]
    # What warm starts missed (unreachable fingers, mostly): one multi-start search for all.
    cold = np.flatnonzero(deferred.any(axis=1))
    if cold.size:
        more, found = _solve_cold(
            hand, table, contacts[cold], deferred[cold], tolerance, max_iterations
        )
        angles[cold] = np.where(found[..., None], more, angles[cold])
        solved[cold] |= found
        known = np.where(found[..., None], more, 0.0).reshape(cold.size, -1)
        fresh = fingertip_jacobians(hand, known, True, found, with_tips=False)[0]
        jacobians[cold] = np.where(found[..., None, None], fresh, jacobians[cold])
    return angles.reshape(batch, -1), solved, jacobians
