"""A batched barrier method for many small second-order cone programs of one shape.

Each of B problems: minimise the last variable ``z[-1]`` subject to ``L z + l > 0``
(componentwise) and ``w_k = M_k z + h_k`` inside the second-order cone
``w_k0 > |w_k[1:]|`` for k = 1..K. Every problem follows the central path of
``t z[-1] - sum log(L z + l) - sum log(w_k0^2 - |w_k[1:]|^2)`` by damped Newton steps (the
barrier is self-concordant: a step ``1 / (1 + lambda)`` never leaves the domain and always
decreases it; a line search takes longer steps where they decrease it more), t growing by
:data:`GROWTH` at each centre. Every iterate is strictly
feasible; on the central path the objective is within ``nu / t`` of the optimum
(``nu = r + 2 K``). The loop over problems is compiled and runs on threads: a problem of the
sizes met here takes about 40 Newton steps of about two microseconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

RUNNING, CONVERGED, BELOW, ABOVE, STALLED = 0, 1, 2, 3, 4
CENTERED = 1e-7  # Newton decrement^2 / 2 at which a point counts as centred
# t grows by this factor from one centre to the next. Phase II Newton steps per grasp of the
# 181^2 orientation slice with the other choices here (full actuation; soft fingers, gamma 0.05):
# 16: 45, 46; 32: 40, 42; 64: 37, 39 (benchmarks/statics_speed.py prints the times).
GROWTH = 64.0
# Away from the centre a Newton step is the longest of 1, 1/2, 1/4, ... that lowers the barrier
# by ARMIJO x step x lambda^2 (a backtracking line search), but never shorter than the
# damped step 1 / (1 + lambda), whose decrease the theory guarantees: on the grasp problems
# met here, 64 instead of 166 Newton steps (full actuation) and 48 instead of 86 (soft
# fingers) to the same optimum, before the other choices here.
ARMIJO = 0.1


@dataclass(frozen=True)
class ConeProgram:
    """B problems of the same shape.

    Attributes:
        linear: ``(B, r, p)`` L; linear_offset ``(B, r)`` l.
        cones: ``(B, K, q, p)`` M; cone_offset ``(B, K, q)`` h.
    """

    linear: np.ndarray
    linear_offset: np.ndarray
    cones: np.ndarray
    cone_offset: np.ndarray

    def take(self, rows: np.ndarray) -> ConeProgram:
        """The problems ``rows``."""
        return ConeProgram(
            self.linear[rows], self.linear_offset[rows], self.cones[rows], self.cone_offset[rows]
        )

    @property
    def parameter(self) -> int:
        """The barrier parameter nu = r + 2 K."""
        return self.linear.shape[1] + 2 * self.cones.shape[1]


@numba.njit(cache=True, nogil=True)
def _along(L, M, direction, linear_rate, cone_rate):  # noqa: D103  L d and M_k d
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
def _change(step, t, last, slack, linear_rate, cone_w, cone_rate, gaps):  # noqa: D103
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
def _inside(L, l, M, h, z):  # noqa: D103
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
def _derivatives(L, l, M, h, z, t, grad, hess, cone_w, reflected, direction, slack, gaps):  # noqa: D103
    # gradient and lower-triangle Hessian of t z[-1] + barrier at z; slacks and cone gaps kept
    r, p = L.shape
    grad[:] = 0.0
    hess[:, :] = 0.0
    for i in range(r):
        s = l[i]
        for j in range(p):
            s += L[i, j] * z[j]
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


@numba.njit(cache=True, nogil=True)
def _factor(hess):  # noqa: D103  Cholesky in place, lightly regularised; False if not positive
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
def _solve_factored(factor, rhs, out):  # noqa: D103  L L^T out = rhs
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
def _newton(L, l, M, h, z, t, grad, hess, cone_w, reflected, direction, slack, gaps):  # noqa: D103
    # the Newton step in direction, its decrement lambda^2 returned (-1: Hessian not positive)
    _derivatives(L, l, M, h, z, t, grad, hess, cone_w, reflected, direction, slack, gaps)
    if not _factor(hess):
        return -1.0
    for j in range(len(grad)):
        grad[j] = -grad[j]
    _solve_factored(hess, grad, direction)
    decrement = 0.0
    for j in range(len(grad)):
        decrement += grad[j] * direction[j]
    return decrement


@numba.njit(cache=True, nogil=True)
def _first_weight(L, l, M, h, z, grad, hess, cone_w, reflected, direction, slack, gaps, unit):
    # the t at which z is nearest to centred, argmin_t |t c + g|_(H^-1) = -c.H^-1 g / c.H^-1 c
    # with c = e_last (Boyd and Vandenberghe, sec. 11.3.1); 0 if that is not positive
    p = len(z)
    _derivatives(L, l, M, h, z, 0.0, grad, hess, cone_w, reflected, direction, slack, gaps)
    if not _factor(hess):
        return 0.0
    _solve_factored(hess, grad, direction)  # H^-1 g
    unit[:] = 0.0
    unit[p - 1] = 1.0
    _solve_factored(hess, unit.copy(), unit)  # H^-1 c
    weight = -direction[p - 1] / unit[p - 1]
    return weight if weight > 0.0 else 0.0


@numba.njit(cache=True, nogil=True)
def _minimise_one(  # noqa: D103
    L,
    l,
    M,
    h,
    z,
    nu,
    relative_gap,
    stop,
    stop_below,
    certify,
    certify_above,
    max_steps,
    taken,
    centred,
):
    p = L.shape[1]
    grad = np.empty(p)
    hess = np.empty((p, p))
    direction = np.empty(p)
    trial = np.empty(p)
    cone_w = np.empty((M.shape[0], M.shape[1]))
    reflected = np.empty(M.shape[1])
    slack = np.empty(L.shape[0])
    gaps = np.empty(M.shape[0])
    linear_rate = np.empty(L.shape[0])
    cone_rate = np.empty((M.shape[0], M.shape[1]))
    t = 0.0
    if centred:
        t = _first_weight(
            L, l, M, h, z, grad, hess, cone_w, reflected, direction, slack, gaps, trial
        )
    if not t > 0.0:
        t = nu / max(1.0, abs(z[p - 1]))
    for step_count in range(max_steps):
        taken[0] = step_count + 1
        decrement = _newton(L, l, M, h, z, t, grad, hess, cone_w, reflected, direction, slack, gaps)
        if decrement < 0.0:
            return STALLED
        if decrement / 2.0 <= CENTERED:
            if certify and z[p - 1] - nu / t > certify_above:
                return ABOVE
            if nu / t <= relative_gap * max(1.0, abs(z[p - 1])):
                return CONVERGED
            t *= GROWTH
            continue
        size = np.sqrt(decrement)
        step = 1.0
        if size > 0.25:
            damped = 1.0 / (1.0 + size)
            _along(L, M, direction, linear_rate, cone_rate)
            last = direction[p - 1]
            while step > damped:
                change = _change(step, t, last, slack, linear_rate, cone_w, cone_rate, gaps)
                if change <= -ARMIJO * step * decrement:
                    break
                step *= 0.5
            step = max(step, damped)
        for _ in range(40):  # rounding may put a step a hair outside: halve it
            for j in range(p):
                trial[j] = z[j] + step * direction[j]
            if _inside(L, l, M, h, trial):
                z[:] = trial
                break
            step *= 0.5
        if stop and z[p - 1] < stop_below:
            return BELOW
    return STALLED


@numba.njit(cache=True, nogil=True, parallel=True)
def _minimise_all(  # noqa: D103
    L,
    l,
    M,
    h,
    z,
    status,
    nu,
    relative_gap,
    stop,
    stop_below,
    certify,
    certify_above,
    steps,
    taken,
    centred,
):
    for b in numba.prange(len(z)):
        status[b] = _minimise_one(
            L[b],
            l[b],
            M[b],
            h[b],
            z[b],
            nu,
            relative_gap,
            stop,
            stop_below,
            certify,
            certify_above,
            steps,
            taken[b : b + 1],
            centred,
        )


def minimise(
    program: ConeProgram,
    start: np.ndarray,
    relative_gap: float = 1e-9,
    stop_below: float | None = None,
    certify_above: float | None = None,
    max_steps: int = 400,
    steps_taken: np.ndarray | None = None,
    centred_start: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Minimise ``z[-1]`` of every problem from strictly feasible starts.

    Args:
        program: the problems.
        start: ``(B, p)`` strictly feasible points.
        relative_gap: stop when ``nu / t <= relative_gap * max(1, |z[-1]|)``.
        stop_below: stop a problem as soon as its ``z[-1]`` falls below this (a phase I
            that has found a strictly feasible point).
        certify_above: stop a problem once a centred point proves its optimum above this
            (``z[-1] - nu / t > certify_above``).
        max_steps: Newton steps per problem at most.
        steps_taken: ``(B,)`` integers, if given: filled with the Newton steps each problem took.
        centred_start: start t where the start is nearest to centred (an optimisation from a
            good point); otherwise at ``nu / max(1, |z[-1]|)``, whose long first steps suit a
            phase I that only wants some strictly feasible point.

    Returns:
        ``z (B, p)`` and a status per problem: ``CONVERGED``, ``BELOW``, ``ABOVE`` or
        ``STALLED`` (no decision within ``max_steps``).
    """
    z = np.array(start, dtype=float)
    status = np.zeros(len(z), dtype=np.int8)
    taken = np.zeros(len(z), dtype=np.int64)
    if not len(z):
        return z, status
    _minimise_all(
        np.ascontiguousarray(program.linear, dtype=float),
        np.ascontiguousarray(program.linear_offset, dtype=float),
        np.ascontiguousarray(program.cones, dtype=float),
        np.ascontiguousarray(program.cone_offset, dtype=float),
        z,
        status,
        float(program.parameter),
        float(relative_gap),
        stop_below is not None,
        0.0 if stop_below is None else float(stop_below),
        certify_above is not None,
        0.0 if certify_above is None else float(certify_above),
        int(max_steps),
        taken,
        bool(centred_start),
    )
    if steps_taken is not None:
        steps_taken[:] = taken
    return z, status


