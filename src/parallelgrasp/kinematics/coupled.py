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


def _gauss_newton(hand, targets, start, low, high, tolerance, max_iterations) -> np.ndarray:
    """``(R, u)`` damped Gauss-Newton on ``|tips(E u + c) - targets|^2``, kept in the box."""
    coordinates, matrix = hand.coordinates, hand.coordinates.matrix
    u = start.copy()
    for _ in range(max_iterations):
        tips, jacobian = _tips_and_jacobians(hand, coordinates.joint_angles(u))
        error = targets - tips
        if np.abs(error).max(initial=0.0) <= tolerance:
            break
        reduced = jacobian @ matrix  # (R, 3 n, u)
        normal = np.swapaxes(reduced, 1, 2) @ reduced
        trace = np.trace(normal, axis1=1, axis2=2)[:, None, None] / u.shape[1]
        normal += DAMPING * (trace + 1e-300) * np.eye(u.shape[1])
        step = np.linalg.solve(normal, (np.swapaxes(reduced, 1, 2) @ error[..., None]))[..., 0]
        u = np.clip(u + step, low, high)
    return u


def coupled_ik(
    hand: HandModel,
    contacts: np.ndarray,
    tolerance: float,
    max_iterations: int,
    joint_limits: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint angles ``E u + c`` that put the fingertips on their contacts, solved for u.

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
        empty = np.zeros((batch, n), dtype=bool)
        return (
            np.full((batch, hand.joint_count), np.nan),
            empty,
            np.zeros((batch, n, 6, hand.max_joints)),
        )
    seeds = _seeds(low, high)
    seed_tips = _tips_and_jacobians(hand, hand.coordinates.joint_angles(seeds))[0]
    targets = contacts.reshape(batch, 3 * n)
    distance = np.linalg.norm(targets[:, None, :] - seed_tips[None], axis=2)  # (N, G)
    starts = min(STARTS, len(seeds))
    nearest = np.argsort(distance, axis=1)[:, :starts]  # (N, K)
    found = _gauss_newton(
        hand, np.repeat(targets, starts, axis=0), seeds[nearest.ravel()], low, high,
        tolerance, max_iterations,
    ).reshape(batch, starts, -1)  # fmt: skip
    angles = hand.coordinates.joint_angles(found)  # (N, K, m)
    tips = _tips_and_jacobians(hand, angles.reshape(batch * starts, -1))[0]
    gaps = np.linalg.norm(
        tips.reshape(batch, starts, n, 3) - contacts[:, None], axis=3
    )  # (N, K, n)
    best = np.argmin(gaps.max(axis=2), axis=1)
    rows = np.arange(batch)
    angles, gaps = angles[rows, best], gaps[rows, best]
    reach = float(joint_reach(hand)[0][:, 0].max())
    solved = gaps <= max(tolerance, REACHED_TOLERANCE * reach)
    jacobians = fingertip_jacobians(hand, angles, angular=True, with_tips=False)[0]
    return angles, solved, jacobians
