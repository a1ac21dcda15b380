"""Counting feasible and stable grasps over a spring grid at one ratio: the compiled loop.

As :mod:`.kernel`'s generic loop (the feasibility of every pair ``(i, j)`` from the separable
tables, rows pruned by interval bounds for three fingers with a cable each), then, for the
pairs already feasible, the restricted stiffness assembled from its own separable tables
(:class:`.stable.AffineStiffness`) and tested positive definite by an in-place Cholesky
factorisation (every pivot > 0). The plain search does not come here.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..statics import uniform_torque_limit
from .affine import AffineStatics
from .kernel import (
    CHUNKS,
    FUSED_FINGERS,
    _accumulate,
    _row_is_dead,
    _tables,
    _test_generic,
    run_chunks,
    spring_pairs,
    summed,
)
from .stable import AffineStiffness


@numba.njit(cache=True, nogil=True)
def _positive_definite(upper, second, j, size, matrix):  # noqa: D103
    # the matrix's lower triangle from the row-major upper triangle, then Cholesky in place
    entry = 0
    for row in range(size):
        for col in range(row, size):
            matrix[col, row] = upper[entry] + second[entry, j]
            entry += 1
    for col in range(size):
        pivot = matrix[col, col]
        for k in range(col):
            pivot -= matrix[col, k] * matrix[col, k]
        if not pivot > 0.0:  # NaN too
            return False
        pivot = math.sqrt(pivot)
        matrix[col, col] = pivot
        for row in range(col + 1, size):
            value = matrix[row, col]
            for k in range(col):
                value -= matrix[row, k] * matrix[col, k]
            matrix[row, col] = value / pivot
    return True


@numba.njit(cache=True, nogil=True)
def _chunk_stable(  # noqa: D103
    coefficients, stiffness, size, k2, kd2, k3, kd3, valid, start, stop, layout, limit,
    counts, torques,
):  # fmt: skip
    cables, actuators, fingers = layout[0], layout[1], layout[2]
    prune = cables == fingers == FUSED_FINGERS
    inner = len(k3)
    quantities = coefficients.shape[1]
    shifted = np.empty((len(k2), quantities))
    second = np.empty((quantities, inner))
    stiff_shifted = np.empty((len(k2), stiffness.shape[1]))
    stiff_second = np.empty((stiffness.shape[1], inner))
    low = np.empty(quantities)
    high = np.empty(quantities)
    matrix = np.empty((max(size, 1), max(size, 1)))
    ok = np.empty(inner, dtype=np.uint8)
    total = np.empty(inner)
    for g in range(start, stop):
        if not valid[g]:
            continue
        _tables(coefficients, g, k2, kd2, k3, kd3, shifted, second)
        _tables(stiffness, g, k2, kd2, k3, kd3, stiff_shifted, stiff_second)
        for q in range(quantities):
            low[q] = second[q].min()
            high[q] = second[q].max()
        for i in range(len(k2)):
            shift = shifted[i]
            if prune and _row_is_dead(shift, low, high, cables, actuators, limit):
                continue
            ok[:] = 1
            _test_generic(shift, second, ok, cables, actuators, fingers, limit)
            alive = 0
            for j in range(inner):
                if ok[j]:
                    good = _positive_definite(stiff_shifted[i], stiff_second, j, size, matrix)
                    ok[j] = np.uint8(good)
                    alive += ok[j]
            if alive:
                _accumulate(shift, second, ok, cables, cables + actuators, counts[i], torques[i],
                            total)  # fmt: skip


def count_stable(
    affine: AffineStatics,
    stiffness: AffineStiffness,
    k2: np.ndarray,
    delta2: np.ndarray,
    k3: np.ndarray,
    delta3: np.ndarray,
    workers: int | None = None,
    torque_limit: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Feasible and stable grasps and their overall torque for every spring set at one ratio.

    Args:
        affine: the grasps' statics at this ratio.
        stiffness: the same grasps' restricted stiffness (:func:`.stable.affine_stiffness`).
        k2: ``(n_K2,)`` grid values of K_a.
        delta2: ``(n_d2,)`` grid values of delta_a [rad].
        k3: ``(n_K3,)`` grid values of K_b.
        delta3: ``(n_d3,)`` grid values of delta_b [rad].
        workers: threads (default: one per usable CPU); the result does not depend on it.
        torque_limit: a grasp is feasible only if every |actuation torque| <= this.

    Returns:
        ``counts (n_K2, n_d2, n_K3, n_d3)`` int64 of the feasible and stable grasps, and
        ``torques``, the sum over them of sum |actuation|.
    """
    coefficients = np.ascontiguousarray(affine.coefficients, dtype=float)
    upper = np.ascontiguousarray(stiffness.coefficients, dtype=float)
    k2g, kd2, k3g, kd3 = spring_pairs(k2, delta2, k3, delta3)
    valid = np.ascontiguousarray(affine.valid)
    grasps = len(coefficients)
    chunks = min(CHUNKS, max(1, grasps))
    counts = np.zeros((chunks, len(k2g), len(k3g)), dtype=np.int64)
    torques = np.zeros((chunks, len(k2g), len(k3g)))
    layout = np.array([affine.cable_count, affine.actuator_count, affine.finger_count])
    limit = uniform_torque_limit(torque_limit, "the design kernel")
    limit = np.inf if limit is None else limit

    def run(chunk: int) -> None:
        start, stop = chunk * grasps // chunks, (chunk + 1) * grasps // chunks
        _chunk_stable(
            coefficients, upper, stiffness.size, k2g, kd2, k3g, kd3, valid, start, stop,
            layout, limit, counts[chunk], torques[chunk],
        )  # fmt: skip

    run_chunks(run, chunks, workers)
    return summed(counts, torques, (len(k2), len(delta2), len(k3), len(delta3)))
