"""The numeric IK's cold search: Newton on each fingertip, multi-started from a seed table.

The table samples each finger's fingertip over its assembly-mode box (the model's
``ik_lower``/``ik_upper``); a Lipschitz bound on the table proves which parts of the box hold
no solution. :mod:`.numeric` solves a batch with it and with warm starts.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..model import HandModel
from .batched import chain_newton
from .chains import (
    LIMIT_SLACK,
    chain_arrays,
    finger_ranks,
    joint_reach,
    pinocchio_fingertips,
)

TABLE_SPACING = np.pi / 16  # [rad] largest step between the numeric IK's seed samples
SEEDS_PER_HALF_BOX = 8  # numeric IK retries: nearest samples of each half-box
NEAR_AXIS = 0.25  # retry when the first joint moves the tip less than this x reach per rad


@dataclass(frozen=True)
class SeedTable:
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
def seed_table(hand: HandModel, joint_limits: bool) -> SeedTable:
    """The seed table of ``hand``'s fingers (cached); the box within the joint limits if asked."""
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
    return SeedTable(lower, upper, periodic, angles, half_box, trees, bound, reach, inner_reach)


def into_box(angles: np.ndarray, table: SeedTable) -> tuple[np.ndarray, np.ndarray]:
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


def newton(
    hand: HandModel,
    contacts: np.ndarray,
    start: np.ndarray,
    solve: np.ndarray,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`.batched.chain_newton` on ``hand``'s chains (same arguments and returns).

    Unconstrained: a start near the box's edge may converge to a twin solution just outside
    it, which the caller rejects.
    """
    stall = finger_ranks(hand).stall_tolerance()
    return chain_newton(
        chain_arrays(hand), contacts, start, solve, tolerance, max_iterations, stall
    )


def _ranked_starts(
    table: SeedTable, contacts: np.ndarray, per_box: int, wanted: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Newton seeds from the ``per_box`` nearest samples of every half-box, nearest first.

    Only the fingers of ``wanted`` ``(N, n)`` are looked up (the others get no plausible seed).
    The KD-trees are queried on one thread: scipy starts its worker threads anew at every
    query, and the map's cold batches (about 2,000 and 500 poses on the 181^2 slice) ran
    slower with ``workers=2`` than without.

    Returns:
        ``(N, n, A)`` the seeds' rows of ``table.angles`` and whether each may lead to a
        solution (its half-box's nearest sample is within the Lipschitz bound).
    """
    batch, n = contacts.shape[:2]
    boxes = len(table.trees[0])
    distance = np.full((batch, n, boxes * per_box), np.inf)
    samples = np.zeros((batch, n, boxes * per_box), dtype=np.intp)
    members = [np.flatnonzero(table.half_box == b) for b in range(boxes)]  # each tree's rows
    for k in range(n):
        rows = np.arange(batch) if wanted is None else np.flatnonzero(wanted[:, k])
        if not rows.size:
            continue
        for b in range(boxes):
            near, nearest = table.trees[k][b].query(contacts[rows, k], k=per_box)
            columns = slice(b * per_box, (b + 1) * per_box)
            distance[rows, k, columns] = near.reshape(rows.size, per_box)
            samples[rows, k, columns] = members[b][nearest.reshape(rows.size, per_box)]
    order = np.argsort(distance, axis=2)
    distance = np.take_along_axis(distance, order, axis=2)
    samples = np.take_along_axis(samples, order, axis=2)
    return samples, distance <= table.bound[:, None]


def _attempts(
    hand: HandModel,
    table: SeedTable,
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
    samples, plausible = _ranked_starts(table, contacts, per_box, wanted)
    batch, n, attempts = samples.shape
    fingers = np.arange(n)
    solved = np.zeros((batch, n), dtype=bool)
    near_axis = np.zeros((batch, n), dtype=bool)
    angles = np.where(wanted[..., None], table.angles[samples[:, :, 0], fingers], 0.0)
    for attempt in range(attempts):
        todo = wanted & ~solved & plausible[:, :, attempt]
        rows = np.flatnonzero(todo.any(axis=1))
        if rows.size == 0:
            break
        starts = table.angles[samples[rows, :, attempt], fingers]  # (R, n, s)
        found, converged, lever = newton(
            hand, contacts[rows], starts, todo[rows], tolerance, max_iterations
        )
        found, inside = into_box(found, table)
        accept = todo[rows] & converged & inside.all(axis=-1)
        angles[rows] = np.where(accept[..., None], found, angles[rows])
        solved[rows] |= accept
        near_axis[rows] |= todo[rows] & ~accept & (lever < NEAR_AXIS * table.reach[:, 0])
    return angles, solved, near_axis


def solve_cold(
    hand: HandModel,
    table: SeedTable,
    contacts: np.ndarray,
    fingers: np.ndarray,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, np.ndarray]:
    """The multi-start search of :func:`.numeric.solve_fingers` for ``fingers`` ``(N, n)``."""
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
