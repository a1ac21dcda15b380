"""The fingers' chains as arrays, evaluated compiled over many poses (numba).

:func:`.chains.chain_arrays` reads each chain's joint placements and axes from its Pinocchio
model and holds these kernels to Pinocchio's fingertips and Jacobians; the numeric IK's
iterations run here, where a call a pose into Pinocchio would cost more than the arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class ChainArrays:
    """Each finger's chain as arrays read from its Pinocchio model, for batched evaluation.

    Attributes:
        placements: ``(n, s + 1, 4, 4)`` each joint's placement in its parent joint's frame
            (the first in the palm frame), then the fingertip frame's in the last joint's.
        axes: ``(n, s, 3)`` each joint's axis in its own frame.
        revolute: ``(n, s)`` revolute (else prismatic) joints.
    """

    placements: np.ndarray
    axes: np.ndarray
    revolute: np.ndarray


@numba.njit(cache=True, nogil=True)
def _rotate(rotation, matrix, out):  # noqa: D103  out = rotation @ matrix, 3 x 3
    for row in range(3):
        for col in range(3):
            out[row, col] = (
                rotation[row, 0] * matrix[0, col]
                + rotation[row, 1] * matrix[1, col]
                + rotation[row, 2] * matrix[2, col]
            )


@numba.njit(cache=True, nogil=True)
def _rodrigues(axis, angle, out):  # noqa: D103  I + sin [a]x + (1 - cos)(a a^T - I)
    sine, versine = np.sin(angle), 1.0 - np.cos(angle)
    for row in range(3):
        for col in range(3):
            identity = 1.0 if row == col else 0.0
            out[row, col] = identity + versine * (axis[row] * axis[col] - identity)
    out[0, 1] -= sine * axis[2]
    out[0, 2] += sine * axis[1]
    out[1, 0] += sine * axis[2]
    out[1, 2] -= sine * axis[0]
    out[2, 0] -= sine * axis[1]
    out[2, 1] += sine * axis[0]


@numba.njit(cache=True, nogil=True)
def _chain_one(placements, axes, revolute, angles, jacobian, tip, work):  # noqa: D103
    # one finger: placements (s + 1, 4, 4), axes (s, 3), angles (s,); fills (3, s) and (3,);
    # work (2 s + 10, 3) scratch: rotation, its product, a joint's turn, origins, directions
    s = len(angles)
    rotation, scratch, turn = work[0:3], work[3:6], work[6:9]
    origins, directions = work[10 : 10 + s], work[10 + s : 10 + 2 * s]
    position = tip
    rotation[:] = 0.0
    for row in range(3):
        rotation[row, row] = 1.0
        position[row] = 0.0
    for j in range(s + 1):
        frame = placements[j]
        for row in range(3):
            position[row] += (
                rotation[row, 0] * frame[0, 3]
                + rotation[row, 1] * frame[1, 3]
                + rotation[row, 2] * frame[2, 3]
            )
        _rotate(rotation, frame, scratch)
        rotation, scratch = scratch, rotation
        if j == s:
            break
        for row in range(3):
            origins[j, row] = position[row]
            directions[j, row] = (
                rotation[row, 0] * axes[j, 0]
                + rotation[row, 1] * axes[j, 1]
                + rotation[row, 2] * axes[j, 2]
            )
        if revolute[j]:
            _rodrigues(axes[j], angles[j], turn)
            _rotate(rotation, turn, scratch)
            rotation, scratch = scratch, rotation
        else:
            for row in range(3):
                position[row] += angles[j] * directions[j, row]
    for j in range(s):
        if revolute[j]:
            c, o = directions[j], origins[j]
            jacobian[0, j] = c[1] * (position[2] - o[2]) - c[2] * (position[1] - o[1])
            jacobian[1, j] = c[2] * (position[0] - o[0]) - c[0] * (position[2] - o[2])
            jacobian[2, j] = c[0] * (position[1] - o[1]) - c[1] * (position[0] - o[0])
        else:
            for row in range(3):
                jacobian[row, j] = directions[j, row]


@numba.njit(cache=True, nogil=True, parallel=True)
def _chains(placements, axes, revolute, angles, active, jacobians, tips):  # noqa: D103
    batch, n, s = angles.shape
    chunk = 256
    for first in numba.prange((batch + chunk - 1) // chunk):
        work = np.empty((2 * s + 10, 3))
        for b in range(first * chunk, min(batch, (first + 1) * chunk)):
            for k in range(n):
                if active[b, k]:
                    _chain_one(
                        placements[k],
                        axes[k],
                        revolute[k],
                        angles[b, k],
                        jacobians[b, k],
                        tips[b, k],
                        work,
                    )


def chain_jacobians(
    arrays: ChainArrays, angles: np.ndarray, active: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Fingertip linear Jacobians ``(N, n, 3, s)`` and fingertips ``(N, n, 3)``, batched.

    The product of each chain's placements and joint motions (Rodrigues' formula: the
    rotation about a unit axis a by theta is ``I + sin(theta) [a]x + (1 - cos(theta))
    (a a^T - I)``), the same kinematics as Pinocchio's (held to it by :func:`chain_arrays`),
    compiled over N for the numeric IK's iterations. ``angles`` ``(N, n, s)``; only
    ``active`` ``(N, n)`` fingers (NaN elsewhere).
    """
    batch, n, s = angles.shape
    jacobians = np.full((batch, n, 3, s), np.nan)
    tips = np.full((batch, n, 3), np.nan)
    if active is None:
        active = np.ones((batch, n), dtype=bool)
    _chains(
        np.ascontiguousarray(arrays.placements, dtype=float),
        np.ascontiguousarray(arrays.axes, dtype=float),
        np.ascontiguousarray(arrays.revolute, dtype=np.bool_),
        np.ascontiguousarray(angles, dtype=float),
        np.ascontiguousarray(active, dtype=np.bool_),
        jacobians,
        tips,
    )
    return jacobians, tips


