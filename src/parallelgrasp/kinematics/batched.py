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


# Rotations are 9-tuples, row-major: the chain stays in registers (no scratch matrices).


@numba.njit(cache=True, nogil=True)
def _apply(r, x, y, z):  # noqa: D103  r @ (x, y, z)
    return (
        r[0] * x + r[1] * y + r[2] * z,
        r[3] * x + r[4] * y + r[5] * z,
        r[6] * x + r[7] * y + r[8] * z,
    )


@numba.njit(cache=True, nogil=True)
def _compose(r, m):  # noqa: D103  r @ m
    return (
        r[0] * m[0] + r[1] * m[3] + r[2] * m[6],
        r[0] * m[1] + r[1] * m[4] + r[2] * m[7],
        r[0] * m[2] + r[1] * m[5] + r[2] * m[8],
        r[3] * m[0] + r[4] * m[3] + r[5] * m[6],
        r[3] * m[1] + r[4] * m[4] + r[5] * m[7],
        r[3] * m[2] + r[4] * m[5] + r[5] * m[8],
        r[6] * m[0] + r[7] * m[3] + r[8] * m[6],
        r[6] * m[1] + r[7] * m[4] + r[8] * m[7],
        r[6] * m[2] + r[7] * m[5] + r[8] * m[8],
    )


@numba.njit(cache=True, nogil=True)
def _block(frame):  # noqa: D103  the rotation of a 4 x 4 placement
    return (
        frame[0, 0], frame[0, 1], frame[0, 2],
        frame[1, 0], frame[1, 1], frame[1, 2],
        frame[2, 0], frame[2, 1], frame[2, 2],
    )  # fmt: skip


@numba.njit(cache=True, nogil=True)
def _rodrigues(x, y, z, angle):  # noqa: D103  I + sin [a]x + (1 - cos)(a a^T - I), a = (x, y, z)
    sine, versine = np.sin(angle), 1.0 - np.cos(angle)
    return (
        1.0 + versine * (x * x - 1.0), versine * (x * y) - sine * z, versine * (x * z) + sine * y,
        versine * (y * x) + sine * z, 1.0 + versine * (y * y - 1.0), versine * (y * z) - sine * x,
        versine * (z * x) - sine * y, versine * (z * y) + sine * x, 1.0 + versine * (z * z - 1.0),
    )  # fmt: skip


@numba.njit(cache=True, nogil=True)
def _chain_one(placements, axes, revolute, angles, jacobian, tip, work):  # noqa: D103
    # one finger: placements (s + 1, 4, 4), axes (s, 3), angles (s,); fills (3, s) and (3,);
    # work (2 s, 3) scratch: each joint's origin, then its axis, palm frame
    s = len(angles)
    rotation = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    px, py, pz = 0.0, 0.0, 0.0
    for j in range(s + 1):
        frame = placements[j]
        dx, dy, dz = _apply(rotation, frame[0, 3], frame[1, 3], frame[2, 3])
        px, py, pz = px + dx, py + dy, pz + dz
        rotation = _compose(rotation, _block(frame))
        if j == s:
            break
        x, y, z = axes[j, 0], axes[j, 1], axes[j, 2]
        dx, dy, dz = _apply(rotation, x, y, z)
        work[j, 0], work[j, 1], work[j, 2] = px, py, pz
        work[s + j, 0], work[s + j, 1], work[s + j, 2] = dx, dy, dz
        if revolute[j]:
            rotation = _compose(rotation, _rodrigues(x, y, z, angles[j]))
        else:
            px, py, pz = px + angles[j] * dx, py + angles[j] * dy, pz + angles[j] * dz
    tip[0], tip[1], tip[2] = px, py, pz
    for j in range(s):
        o, c = work[j], work[s + j]
        if revolute[j]:
            jacobian[0, j] = c[1] * (pz - o[2]) - c[2] * (py - o[1])
            jacobian[1, j] = c[2] * (px - o[0]) - c[0] * (pz - o[2])
            jacobian[2, j] = c[0] * (py - o[1]) - c[1] * (px - o[0])
        else:
            for row in range(3):
                jacobian[row, j] = c[row]


