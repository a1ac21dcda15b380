"""Inverse kinematics of a hand with position couplings, in its independent coordinates only.

A coupling ties joints of one finger or of several (Romeo's fingers all follow ``LHand``), so
the fingers are no longer separate problems: every fingertip is solved at once for the
coordinates ``u`` (``theta = E u + c``, :class:`~parallelgrasp.model.couplings.Coordinates`),
by damped Gauss-Newton on the stacked fingertip errors ``(3 n)``, multi-started from a grid
over the coordinates' box. Where there are fewer coordinates than the contacts' constraints (a
rigidly coupled hand: a structure) only the grasps built for the hand are reached; elsewhere
the least-squares minimum leaves a fingertip off its contact and that finger is unsolved.
Every joint angle returned is ``E u + c`` of the ``u`` found: a coupled joint follows its
leader to round-off.
"""

from __future__ import annotations

import numpy as np

from ..model import HandModel
from .batched import chain_jacobians
from .chains import LIMIT_SLACK, chain_arrays, fingertip_jacobians, joint_reach

GRID_POINTS = 4097  # seed samples of the coordinates' box, shared among its axes
STARTS = 4  # Gauss-Newton starts a pose, from its nearest samples
REACHED_TOLERANCE = 1e-10  # x the hand's reach: a fingertip this near its contact is on it
DAMPING = 1e-12  # Levenberg's, x the trace of J^T J / u