@numba.njit(cache=True, nogil=True)
def _triple(a, b, c):  # noqa: D103  a . (b x c) of the first three entries
    return (
        a[0] * (b[1] * c[2] - b[2] * c[1])
        + a[1] * (b[2] * c[0] - b[0] * c[2])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
    )


@numba.njit(cache=True, nogil=True)
def _least_squares_step(jacobian, error, step):  # noqa: D103
    # step = J^+ e: Cramer's rule for a square J far from singular (columns c_j,
    # det = c_0 . (c_1 x c_2)), else the pseudo-inverse (rcond 1e-15)
    if jacobian.shape[1] == 3:
        c0, c1, c2 = jacobian[:, 0], jacobian[:, 1], jacobian[:, 2]
        det = _triple(c0, c1, c2)
        scale = 1.0
        for column in range(3):
            scale *= np.sqrt(np.sum(jacobian[:, column] ** 2))
        if abs(det) > 1e-8 * scale:
            step[0] = _triple(error, c1, c2) / det
            step[1] = _triple(c0, error, c2) / det
            step[2] = _triple(c0, c1, error) / det
            return
    step[:] = np.linalg.pinv(np.ascontiguousarray(jacobian), rcond=1e-15) @ error


@numba.njit(cache=True, nogil=True)
def _newton_one(placements, axes, revolute, contact, angles, tolerance, iterations, work):  # noqa: D103
    # Gauss-Newton on one fingertip; angles updated in place; returns (converged, lever)
    s = len(angles)
    jacobian, tip, error, step = np.empty((3, s)), np.empty(3), np.empty(3), np.empty(s)
    best, stalled, lever = np.inf, 0, np.inf
    for _ in range(iterations):
        _chain_one(placements, axes, revolute, angles, jacobian, tip, work)
        lever = np.sqrt(jacobian[0, 0] ** 2 + jacobian[1, 0] ** 2 + jacobian[2, 0] ** 2)
        size = 0.0
        for row in range(3):
            error[row] = contact[row] - tip[row]
            size += error[row] * error[row]
        if size < tolerance * tolerance:
            return True, lever
        stalled = 0 if size < 0.81 * best else stalled + 1
        best = min(best, size)
        if stalled >= 4:  # the error has not shrunk by 10 % for four steps
            return False, lever
        _least_squares_step(jacobian, error, step)
        norm = np.sqrt(np.sum(step**2))
        shrink = min(1.0, 1.0 / max(norm, 1e-300))  # at most 1 rad a step
        for j in range(s):
            angles[j] += shrink * step[j]
    return False, lever


