"""The equilibrium equations of N grasps as a particular solution plus a null space.

``A x = b`` with ``A (N, r, q)``, ``r <= q``: a compiled Householder QR of ``A^T`` per grasp
gives ``x = x0 + N y`` with ``N (N, q, q - r)`` orthonormal, and a bound on cond_2(A). LAPACK's
batched SVD costs about 70 us for a 15 x 18 matrix here; this loop about 11 us (one thread,
the full-actuation grasps of the orientation slice).
"""

from __future__ import annotations

import numba
import numpy as np

from .singular import regular_rows


@numba.njit(cache=True, nogil=True)
def _householder(m, vs):  # noqa: D103
    # QR of m (q, r) in place: R in its upper triangle, the reflectors' unit vectors in vs
    # (r, q); False if a column is zero
    q, r = m.shape
    dots = np.empty(r)
    for j in range(r):
        norm = 0.0
        for i in range(j, q):
            norm += m[i, j] * m[i, j]
        norm = np.sqrt(norm)
        if norm == 0.0:
            return False
        alpha = -norm if m[j, j] >= 0 else norm
        for i in range(j, q):
            vs[j, i] = m[i, j]
        vs[j, j] -= alpha
        vnorm = 0.0
        for i in range(j, q):
            vnorm += vs[j, i] * vs[j, i]
        vnorm = np.sqrt(vnorm)
        for i in range(j, q):
            vs[j, i] /= vnorm
        # the reflector on columns j.. at once: rows outer, columns inner (contiguous, and
        # the columns' sums independent of one another)
        dots[j:] = 0.0
        for i in range(j, q):
            v = vs[j, i]
            for c in range(j, r):
                dots[c] += v * m[i, c]
        for i in range(j, q):
            v = 2.0 * vs[j, i]
            for c in range(j, r):
                m[i, c] -= v * dots[c]
    return True


@numba.njit(cache=True, nogil=True)
def _solution_and_null(m, vs, b, x0, null):  # noqa: D103
    # with A^T = Q R: x0 = Q[:, :r] R^-T b and null = Q[:, r:]
    q, r = m.shape
    y = np.zeros(q)
    for i in range(r):  # R^T y = b (forward substitution)
        total = b[i]
        for k in range(i):
            total -= m[k, i] * y[k]
        y[i] = total / m[i, i]
    # Q = H_0 ... H_{r-1}: apply to [y | e_r .. e_{q-1}] from the last reflector to the first
    block = np.zeros((q, q - r + 1))
    block[:, 0] = y
    for c in range(q - r):
        block[r + c, c + 1] = 1.0
    width = q - r + 1
    dots = np.empty(width)
    for j in range(r - 1, -1, -1):
        dots[:] = 0.0
        for i in range(j, q):
            v = vs[j, i]
            for c in range(width):
                dots[c] += v * block[i, c]
        for i in range(j, q):
            v = 2.0 * vs[j, i]
            for c in range(width):
                block[i, c] -= v * dots[c]
    x0[:] = block[:, 0]
    null[:, :] = block[:, 1:]


@numba.njit(cache=True, nogil=True)
def _inverse_norm(m, r):  # noqa: D103  |R^-1|_F: R X = I by back substitution, row by row
    inverse = np.zeros((r, r))
    for i in range(r - 1, -1, -1):
        inverse[i, i] = 1.0
        for k in range(i + 1, r):
            factor = m[i, k]
            for c in range(k, r):  # row k of X is zero left of its diagonal
                inverse[i, c] -= factor * inverse[k, c]
        pivot = 1.0 / m[i, i]
        for c in range(i, r):
            inverse[i, c] *= pivot
    total = 0.0
    for i in range(r):
        for c in range(i, r):
            total += inverse[i, c] * inverse[i, c]
    return np.sqrt(total)


@numba.njit(cache=True, nogil=True)
def _reduce_one(a, b, x0, null):  # noqa: D103
    # a (r, q), b (r,); returns |R^-1|_F (inf if rank-deficient); fills x0 (q,), null (q, q-r)
    r, q = a.shape
    m = a.T.copy()  # (q, r)
    vs = np.zeros((r, q))
    if not _householder(m, vs):
        return np.inf
    scale = 0.0
    for j in range(r):
        scale = max(scale, abs(m[j, j]))
    for j in range(r):
        if abs(m[j, j]) <= 1e-300 + 1e-15 * scale:
            return np.inf
    _solution_and_null(m, vs, b, x0, null)
    return _inverse_norm(m, r)


@numba.njit(cache=True, nogil=True, parallel=True)
def _reduce(a, b, x0, null, inverse_norm):  # noqa: D103
    for g in numba.prange(a.shape[0]):
        inverse_norm[g] = _reduce_one(a[g], b[g], x0[g], null[g])


def reduce_equalities(
    matrix: np.ndarray, rhs: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Particular solutions, null spaces and a nonsingular mask of ``A x = b``.

    Args:
        matrix: ``(N, r, q)`` A with ``r <= q``; non-finite rows make the grasp singular.
        rhs: ``(N, r)`` b.

    Returns:
        ``x0 (N, q)`` with ``A x0 = b``, ``null (N, q, q - r)`` orthonormal with
        ``A null = 0``, and ``regular (N,)``: the grasp is not singular
        (:func:`.singular.regular_rows`; singular rows hold zeros).
    """
    batch, r, q = matrix.shape
    finite = np.all(np.isfinite(matrix), axis=(1, 2)) & np.all(np.isfinite(rhs), axis=1)
    if finite.all():  # no copies to blank out what is not finite
        a = np.ascontiguousarray(matrix, dtype=float)
        b = np.ascontiguousarray(rhs, dtype=float)
    else:
        a = np.ascontiguousarray(np.where(finite[:, None, None], matrix, 0.0))
        b = np.ascontiguousarray(np.where(finite[:, None], rhs, 0.0))
    x0 = np.zeros((batch, q))
    null = np.zeros((batch, q, q - r))
    inverse_norm = np.empty(batch)
    _reduce(a, b, x0, null, inverse_norm)
    # cond_2(A) <= |A|_F |A^+|_F = |A|_F |R^-1|_F; an SVD settles only the rows it does not
    with np.errstate(invalid="ignore", over="ignore"):
        bound = np.sqrt(np.einsum("nij,nij->n", a, a)) * inverse_norm  # |A|_F |R^-1|_F
    regular = regular_rows(a, bound, finite & np.isfinite(inverse_norm))
    x0[~regular] = 0.0
    null[~regular] = 0.0
    return x0, null, regular