def coordinate_box(hand: HandModel, joint_limits: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(u,)`` the coordinates' box: every joint in its assembly-mode box (and its limits)."""
    lower = np.concatenate([f.ik_lower for f in hand.fingers]).astype(float)
    upper = np.concatenate([f.ik_upper for f in hand.fingers]).astype(float)
    if joint_limits:
        lower, upper = np.maximum(lower, hand.lower), np.minimum(upper, hand.upper)
    low, high = hand.coordinates.box(lower, upper)
    seed = hand.coordinates.of(np.concatenate([f.ik_seed for f in hand.fingers]))
    return np.where(np.isfinite(low), low, seed - np.pi), np.where(
        np.isfinite(high), high, seed + np.pi
    )


def _tips_and_jacobians(hand: HandModel, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(N, 3 n)`` stacked fingertips and ``(N, 3 n, m)`` their Jacobian in the joint rates."""
    batch, n = len(angles), hand.finger_count
    if hand.uniform_joints is not None:
        s = hand.uniform_joints
        jacobians, tips = chain_jacobians(chain_arrays(hand), angles.reshape(batch, n, s))
    else:
        jacobians, tips = fingertip_jacobians(hand, angles)
    stacked = np.zeros((batch, n, 3, hand.joint_count))
    for k, columns in enumerate(hand.finger_columns):
        stacked[:, k][..., columns] = jacobians[:, k, :, : columns.size]
    return tips.reshape(batch, 3 * n), stacked.reshape(batch, 3 * n, hand.joint_count)


def _seeds(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """``(G, u)`` a grid over the box, about :data:`GRID_POINTS` samples in all."""
    per_axis = max(2, int(round(GRID_POINTS ** (1.0 / low.size))))
    axes = [np.linspace(a, b, per_axis) for a, b in zip(low, high, strict=True)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, low.size)


def coupled_groups(hand: HandModel) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """The fingers that couplings join, and their coordinates: ``((fingers, coordinates), ...)``.

    Fingers no coupling joins are solved apart (their own groups), which keeps the seed grid
    fine: a group's grid spans only its own coordinates.
    """
    finger_of = {j: k for k, cols in enumerate(hand.finger_columns) for j in cols}
    index = {name: j for j, name in enumerate(hand.joint_names)}
    parent = list(range(hand.finger_count))

    def root(k: int) -> int:
        while parent[k] != k:
            k = parent[k]
        return k

    for coupling in hand.couplings:
        a, b = finger_of[index[coupling.follower]], finger_of[index[coupling.leader]]
        parent[root(a)] = root(b)
    owners = np.array([root(finger_of[int(j)]) for j in hand.coordinates.columns])
    groups = []
    for r in sorted({root(k) for k in range(hand.finger_count)}):
        fingers = np.array([k for k in range(hand.finger_count) if root(k) == r])
        groups.append((fingers, np.flatnonzero(owners == r)))
    return tuple(groups)


def _gauss_newton(hand, targets, u, rows, columns, low, high, tolerance, max_iterations):
    """``(R, u)`` damped Gauss-Newton on some fingertip rows, in some coordinates.

    Only ``rows`` of the stacked fingertip errors and the coordinates ``columns`` take part
    (the others held); the coordinates are kept in the box ``[low, high]`` ``(u,)``.
    """
    coordinates = hand.coordinates
    matrix = coordinates.matrix[:, columns]
    u = u.copy()
    for _ in range(max_iterations):
        tips, jacobian = _tips_and_jacobians(hand, coordinates.joint_angles(u))
        error = (targets - tips)[:, rows]
        if np.abs(error).max(initial=0.0) <= tolerance:
            break
        reduced = jacobian[:, rows] @ matrix  # (R, rows, c)
        normal = np.swapaxes(reduced, 1, 2) @ reduced
        trace = np.trace(normal, axis1=1, axis2=2)[:, None, None] / columns.size
        normal += DAMPING * (trace + 1e-300) * np.eye(columns.size)
        step = np.linalg.solve(normal, (np.swapaxes(reduced, 1, 2) @ error[..., None]))[..., 0]
        u[:, columns] = np.clip(u[:, columns] + step, low[columns], high[columns])
    return u


def _solve_group(hand, targets, base, fingers, columns, box, tolerance, max_iterations):
    """``(N, u)`` ``base`` with one group's coordinates solved from its nearest seeds."""
    low, high = box
    batch = len(targets)
    rows = (3 * fingers[:, None] + np.arange(3)).ravel()
    grid = _seeds(low[columns], high[columns])
    seeds = np.repeat(base[:1], len(grid), axis=0)
    seeds[:, columns] = grid
    seed_tips = _tips_and_jacobians(hand, hand.coordinates.joint_angles(seeds))[0][:, rows]
    distance = np.linalg.norm(targets[:, None, rows] - seed_tips[None], axis=2)  # (N, G)
    starts = min(STARTS, len(grid))
    nearest = np.argsort(distance, axis=1)[:, :starts]  # (N, K)
    start = np.repeat(base, starts, axis=0)
    start[:, columns] = grid[nearest.ravel()]
    found = _gauss_newton(
        hand, np.repeat(targets, starts, axis=0), start, rows, columns, low, high, tolerance,
        max_iterations,
    )  # fmt: skip
    tips = _tips_and_jacobians(hand, hand.coordinates.joint_angles(found))[0]
    gaps = np.abs(tips[:, rows] - np.repeat(targets[:, rows], starts, axis=0)).max(axis=1)
    best = np.argmin(gaps.reshape(batch, starts), axis=1)
    return found.reshape(batch, starts, -1)[np.arange(batch), best]


def coupled_ik(
    hand: HandModel,
    contacts: np.ndarray,
    tolerance: float,
    max_iterations: int,
    joint_limits: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint angles ``E u + c`` that put the fingertips on their contacts, solved for u.

    Each group of fingers that couplings join (:func:`coupled_groups`) is solved on its own.

    Args:
        hand: a hand with couplings.
        contacts: ``(N, n, 3)`` contact points, palm frame.
        tolerance: fingertip position error to stop at [model length].
        max_iterations: Gauss-Newton steps a start.
        joint_limits: keep every joint within its limits as well as its assembly-mode box.

    Returns:
        ``(N, m)`` angles, ``(N, n)`` fingers on their contacts (to
        :data:`REACHED_TOLERANCE` times the hand's reach), ``(N, n, 6, s)`` fingertip
        Jacobians at the angles.
    """
    batch, n = contacts.shape[:2]
    low, high = coordinate_box(hand, joint_limits)
    if np.any(low > high + LIMIT_SLACK):
        return (
            np.full((batch, hand.joint_count), np.nan),
            np.zeros((batch, n), dtype=bool),
            np.zeros((batch, n, 6, hand.max_joints)),
        )
    targets = contacts.reshape(batch, 3 * n)
    u = np.repeat(0.5 * (low + high)[None], batch, axis=0)
    for fingers, columns in coupled_groups(hand):
        u = _solve_group(hand, targets, u, fingers, columns, (low, high), tolerance, max_iterations)
    angles = hand.coordinates.joint_angles(u)
    tips = _tips_and_jacobians(hand, angles)[0].reshape(batch, n, 3)
    reach = float(joint_reach(hand)[0][:, 0].max())
    solved = np.linalg.norm(tips - contacts, axis=2) <= max(tolerance, REACHED_TOLERANCE * reach)
    jacobians = fingertip_jacobians(hand, angles, angular=True, with_tips=False)[0]
    return angles, solved, jacobians