@numba.njit(cache=True, nogil=True, parallel=True)
def _chains(placements, axes, revolute, angles, active, jacobians, tips):  # noqa: D103
    batch, n, s = angles.shape
    chunk = 256
    for first in numba.prange((batch + chunk - 1) // chunk):
        work = np.empty((2 * s, 3))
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
            scale *= np.sqrt(_squared_norm(jacobian[:, column]))
        if abs(det) > 1e-8 * scale:
            step[0] = _triple(error, c1, c2) / det
            step[1] = _triple(c0, error, c2) / det
            step[2] = _triple(c0, c1, error) / det
            return
    step[:] = np.linalg.pinv(np.ascontiguousarray(jacobian), rcond=1e-15) @ error


@numba.njit(cache=True, nogil=True)
def _squared_norm(vector):  # noqa: D103  in index order, as np.sum(vector ** 2), no temporary
    total = 0.0
    for value in vector:
        total += value * value
    return total


@numba.njit(cache=True, nogil=True)
def _newton_one(placements, axes, revolute, contact, angles, tolerance, stall, iterations,
                work, jacobian, tip, error, step):  # noqa: D103  # fmt: skip
    # Gauss-Newton on one fingertip; angles updated in place; returns (converged, lever);
    # work, jacobian (3, s), tip, error (3,) and step (s,) are scratch; a stalled finger
    # counts as converged when its error is within ``stall`` (a rank-deficient finger)
    s = len(angles)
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
            return size <= stall * stall, lever
        _least_squares_step(jacobian, error, step)
        norm = np.sqrt(_squared_norm(step))
        shrink = min(1.0, 1.0 / max(norm, 1e-300))  # at most 1 rad a step
        for j in range(s):
            angles[j] += shrink * step[j]
    return False, lever


@numba.njit(cache=True, nogil=True, parallel=True)
def _newtons(placements, axes, revolute, contacts, angles, solve, tolerance, stalls,
             iterations, converged, levers):  # noqa: D103  # fmt: skip
    batch, n, s = angles.shape
    chunk = 64
    for first in numba.prange((batch + chunk - 1) // chunk):
        work = np.empty((2 * s, 3))
        jacobian, tip, error, step = np.empty((3, s)), np.empty(3), np.empty(3), np.empty(s)
        for b in range(first * chunk, min(batch, (first + 1) * chunk)):
            for k in range(n):
                if solve[b, k]:
                    converged[b, k], levers[b, k] = _newton_one(
                        placements[k], axes[k], revolute[k], contacts[b, k], angles[b, k],
                        tolerance, stalls[k], iterations, work, jacobian, tip, error, step,
                    )  # fmt: skip


def chain_newton(
    arrays: ChainArrays,
    contacts: np.ndarray,
    start: np.ndarray,
    solve: np.ndarray,
    tolerance: float,
    max_iterations: int,
    stall_tolerance: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss-Newton on the fingertip positions ``(N, n, 3)`` from ``start`` ``(N, n, s)``.

    Compiled over the fingers of ``solve`` ``(N, n)``, each on its chain
    (:func:`chain_jacobians`' kinematics): a least-squares step (Cramer's rule for a square
    Jacobian far from singular, else the pseudo-inverse; undamped, which would stall the
    linear convergence onto a fold), at most 1 rad long. A finger stops when its error is
    below ``tolerance`` or has not shrunk by 10 % for four steps; a finger that stops so
    counts as converged where its error is within its ``stall_tolerance`` ``(n,)`` (0 by
    default: never; a rank-deficient finger's least-squares point, see
    :meth:`.chains.FingerRanks.stall_tolerance`).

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
        np.zeros(contacts.shape[1])
        if stall_tolerance is None
        else np.ascontiguousarray(stall_tolerance, dtype=float),
        int(max_iterations),
        converged,
        levers,
    )
    return angles, converged, levers


@numba.njit(cache=True, nogil=True)
def _steps(jacobians, errors, steps):  # noqa: D103
    # serial: a wave's steps take about 0.5 ms, less than waking threads on a busy machine
    for m in range(len(errors)):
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
