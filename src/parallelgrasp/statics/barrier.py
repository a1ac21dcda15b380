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
sizes met here takes about 30 Newton steps of about two microseconds. The steps themselves
(derivatives, Cholesky solve, the line search's price, the domain test) are in :mod:`.newton`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from . import newton

RUNNING, CONVERGED, BELOW, ABOVE, STALLED = 0, 1, 2, 3, 4
CENTERED = 1e-7  # Newton decrement^2 / 2 at which a point counts as centred
# t grows by this factor from one centre to the next. Phase II Newton steps per grasp of the
# 181^2 orientation slice with the other choices here (full actuation; soft fingers, gamma 0.05):
# 16: 45, 46; 32: 40, 42; 64: 37, 39; 128: 37, 38; 256: 35, 36 (benchmarks/statics_speed.py
# prints the times), with phase II's t started 0.1 % above the largest torque (30, 30 from
# 3 %: objectives.START_SLACK).
GROWTH = 256.0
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
def _step_length(decrement, t, direction, L, M, slack, cone_w, gaps, rates):  # noqa: D103
    # the Newton step's length: 1 near the centre; else the longest of 1, 1/2, ... with an
    # Armijo decrease, never shorter than the damped step 1 / (1 + lambda)
    size = np.sqrt(decrement)
    if size <= 0.25:
        return 1.0
    linear_rate, cone_rate = rates
    damped = 1.0 / (1.0 + size)
    newton.along(L, M, direction, linear_rate, cone_rate)
    last = direction[len(direction) - 1]
    step = 1.0
    while step > damped:
        change = newton.change(step, t, last, slack, linear_rate, cone_w, cone_rate, gaps)
        if change <= -ARMIJO * step * decrement:
            break
        step *= 0.5
    return max(step, damped)


@numba.njit(cache=True, nogil=True)
def _minimise_one(L, l, M, h, z, options, taken):  # noqa: D103
    nu, relative_gap, stop_below, certify_above, max_steps, centred = options
    p = L.shape[1]
    grad, direction, trial, heading = np.empty(p), np.empty(p), np.empty(p), np.empty(p)
    hess = np.empty((p, p))
    cone_w, reflected = np.empty((M.shape[0], M.shape[1])), np.empty(M.shape[1])
    slack, gaps = np.empty(L.shape[0]), np.empty(M.shape[0])
    rates = (np.empty(L.shape[0]), np.empty((M.shape[0], M.shape[1])))
    t = 0.0
    if centred:
        t = newton.first_weight(
            L, l, M, h, z, grad, hess, cone_w, reflected, direction, slack, gaps, trial
        )
    if not t > 0.0:
        t = nu / max(1.0, abs(z[p - 1]))
    decrement = newton.newton_step(
        L, l, M, h, z, t, grad, hess, cone_w, reflected, direction, slack, gaps
    )
    for step_count in range(max_steps):
        taken[0] = step_count + 1
        if decrement < 0.0:  # outside (no step kept the point inside), or not positive
            return STALLED
        if decrement / 2.0 <= CENTERED:
            if z[p - 1] - nu / t > certify_above:
                return ABOVE
            if nu / t <= relative_gap * max(1.0, abs(z[p - 1])):
                return CONVERGED
            t *= GROWTH
            decrement = newton.newton_step(
                L, l, M, h, z, t, grad, hess, cone_w, reflected, direction, slack, gaps
            )
            continue
        step = _step_length(decrement, t, direction, L, M, slack, cone_w, gaps, rates)
        heading[:] = direction
        for _ in range(40):  # rounding may put a step a hair outside: halve it
            for j in range(p):
                trial[j] = z[j] + step * heading[j]
            # the next step's derivatives, and the domain test
            decrement = newton.newton_step(
                L, l, M, h, trial, t, grad, hess, cone_w, reflected, direction, slack, gaps
            )
            if decrement != newton.OUTSIDE:
                z[:] = trial
                break
            step *= 0.5
        if z[p - 1] < stop_below:
            return BELOW
    return STALLED


@numba.njit(cache=True, nogil=True, parallel=True)
def _minimise_all(L, l, M, h, z, status, options, taken):  # noqa: D103
    for b in numba.prange(len(z)):
        status[b] = _minimise_one(L[b], l[b], M[b], h[b], z[b], options, taken[b : b + 1])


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
        (
            float(program.parameter),
            float(relative_gap),
            -np.inf if stop_below is None else float(stop_below),
            np.inf if certify_above is None else float(certify_above),
            int(max_steps),
            bool(centred_start),
        ),
        taken,
    )
    if steps_taken is not None:
        steps_taken[:] = taken
    return z, status


@numba.njit(cache=True, nogil=True)
def _room(inner, outer):  # noqa: D103
    # the largest beta with inner + beta (outer - inner) in the cone (inner strictly inside)
    a, b, c = 0.0, 0.0, 0.0
    for k in range(len(inner)):
        d = outer[k] - inner[k]
        sign = 1.0 if k == 0 else -1.0
        a += sign * d * d
        b += sign * inner[k] * d
        c += sign * inner[k] * inner[k]
    if a >= 0.0 and outer[0] >= inner[0]:
        return np.inf
    # the positive root of a beta^2 + 2 b beta + c, each form free of cancellation where used
    root = np.sqrt(max(b * b - a * c, 0.0))
    if b > 0.0 and a < 0.0:  # deeper into the cone first, then out through its far side
        return (b + root) / -a
    return c / (root - b) if root - b > 0.0 else np.inf


@numba.njit(cache=True, nogil=True, parallel=True)
def _entries(L, l, M, h, inner, outer, alpha, smallest):  # noqa: D103
    for b in numba.prange(len(inner)):
        room = np.inf  # how far from inner toward outer every constraint still holds
        for i in range(L.shape[1]):
            at_inner, at_outer = l[b, i], l[b, i]
            for j in range(L.shape[2]):
                at_inner += L[b, i, j] * inner[b, j]
                at_outer += L[b, i, j] * outer[b, j]
            if at_outer < at_inner:
                room = min(room, at_inner / (at_inner - at_outer))
        w_inner, w_outer = np.empty(M.shape[2]), np.empty(M.shape[2])
        for c in range(M.shape[1]):
            for a in range(M.shape[2]):
                w_inner[a], w_outer[a] = h[b, c, a], h[b, c, a]
                for j in range(M.shape[3]):
                    w_inner[a] += M[b, c, a, j] * inner[b, j]
                    w_outer[a] += M[b, c, a, j] * outer[b, j]
            room = min(room, _room(w_inner, w_outer))
        alpha[b] = min(1.0, max(smallest, 1.0 - room))


def entry(
    program: ConeProgram,
    inner: np.ndarray,
    outer: np.ndarray,
    smallest: float = 1e-12,
) -> np.ndarray:
    """``(B,)`` where the segment from ``outer`` to a strictly feasible ``inner`` enters.

    The feasible part of the segment ``outer + alpha (inner - outer)`` is an interval that
    ends at ``alpha = 1`` (the feasible set is convex). Its start, or ``smallest`` if that is
    larger, is where the first constraint, walking from ``inner`` toward ``outer``, reaches
    its boundary: a linear constraint's value is linear along the segment, a cone's
    ``w_0^2 - |w_1|^2`` quadratic. The point there lies on the boundary, to rounding; every
    larger alpha is strictly inside.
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
        )
    return alpha