@numba.njit(cache=True, nogil=True, parallel=True)
def _entries(L, l, M, h, inner, outer, alpha, smallest, iterations):  # noqa: D103
    for b in numba.prange(len(inner)):
        point = np.empty(inner.shape[1])
        low, high = smallest, 1.0
        for step in range(iterations + 1):
            middle = smallest if step == 0 else np.sqrt(low * high)  # bisect log(alpha)
            for j in range(len(point)):
                point[j] = outer[b, j] + middle * (inner[b, j] - outer[b, j])
            if _inside(L[b], l[b], M[b], h[b], point):
                high = middle
                if step == 0:
                    break
            else:
                low = middle
        alpha[b] = high


def entry(
    program: ConeProgram,
    inner: np.ndarray,
    outer: np.ndarray,
    smallest: float = 1e-12,
    iterations: int = 12,
) -> np.ndarray:
    """``(B,)`` about where the segment from ``outer`` to a strictly feasible ``inner`` enters.

    The feasible part of the segment ``outer + alpha (inner - outer)`` is an interval that
    ends at ``alpha = 1`` (the feasible set is convex). Its start, or ``smallest`` if that is
    already inside, is bracketed by bisecting ``log alpha``: after ``iterations`` halvings the
    bracket is a factor ``smallest^(-2^-iterations)`` wide (1.007 by default); its upper end
    is returned, so the point is inside.
    """
    alpha = np.ones(len(inner))
    if len(inner):
        _entries(
            np.ascontiguousarray(program.linear, dtype=float),
            np.ascontiguousarray(program.linear_offset, dtype=float),
            np.ascontiguousarray(program.cones, dtype=float),
            np.ascontiguousarray(program.cone_offset, dtype=float),
            np.ascontiguousarray(inner, dtype=float),
            np.ascontiguousarray(outer, dtype=float),
            alpha,
            float(smallest),
            int(iterations),
        )
    return alpha
