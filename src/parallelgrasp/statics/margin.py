"""The disturbance margin: the largest ball of loads around the nominal one that a grasp holds.

For a square problem (eq. 6) every feasibility quantity is affine in the load ``w = w0 + D d``
(``d`` a force, or a moment, offset in the load's reading): the cable efforts
``e_i(d) = e_i + E_i d``, the actuation torques, and per contact the scaled cone point
``u(d) = u0 + U d = (mu f_n, f_t1, f_t2)``. The loads held form the convex set
``S = {d : e(d) > 0, |torques(d)| <= T, u_k(d) in K}`` (``K`` the standard second-order
cone), an intersection of one convex set per constraint, so the radius of the largest ball
about ``d = 0`` inside ``S`` is the smallest of the constraints' own radii:

- a cable or a torque limit: the distance to a plane, ``e_i / |E_i|``, ``(T - |t_i|) / |g_i|``;
- a friction cone: ``K`` is the intersection of the half-spaces ``c . u >= 0`` over its
  extreme rays ``c(phi) = (1, cos phi, sin phi)``, so the radius is
  ``min_phi (c . u0) / |U^T c|``, a ratio of trigonometric polynomials whose stationary
  points are the unit-circle roots of a polynomial of degree 6 (found as the eigenvalues of
  its companion matrix, with a scan of :data:`SCAN_ANGLES` angles as a safeguard).

The result is exact up to rounding (tests hold it to bisection over loads on the ball's
surface to :data:`TOLERANCE`). It is 0 where the nominal grasp is infeasible.

The project's index joining the Jacobian with the cone condition (:attr:`DisturbanceMargin.
cone_jacobian`) replaces each cone radius by the closed-form lower bound
``dist(u0, boundary of K) / |U|_2 = (u0_0 - |u0_1:|) / (sqrt 2 |U|_2)``: the distance of the
contact force to its cone divided by the largest gain from the load to that force (``U`` is
the chain of Jacobians ``frames J_k^-T T J_a^-T``). It never exceeds the force margin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .margin_conic import RADIUS_CAP, ray_margin
from .margin_conic import TOLERANCE as CONIC_TOLERANCE
from .result import StaticsResult
from .robust import load_directions
from .square import square_solution

MARGIN_PARTS = {"force": (0, 1, 2), "moment": (3, 4, 5)}
SCAN_ANGLES = 24
TOLERANCE = 1e-9  # relative; what the tests hold the margin to against bisection


@dataclass(frozen=True)
class DisturbanceMargin:
    """Disturbance margins of N grasps, in the load's reading.

    The ``(N,)`` arrays hold one value per grasp; the force and moment offsets are in palm
    axes, the moment about the load's ``point``.

    Attributes:
        force: ``(N,)`` radius [force] of the largest ball of force offsets the grasp holds.
        moment: ``(N,)`` the same for moment offsets [force x length].
        cone_jacobian: ``(N,)`` the proposed index, a closed-form lower bound of ``force``.
        method: how it was computed (``"square, exact"`` or ``"conic rays, ..."``).
        tolerance: relative tolerance of ``force`` and ``moment``: the true margin lies in
            ``[force, force_upper]`` with ``force_upper - force <= tolerance force_upper``.
        force_upper, moment_upper: ``(N,)`` upper bounds (equal to the margins when exact).
    """

    force: np.ndarray
    moment: np.ndarray
    cone_jacobian: np.ndarray
    method: str
    tolerance: float = TOLERANCE
    force_upper: np.ndarray | None = None
    moment_upper: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name, exact in (("force_upper", self.force), ("moment_upper", self.moment)):
            if getattr(self, name) is None:
                object.__setattr__(self, name, exact)

    def converged(self, part: str) -> np.ndarray:
        """``(N,)`` the bounds of ``part`` (``"force"`` or ``"moment"``) met their tolerance.

        True where ``upper - lower <= tolerance * upper`` (always for an exact margin); where
        False the true margin is only known to lie in ``[lower, upper]``.
        """
        if part not in MARGIN_PARTS:
            raise ValueError(f"part: expected 'force' or 'moment', got {part!r}")
        lower, upper = getattr(self, part), getattr(self, f"{part}_upper")
        with np.errstate(invalid="ignore"):
            return np.isfinite(upper) & (upper - lower <= self.tolerance * upper)

    def rows(self, rows: np.ndarray) -> DisturbanceMargin:
        """The margins of some grasps."""
        return DisturbanceMargin(
            self.force[rows],
            self.moment[rows],
            self.cone_jacobian[rows],
            self.method,
            self.tolerance,
            self.force_upper[rows],
            self.moment_upper[rows],
        )


def _plane_radii(offset: np.ndarray, gradient: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance ``(...)`` from 0 to the plane ``offset + gradient . d = 0``, and its direction.

    The direction ``(..., k)`` is the unit d toward the plane; inf and 0 for a zero gradient.
    """
    norm = np.linalg.norm(gradient, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = np.where(norm > 0, np.maximum(offset, 0.0) / norm, np.inf)
        direction = np.where(norm[..., None] > 0, -gradient / norm[..., None], 0.0)
    return radius, direction


def _fourier_cone(u0: np.ndarray, matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fourier coefficients (index j + d for e^{i j phi}) of ``c . u0`` and ``|U^T c|^2``."""
    a0, a1, a2 = u0[:, 0], u0[:, 1], u0[:, 2]
    numerator = np.stack([(a1 + 1j * a2) / 2, a0 + 0j, (a1 - 1j * a2) / 2], axis=1)
    m = matrix @ matrix.transpose(0, 2, 1)  # c^T (U U^T) c
    c1, s1 = 2 * m[:, 0, 1], 2 * m[:, 0, 2]
    c2, s2 = (m[:, 1, 1] - m[:, 2, 2]) / 2, m[:, 1, 2]
    constant = m[:, 0, 0] + (m[:, 1, 1] + m[:, 2, 2]) / 2
    square = np.stack(
        [(c2 + 1j * s2) / 2, (c1 + 1j * s1) / 2, constant + 0j, (c1 - 1j * s1) / 2,
         (c2 - 1j * s2) / 2],
        axis=1,
    )  # fmt: skip
    return numerator, square


def _stationary_angles(numerator: np.ndarray, square: np.ndarray) -> np.ndarray:
    """``(B, 6)`` angles where ``2 N' Q - N Q' = 0`` (roots of a degree-6 polynomial)."""
    batch = len(numerator)
    derivative_n = numerator * 1j * np.arange(-1, 2)
    derivative_q = square * 1j * np.arange(-2, 3)
    h = np.zeros((batch, 7), dtype=complex)
    for a in range(3):  # products of trigonometric polynomials: convolutions
        h[:, a : a + 5] += 2 * derivative_n[:, a : a + 1] * square
        h[:, a : a + 5] -= numerator[:, a : a + 1] * derivative_q
    scale = np.abs(h).max(axis=1)
    lead = h[:, 6]
    tiny = np.abs(lead) <= 1e-14 * scale
    lead = np.where(tiny, 1e-14 * np.where(scale > 0, scale, 1.0), lead)
    companion = np.zeros((batch, 6, 6), dtype=complex)
    companion[:, np.arange(1, 6), np.arange(5)] = 1.0
    companion[:, :, 5] = -h[:, :6] / lead[:, None]
    unity = np.diag(np.ones(5, dtype=complex), -1)
    unity[0, 5] = 1.0  # z^6 = 1: any six angles do where the polynomial vanishes
    companion[scale == 0] = unity
    with np.errstate(all="ignore"):
        roots = np.linalg.eigvals(np.nan_to_num(companion))
    return np.nan_to_num(np.angle(roots))


def cone_radii(u0: np.ndarray, matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(...)`` radius of the largest ball of ``d`` with ``u0 + U d`` in the cone K.

    Args:
        u0: ``(..., 3)`` cone points ``(mu f_n, f_t1, f_t2)``.
        matrix: ``(..., 3, k)`` U, their response to the load offset d.

    Returns:
        ``min_phi (c . u0) / |U^T c|`` over ``c = (1, cos phi, sin phi)`` (0 outside K) and
        ``(..., k)`` the unit offset toward the nearest load the cone does not hold.
    """
    shape = u0.shape[:-1]
    u0 = u0.reshape(-1, 3)
    matrix = matrix.reshape(-1, 3, matrix.shape[-1])
    numerator, square = _fourier_cone(u0, matrix)
    scan = np.linspace(-np.pi, np.pi, SCAN_ANGLES, endpoint=False)
    angles = np.concatenate(
        [_stationary_angles(numerator, square), np.broadcast_to(scan, (len(u0), SCAN_ANGLES))],
        axis=1,
    )
    rays = np.stack([np.ones_like(angles), np.cos(angles), np.sin(angles)], axis=2)
    support = (rays @ u0[:, :, None])[..., 0]  # matmul: several times einsum's speed here
    ratio, directions = _plane_radii(support, rays @ matrix)
    best = ratio.argmin(axis=1)
    rows = np.arange(len(u0))
    inside = u0[:, 0] > np.linalg.norm(u0[:, 1:], axis=1)
    radius = np.where(inside, ratio[rows, best], 0.0)
    return radius.reshape(shape), directions[rows, best].reshape(*shape, matrix.shape[-1])


def _linear_radii(nominal: StaticsResult, efforts, responses):
    """Radii ``(N, r)`` and directions ``(N, r, k)`` of the cables and the torque limit."""
    actuation = nominal.problem.actuation
    pulls = np.flatnonzero(actuation.pull_only)
    radii, directions = _plane_radii(efforts[:, pulls], responses[:, pulls])
    limit = nominal.torque_limit
    if limit is not None:  # the nearer of T - t and T + t, t the actuation torque
        torque = efforts * actuation.first_reduction
        gain = responses * actuation.first_reduction[:, None]
        toward = -np.sign(torque)[..., None] * gain
        more, where = _plane_radii(limit - np.abs(torque), toward)
        radii = np.concatenate([radii, more], axis=1)
        directions = np.concatenate([directions, where], axis=1)
    return radii, directions


def _nearest(radii: list[np.ndarray], directions: list[np.ndarray]):
    """The smallest radius ``(N,)`` over constraints and its direction ``(N, k)``."""
    radius = np.concatenate(radii, axis=1)
    direction = np.concatenate(directions, axis=1)
    best = radius.argmin(axis=1)
    rows = np.arange(len(radius))
    return radius[rows, best], direction[rows, best]


def margin_directions(nominal: StaticsResult) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per part the radius ``(N,)`` and the unit offset ``(N, 3)`` toward the nearest load lost.

    Keys ``"force"``, ``"moment"`` and ``"cone_jacobian"`` (the lower bound, with the force
    part's direction); square problems only. Only the feasible grasps are solved (the others
    get radius 0 and a zero direction).
    """
    rows = np.flatnonzero(nominal.feasible)
    batch = len(nominal.feasible)
    out = {}
    for name, (radius, direction) in _feasible_directions(nominal.rows(rows)).items():
        out[name] = (np.zeros(batch), np.zeros((batch, 3)))
        out[name][0][rows], out[name][1][rows] = radius, direction
    return out


def _feasible_directions(nominal: StaticsResult) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """:func:`margin_directions` of feasible grasps."""
    problem = nominal.problem
    solution = square_solution(problem, load_directions(problem, np.arange(6)))
    soc = problem.cone()[0]
    u0 = solution.wrenches @ soc.T
    out = {}
    for part, axes in MARGIN_PARTS.items():
        columns = list(axes)
        responses = solution.efforts_per_load[..., columns]
        linear = _linear_radii(nominal, solution.efforts, responses)
        gains = np.einsum("pq,nkqc->nkpc", soc, solution.wrenches_per_load[..., columns])
        cones = cone_radii(u0, gains)
        radius, direction = _nearest([linear[0], cones[0]], [linear[1], cones[1]])
        out[part] = (np.where(nominal.feasible, radius, 0.0), direction)
        if part == "force":
            distance = (u0[..., 0] - np.linalg.norm(u0[..., 1:], axis=2)) / np.sqrt(2.0)
            norm = np.linalg.norm(gains, ord=2, axis=(2, 3))
            with np.errstate(divide="ignore", invalid="ignore"):
                bound = np.where(norm > 0, np.maximum(distance, 0.0) / norm, np.inf)
            lower = np.minimum(linear[0].min(axis=1, initial=np.inf), bound.min(axis=1))
            out["cone_jacobian"] = (np.where(nominal.feasible, lower, 0.0), direction)
    return out


def disturbance_margin(nominal: StaticsResult) -> DisturbanceMargin:
    """Force and moment disturbance margins of the grasps solved in ``nominal``.

    Exact (up to rounding) where the square solver solved them (the paper's hand, point
    contacts, cable actuation); every other problem (full actuation, soft contacts, other
    finger counts) by rays through the convex set of loads held, to
    :data:`.margin_conic.TOLERANCE` (:mod:`.margin_conic`), with upper bounds. The
    cone-Jacobian index is NaN there (it needs the square problem).
    """
    if nominal.solver != "square" or nominal.problem.cone()[1].size:  # linear cone rows too
        bounds = {
            part: ray_margin(nominal.problem, nominal.feasible, axes)
            for part, axes in MARGIN_PARTS.items()
        }
        return DisturbanceMargin(
            bounds["force"][0],
            bounds["moment"][0],
            np.full(len(nominal.feasible), np.nan),
            f"conic rays, relative tolerance {CONIC_TOLERANCE:g} (capped at {RADIUS_CAP:g} "
            "times the largest load or spring torque)",
            CONIC_TOLERANCE,
            bounds["force"][1],
            bounds["moment"][1],
        )
    parts = margin_directions(nominal)
    return DisturbanceMargin(
        parts["force"][0], parts["moment"][0], parts["cone_jacobian"][0], "square, exact"
    )