@numba.njit(cache=True, nogil=True, parallel=True)
def _newtons(placements, axes, revolute, contacts, angles, solve, tolerance, iterations,
             converged, levers):  # noqa: D103  # fmt: skip
    batch, n, s = angles.shape
    chunk = 64
    for first in numba.prange((batch + chunk - 1) // chunk):
        work = np.empty((2 * s + 10, 3))
        for b in range(first * chunk, min(batch, (first + 1) * chunk)):
            for k in range(n):
                if solve[b, k]:
                    converged[b, k], levers[b, k] = _newton_one(
                        placements[k], axes[k], revolute[k], contacts[b, k], angles[b, k],
                        tolerance, iterations, work,
                    )  # fmt: skip


def chain_newton(
    arrays: ChainArrays,
    contacts: np.ndarray,
    start: np.ndarray,
    solve: np.ndarray,
    tolerance: float,
    max_iterations: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss-Newton on the fingertip positions ``(N, n, 3)`` from ``start`` ``(N, n, s)``.

    Compiled over the fingers of ``solve`` ``(N, n)``, each on its chain
    (:func:`chain_jacobians`' kinematics): a least-squares step (Cramer's rule for a square
    Jacobian far from singular, else the pseudo-inverse; undamped, which would stall the
    linear convergence onto a fold), at most 1 rad long. A finger stops when its error is
    below ``tolerance`` or has not shrunk by 10 % for four steps.

    Returns:
        Angles ``(N, n, s)``, converged ``(N, n)``, and ``(N, n)`` the fingertip speed per
        unit speed of the first joint where each finger stopped (inf where not solved).
    """
    angles = np.array(start, dtype=float)
    converged = np.zeros(solve.shape, dtype=bool)
    levers = np.full(solve.shape, np.inf)
    _newtons(
        np.ascontiguousarray(arrays.placements, dtype=float),
        np.ascontiguousarray(arrays.axes, dtype=float),
        np.ascontiguousarray(arrays.revolute, dtype=np.bool_),
        np.ascontiguousarray(contacts, dtype=float),
        angles,
        np.ascontiguousarray(solve, dtype=np.bool_),
        float(tolerance),
        int(max_iterations),
        converged,
        levers,
    )
    return angles, converged, levers


@numba.njit(cache=True, nogil=True, parallel=True)
def _steps(jacobians, errors, steps):  # noqa: D103
    for m in numba.prange(len(errors)):
        _least_squares_step(jacobians[m], errors[m], steps[m])


def least_squares_steps(jacobians: np.ndarray, errors: np.ndarray) -> np.ndarray:
    """Least-squares steps ``(M, s)`` for Jacobians ``(M, 3, s)`` and errors ``(M, 3)``.

    A square Jacobian far from singular (``|det| > 1e-8`` times the product of its column
    norms) is solved by Cramer's rule, the rest by the pseudo-inverse (rcond 1e-15): the
    step :func:`chain_newton` takes.
    """
    steps = np.empty((len(errors), jacobians.shape[-1]))
    if len(errors):
        _steps(
            np.ascontiguousarray(jacobians, dtype=float),
            np.ascontiguousarray(errors, dtype=float),
            steps,
        )
    return steps
