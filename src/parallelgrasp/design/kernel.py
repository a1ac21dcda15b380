"""Counting feasible grasps over a spring grid at one ratio: the compiled inner loop.

The spring grid splits into pairs ``(K2, delta2)`` (index i) and ``(K3, delta3)`` (index j)
whose contributions add: quantity ``q`` of grasp ``g`` under set ``(i, j)`` is
``shifted[i, q] + second[q, j]`` with ``shifted`` the constant plus the (K2, delta2) part and
``second`` the (K3, delta3) part, both tabulated per grasp (they stay in the L1 cache). For
each grasp and i the loop over j is branch-free and vectorised by the compiler. Fixed chunks
of grasps run on threads (the compiled loop releases the GIL) and are summed in a fixed
order, so the result does not depend on the number of threads. A torque limit T (``inf``
for none) adds ``|actuation torque| <= T`` on every actuator, in a separate pass run only
when T is finite, so the unlimited search does no extra work.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numba
import numpy as np

from ..statics import cone_holds_compiled, uniform_torque_limit
from .affine import AffineStatics

FUSED_FINGERS = 3  # the fused loop unrolls three contacts of a cable each (any actuators)
CHUNKS = 16  # fixed partition of the grasps: the torque sums do not depend on the thread count


@numba.njit(cache=True, nogil=True)
def _tables(coefficients, g, k2, kd2, k3, kd3, shifted, second):  # noqa: D103
    for q in range(coefficients.shape[1]):
        constant, c_k2, c_kd2, c_k3, c_kd3 = coefficients[g, q]
        for i in range(len(k2)):
            shifted[i, q] = constant + (c_k2 * k2[i] + c_kd2 * kd2[i])
        for j in range(len(k3)):
            second[q, j] = c_k3 * k3[j] + c_kd3 * kd3[j]


@numba.njit(cache=True, nogil=True)
def _accumulate(shift, second, ok, first_torque, last_torque, counts_row, torques_row, total):  # noqa: D103, E501
    # torques outer, pairs inner: each pair's sum runs over q in the same order as a q-inner
    # loop would (the same bits), and the inner loop vectorises for any torque count; total
    # is scratch of the pairs' length
    inner = len(ok)
    total[:] = 0.0
    for q in range(first_torque, last_torque):
        s = shift[q]
        for j in range(inner):
            total[j] += abs(s + second[q, j])
    for j in range(inner):
        counts_row[j] += ok[j]
        torques_row[j] += total[j] if ok[j] else 0.0


@numba.njit(cache=True, nogil=True)
def _smallest_magnitude(low, high):  # noqa: D103
    if low <= 0.0 <= high:
        return 0.0
    return min(abs(low), abs(high))


@numba.njit(cache=True, nogil=True)
def _within_limit(shift, second, ok, first_torque, last_torque, limit):  # noqa: D103
    # ok[j] &= |torque q| <= limit for every actuator q; returns the pairs still feasible
    alive = 0
    for j in range(len(ok)):
        inside = np.uint8(1)
        for q in range(first_torque, last_torque):
            inside &= np.uint8(abs(shift[q] + second[q, j]) <= limit)
        ok[j] &= inside
        alive += ok[j]
    return alive


@numba.njit(cache=True, nogil=True)
def _row_is_dead(s, low, high, cables, actuators, limit):  # noqa: D103
    # True only if no j can be feasible: with x in [s + low, s + high] and rounding monotone,
    # the bounds below never exceed (or undercut) what the loop over j computes. Rows as in
    # AffineStatics: cables, actuation torques, three cone heads, then two tails a finger.
    heads = cables + actuators
    for q in range(cables):
        if s[q] + high[q] <= 0.0:
            return True
    for q in range(heads, heads + 3):
        if s[q] + high[q] <= 0.0:
            return True
    if limit < np.inf:  # some actuation torque exceeds the limit for every j
        for q in range(cables, heads):
            if _smallest_magnitude(s[q] + low[q], s[q] + high[q]) > limit:
                return True
    for k in range(3):
        head = s[heads + k] + high[heads + k]
        q = heads + 3 + 2 * k
        m0 = _smallest_magnitude(s[q] + low[q], s[q] + high[q])
        m1 = _smallest_magnitude(s[q + 1] + low[q + 1], s[q + 1] + high[q + 1])
        if not cone_holds_compiled(head, m0 * m0 + m1 * m1):
            return True
    return False


@numba.njit(cache=True, nogil=True)
def _chunk_three(  # noqa: D103
    coefficients, k2, kd2, k3, kd3, valid, start, stop, cables, actuators, limit, counts, torques
):
    # Three fingers with a cable each, the fused loop: rows as in AffineStatics (cables,
    # actuation torques, heads h, tails t), their offsets from the counts.
    inner = len(k3)
    quantities = coefficients.shape[1]
    h = cables + actuators
    t = h + 3
    shifted = np.empty((len(k2), quantities))
    second = np.empty((quantities, inner))
    low = np.empty(quantities)
    high = np.empty(quantities)
    ok = np.empty(inner, dtype=np.uint8)
    total = np.empty(inner)
    for g in range(start, stop):
        if not valid[g]:
            continue
        _tables(coefficients, g, k2, kd2, k3, kd3, shifted, second)
        b = second
        for q in range(quantities):
            low[q] = b[q].min()
            high[q] = b[q].max()
        for i in range(len(k2)):
            s = shifted[i]
            if _row_is_dead(s, low, high, cables, actuators, limit):
                continue
            alive = 0
            for j in range(inner):
                n0 = s[h] + b[h, j]
                n1 = s[h + 1] + b[h + 1, j]
                n2 = s[h + 2] + b[h + 2, j]
                t0 = s[t] + b[t, j]
                t1 = s[t + 1] + b[t + 1, j]
                t2 = s[t + 2] + b[t + 2, j]
                t3 = s[t + 3] + b[t + 3, j]
                t4 = s[t + 4] + b[t + 4, j]
                t5 = s[t + 5] + b[t + 5, j]
                good = (
                    (s[0] + b[0, j] > 0.0)
                    & (s[1] + b[1, j] > 0.0)
                    & (s[2] + b[2, j] > 0.0)
                    & cone_holds_compiled(n0, t0 * t0 + t1 * t1)
                    & cone_holds_compiled(n1, t2 * t2 + t3 * t3)
                    & cone_holds_compiled(n2, t4 * t4 + t5 * t5)
                )
                ok[j] = np.uint8(good)
                alive += ok[j]
            if alive and limit < np.inf:
                alive = _within_limit(s, b, ok, cables, h, limit)
            if alive:
                _accumulate(s, b, ok, cables, h, counts[i], torques[i], total)


@numba.njit(cache=True, nogil=True)
def _test_generic(shift, second, ok, cables, actuators, fingers, limit):  # noqa: D103
    # ok[j] &= cables pull, cones hold and (with a limit) every |torque| <= limit
    inner = len(ok)
    normal_start = cables + actuators
    for q in range(cables):
        for j in range(inner):
            ok[j] &= np.uint8(shift[q] + second[q, j] > 0.0)
    for k in range(fingers):
        qn = normal_start + k
        qt = normal_start + fingers + 2 * k
        for j in range(inner):
            head = shift[qn] + second[qn, j]
            f1 = shift[qt] + second[qt, j]
            f2 = shift[qt + 1] + second[qt + 1, j]
            ok[j] &= np.uint8(cone_holds_compiled(head, f1 * f1 + f2 * f2))
    if limit < np.inf:
        _within_limit(shift, second, ok, cables, normal_start, limit)


@numba.njit(cache=True, nogil=True)
def _chunk_generic(  # noqa: D103
    coefficients,
    k2,
    kd2,
    k3,
    kd3,
    valid,
    start,
    stop,
    cables,
    actuators,
    fingers,
    limit,
    counts,
    torques,
):
    inner = len(k3)
    normal_start = cables + actuators
    shifted = np.empty((len(k2), coefficients.shape[1]))
    second = np.empty((coefficients.shape[1], inner))
    ok = np.empty(inner, dtype=np.uint8)
    total = np.empty(inner)
    for g in range(start, stop):
        if not valid[g]:
            continue
        _tables(coefficients, g, k2, kd2, k3, kd3, shifted, second)
        for i in range(len(k2)):
            shift = shifted[i]
            for j in range(inner):
                ok[j] = 1
            _test_generic(shift, second, ok, cables, actuators, fingers, limit)
            _accumulate(shift, second, ok, cables, normal_start, counts[i], torques[i], total)


@numba.njit(cache=True, nogil=True)
def _chunk_box(  # noqa: D103
    coefficients,
    constants,
    k2,
    kd2,
    k3,
    kd3,
    valid,
    start,
    stop,
    cables,
    actuators,
    fingers,
    limit,
    counts,
    torques,
):
    # constants (N, V, Q): the constant column under each vertex load; the spring columns are
    # the nominal's (they do not depend on the load). Torques summed are the nominal's.
    inner = len(k3)
    quantities = coefficients.shape[1]
    normal_start = cables + actuators
    shifted = np.empty((len(k2), quantities))
    second = np.empty((quantities, inner))
    moved = np.empty(quantities)
    ok = np.empty(inner, dtype=np.uint8)
    total = np.empty(inner)
    for g in range(start, stop):
        if not valid[g]:
            continue
        _tables(coefficients, g, k2, kd2, k3, kd3, shifted, second)
        for i in range(len(k2)):
            shift = shifted[i]
            for j in range(inner):
                ok[j] = 1
            _test_generic(shift, second, ok, cables, actuators, fingers, limit)
            for v in range(constants.shape[1]):
                for q in range(quantities):
                    moved[q] = shift[q] + (constants[g, v, q] - coefficients[g, q, 0])
                _test_generic(moved, second, ok, cables, actuators, fingers, limit)
            _accumulate(shift, second, ok, cables, normal_start, counts[i], torques[i], total)


def worker_count() -> int:
    """Threads for the compiled loop: the CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def count_feasible(
    affine: AffineStatics,
    k2: np.ndarray,
    delta2: np.ndarray,
    k3: np.ndarray,
    delta3: np.ndarray,
    workers: int | None = None,
    torque_limit: float | None = None,
    vertices: list[AffineStatics] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Feasible grasps and overall torque for every spring set of a grid at one ratio.

    Args:
        affine: the grasps' statics at this ratio.
        k2: ``(n_K2,)`` grid values of K2.
        delta2: ``(n_d2,)`` grid values of delta2 [rad].
        k3: ``(n_K3,)`` grid values of K3.
        delta3: ``(n_d3,)`` grid values of delta3 [rad].
        workers: threads (default: one per usable CPU); the result does not depend on it.
        torque_limit: a grasp is feasible only if every |actuation torque| <= this; None
            for no limit.
        vertices: the same grasps' statics under each vertex of a load box; a grasp counts
            only if it is feasible under ``affine``'s load and every one of these (the overall
            torque is ``affine``'s).

    Returns:
        ``counts (n_K2, n_d2, n_K3, n_d3)`` int64, the number of feasible grasps, and
        ``torques`` of the same shape, the sum over the feasible grasps of sum |actuation|.
    """
    coefficients = np.ascontiguousarray(affine.coefficients, dtype=float)
    k2g, kd2, k3g, kd3 = spring_pairs(k2, delta2, k3, delta3)
    valid = np.ascontiguousarray(affine.valid)
    grasps = len(coefficients)
    chunks = min(CHUNKS, max(1, grasps))
    counts = np.zeros((chunks, len(k2g), len(k3g)), dtype=np.int64)
    torques = np.zeros((chunks, len(k2g), len(k3g)))
    layout = (affine.cable_count, affine.actuator_count, affine.finger_count)
    limit = uniform_torque_limit(torque_limit, "the design kernel")
    limit = np.inf if limit is None else limit

    box = None
    if vertices:
        box = np.ascontiguousarray(
            np.stack([v.coefficients[:, :, 0] for v in vertices], axis=1), dtype=float
        )
        for other in vertices:
            valid = valid & other.valid

    def run(chunk: int) -> None:
        start, stop = chunk * grasps // chunks, (chunk + 1) * grasps // chunks
        common = (coefficients, k2g, kd2, k3g, kd3, valid, start, stop)
        if box is not None:
            _chunk_box(
                coefficients, box, *common[1:], *layout, limit, counts[chunk], torques[chunk]
            )
        elif affine.finger_count == affine.cable_count == FUSED_FINGERS:
            _chunk_three(*common, *layout[:2], limit, counts[chunk], torques[chunk])
        else:
            _chunk_generic(*common, *layout, limit, counts[chunk], torques[chunk])

    run_chunks(run, chunks, workers)
    return summed(counts, torques, (len(k2), len(delta2), len(k3), len(delta3)))


def spring_pairs(
    k2: np.ndarray, delta2: np.ndarray, k3: np.ndarray, delta3: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The grid's pairs: ``K_a``, ``K_a delta_a`` (i, K_a outer) and ``K_b``, ``K_b delta_b``."""
    k2g, d2g = (a.reshape(-1).astype(float) for a in np.meshgrid(k2, delta2, indexing="ij"))
    k3g, d3g = (a.reshape(-1).astype(float) for a in np.meshgrid(k3, delta3, indexing="ij"))
    return k2g, k2g * d2g, k3g, k3g * d3g


def run_chunks(run, chunks: int, workers: int | None) -> None:
    """``run(chunk)`` for every chunk, on threads (default: one per usable CPU)."""
    workers = worker_count() if workers is None else max(1, int(workers))
    if workers == 1 or chunks == 1:
        for chunk in range(chunks):
            run(chunk)
    else:
        with ThreadPoolExecutor(min(workers, chunks)) as pool:
            list(pool.map(run, range(chunks)))


def summed(
    counts: np.ndarray, torques: np.ndarray, shape: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """The chunks' counts and torques summed in a fixed order, reshaped to the grid."""
    total_torque = torques[0].copy()
    for chunk in range(1, len(torques)):  # a fixed order of summation
        total_torque += torques[chunk]
    return counts.sum(axis=0).reshape(shape), total_torque.reshape(shape)
