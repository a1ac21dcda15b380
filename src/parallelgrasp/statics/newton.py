"""Newton steps on the log barrier of one small second-order cone program (compiled).

The pieces of :mod:`.barrier`'s method for one problem ``min t z[-1] + barrier(z)``, where the
barrier is ``-sum log(L z + l) - sum log(w_k0^2 - |w_k[1:]|^2)`` with ``w_k = M_k z + h_k``:
its gradient and Hessian, their Cholesky solve, the change of the barrier along a direction
(the line search's price) and the domain test. Arrays are one problem's; the caller owns the
scratch arrays they fill.
"""

from __future__ import annotations

import numba
import numpy as np

OUTSIDE, NOT_POSITIVE = -2.0, -1.0  # what newton_step returns instead of a decrement


@numba.njit(cache=True, nogil=True)
def along(L, M, direction, linear_rate, cone_rate):  # noqa: D103  L d and M_k d
    for i in range(L.shape[0]):
        total = 0.0
        for j in range(L.shape[1]):
            total += L[i, j] * direction[j]
        linear_rate[i] = total
    for c in range(M.shape[0]):
        for a in range(M.shape[1]):
            total = 0.0
            for j in range(M.shape[2]):
                total += M[c, a, j] * direction[j]
            cone_rate[c, a] = total


@numba.njit(cache=True, nogil=True)
def change(step, t, last, slack, linear_rate, cone_w, cone_rate, gaps):  # noqa: D103
    # barrier(z + step d) - barrier(z), inf outside the domain: the logs of the ratios of new
    # to old slacks summed as the log of their product (one log, not one a constraint)
    product = 1.0
    for i in range(len(slack)):
        ratio = 1.0 + step * linear_rate[i] / slack[i]
        if not ratio > 0.0:
            return np.inf
        product *= ratio
    for c in range(len(gaps)):
        w0 = cone_w[c, 0] + step * cone_rate[c, 0]
        rest = 0.0
        for a in range(1, cone_w.shape[1]):
            w = cone_w[c, a] + step * cone_rate[c, a]
            rest += w * w
        gap = w0 * w0 - rest
        if not (w0 > 0.0 and gap > 0.0):
            return np.inf
        product *= gap / gaps[c]
    return t * step * last - np.log(product)


@numba.njit(cache=True, nogil=True)
def inside(L, l, M, h, z):  # noqa: D103
    for i in range(L.shape[0]):
        s = l[i]
        for j in range(L.shape[1]):
            s += L[i, j] * z[j]
        if not s > 0.0:
            return False
    for c in range(M.shape[0]):
        w0 = h[c, 0]
        for j in range(M.shape[2]):
            w0 += M[c, 0, j] * z[j]
        rest = 0.0
        for a in range(1, M.shape[1]):
            w = h[c, a]
            for j in range(M.shape[2]):
                w += M[c, a, j] * z[j]
            rest += w * w
        if not (w0 > 0.0 and w0 * w0 - rest > 0.0):
            return False
    return True


@numba.njit(cache=True, nogil=True)
def derivatives(L, l, M, h, z, t, grad, hess, cone_w, reflected, direction, slack, gaps):  # noqa: D103
    # gradient and lower-triangle Hessian of t z[-1] + barrier at z; slacks and cone gaps kept;
    # False (and stops) where z is outside the domain
    r, p = L.shape
    grad[:] = 0.0
    hess[:, :] = 0.0
    for i in range(r):
        s = l[i]
        for j in range(p):
            s += L[i, j] * z[j]
        if not s > 0.0:
            return False
        slack[i] = s
        inv = 1.0 / s
        for j in range(p):
            a = L[i, j] * inv
            grad[j] -= a
            for k in range(j + 1):
                hess[j, k] += a * L[i, k] * inv
    q = M.shape[1]
    for c in range(M.shape[0]):
        gap = 0.0
        for a in range(q):
            value = h[c, a]
            for j in range(p):
                value += M[c, a, j] * z[j]
            cone_w[c, a] = value
            reflected[a] = value if a == 0 else -value
            gap += value * reflected[a]
        if not (cone_w[c, 0] > 0.0 and gap > 0.0):
            return False
        gaps[c] = gap
        for j in range(p):
            projected = 0.0
            for a in range(q):
                projected += M[c, a, j] * reflected[a]
            direction[j] = projected / gap  # M^T J w / D, kept for the outer product
            grad[j] -= 2.0 * direction[j]
        for j in range(p):
            for k in range(j + 1):
                signed = 0.0
                for a in range(q):
                    signed += M[c, a, j] * M[c, a, k] * (1.0 if a == 0 else -1.0)
                hess[j, k] += 4.0 * direction[j] * direction[k] - 2.0 * signed / gap
    grad[p - 1] += t
    return True


@numba.njit(cache=True, nogil=True)
def factor(hess):  # noqa: D103  Cholesky in place, lightly regularised; False if not positive
    p = hess.shape[0]
    largest = 0.0
    for j in range(p):
        largest = max(largest, abs(hess[j, j]))
    for j in range(p):
        hess[j, j] += 1e-13 * largest
        for k in range(j + 1):
            total = hess[j, k]
            for m in range(k):
                total -= hess[j, m] * hess[k, m]
            if j == k:
                if total <= 0.0:
                    return False
                hess[j, j] = np.sqrt(total)
            else:
                hess[j, k] = total / hess[k, k]
    return True


@numba.njit(cache=True, nogil=True)
def solve_factored(factor, rhs, out):  # noqa: D103  L L^T out = rhs
    p = factor.shape[0]
    for j in range(p):
        total = rhs[j]
        for m in range(j):
            total -= factor[j, m] * out[m]
        out[j] = total / factor[j, j]
    for j in range(p - 1, -1, -1):
        total = out[j]
        for m in range(j + 1, p):
            total -= factor[m, j] * out[m]
        out[j] = total / factor[j, j]


@numba.njit(cache=True, nogil=True)
def newton_step(L, l, M, h, z, t, grad, hess, cone_w, reflected, direction, slack, gaps):  # noqa: D103
    # the Newton step in direction, its decrement lambda^2 returned (OUTSIDE: z is outside the
    # domain; NOT_POSITIVE: the Hessian is not positive definite)
    if not derivatives(L, l, M, h, z, t, grad, hess, cone_w, reflected, direction, slack, gaps):
        return OUTSIDE
    if not factor(hess):
        return NOT_POSITIVE
    for j in range(len(grad)):
        grad[j] = -grad[j]
    solve_factored(hess, grad, direction)
    decrement = 0.0
    for j in range(len(grad)):
        decrement += grad[j] * direction[j]
    return decrement


@numba.njit(cache=True, nogil=True)
def first_weight(L, l, M, h, z, grad, hess, cone_w, reflected, direction, slack, gaps, unit):  # noqa: D103
    # the t at which z is nearest to centred, argmin_t |t c + g|_(H^-1) = -c.H^-1 g / c.H^-1 c
    # with c = e_last (Boyd and Vandenberghe, sec. 11.3.1); 0 if that is not positive
    p = len(z)
    inside = derivatives(L, l, M, h, z, 0.0, grad, hess, cone_w, reflected, direction, slack, gaps)
    if not (inside and factor(hess)):
        return 0.0
    solve_factored(hess, grad, direction)  # H^-1 g
    unit[:] = 0.0
    unit[p - 1] = 1.0
    solve_factored(hess, unit.copy(), unit)  # H^-1 c
    weight = -direction[p - 1] / unit[p - 1]
    return weight if weight > 0.0 else 0.0
