"""The disturbance margin of any grasp problem: rays through the convex set of loads held.

The loads a grasp holds, ``S = {d : exists x in C, A x = b(w0 + D d)}`` (``d`` a force, or a
moment, offset in the load's reading, ``C`` the cones, pulling cables and torque limits), are
the projection of a convex set: convex, and star-shaped about ``d = 0`` when the nominal grasp
is held. So the ball of radius r about 0 lies in S exactly when every ray from 0 stays in S up
to r: the margin is ``min_u rho(u)`` over unit directions u, with ``rho(u) = max {t : t u in S}``
one second-order cone program in ``(y, t)``: the family ``x = x0 + t X u + N y`` of the
equilibrium (:func:`.reduction.reduce_equalities` of the grasp problem's
:meth:`~.problem.GraspProblem.equality_system`, ``X`` the response to unit offsets) inside the
solver's own constraints (:mod:`.constraints`, with its search bounds). All rays of all
grasps are solved in one batch by the barrier method (:mod:`.barrier`).

Two bounds, refined until they meet:

- upper: ``min_i rho(u_i)`` over the directions solved (each is a load lost just beyond);
- lower: the directions are the vertices of spherical triangles that cover the sphere. For a
  triangle with ray points ``p_a, p_b, p_c`` (inside S), S contains the tetrahedron
  ``conv(0, p_a, p_b, p_c)``, which holds the part of the ball inside the triangle's cone up
  to the distance from 0 to the triangle ``conv(p_a, p_b, p_c)``. The smallest such distance
  is a radius held.

Starting from an icosahedron's 20 triangles subdivided once, every triangle whose plane is
nearer than the upper bound is split in four, until ``upper - lower <= TOLERANCE * upper``
(or :data:`MAX_LEVELS`). The reported margin is the lower bound (a ball certainly held).
"""

from __future__ import annotations

import numpy as np

from . import barrier
from .constraints import bounded_program, family_constraints, strictly_feasible
from .problem import GraspProblem
from .reduction import reduce_equalities
from .robust import load_directions

TOLERANCE = 1e-3  # relative gap (upper - lower) / upper at which the refinement stops
MAX_LEVELS = 40  # refinement rounds at most
SPLITS = 64  # per round and grasp, the triangles with the nearest planes split in four
PROBES = 2  # per round and grasp, rays toward the nearest points of the nearest planes
# Rays stop at this offset (in units of the problem's largest load or spring torque): a grasp
# that holds every load this far (a force-closure grasp with no torque limit) reports it.
RADIUS_CAP = 1e3
RAY_GAP = 1e-9  # the barrier's relative gap per ray (its default): far below TOLERANCE
# A ray whose barrier stalls (no decision in its step budget; seen on rays that run toward
# the cap, with no torque limit) is continued from its last point, which is inside, this
# many times; a ray still stalled gives a point inside (the lower bound) and no upper bound.
RAY_RETRIES = 3


def _icosphere() -> tuple[np.ndarray, np.ndarray]:
    """Unit directions ``(42, 3)`` and triangles ``(80, 3)``: an icosahedron split once."""
    g = (1 + 5**0.5) / 2
    vertices = [(-1, g, 0), (1, g, 0), (-1, -g, 0), (1, -g, 0), (0, -1, g), (0, 1, g),
                (0, -1, -g), (0, 1, -g), (g, 0, -1), (g, 0, 1), (-g, 0, -1),
                (-g, 0, 1)]  # fmt: skip
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]  # fmt: skip
    points = [np.array(v, dtype=float) / np.linalg.norm(v) for v in vertices]
    middles: dict[tuple[int, int], int] = {}

    def middle(a: int, b: int) -> int:
        key = (min(a, b), max(a, b))
        if key not in middles:
            m = points[a] + points[b]
            points.append(m / np.linalg.norm(m))
            middles[key] = len(points) - 1
        return middles[key]

    split = []
    for a, b, c in faces:
        ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
        split += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
    return np.array(points), np.array(split)


def _family(problem: GraspProblem, axes: tuple[int, ...]):
    """Scaled ``x0 (N, q)``, ``null (N, q, d)``, responses ``(N, q, 3)``, scales, regular."""
    matrix, rhs = problem.equality_system()
    scale = np.abs(rhs).max(axis=1)
    scale = np.where(scale > 0, scale, 1.0)
    x0, null, regular = reduce_equalities(matrix, rhs / scale[:, None])
    directions = load_directions(problem, np.array(axes))  # (N, 6, 3), palm frame
    responses = []
    for j in range(len(axes)):  # b = (-F_ext, c_tau): a unit offset moves -F_ext only
        unit = np.concatenate([-directions[:, :, j], np.zeros((problem.batch, len(rhs[0]) - 6))], 1)
        responses.append(reduce_equalities(matrix, unit)[0])
    return x0, null, np.stack(responses, axis=2), scale, regular


def _ray_program(problem, x0, columns, scale) -> barrier.ConeProgram:
    """The solver's constraints on ``x0 + columns z``, z's last entry -t >= -RADIUS_CAP."""
    program, cap = bounded_program(family_constraints(problem, x0, columns, scale), extra=1)
    program.linear[:, cap, -1] = 1.0
    program.linear_offset[:, cap] = RADIUS_CAP
    return program


def _strict_start(problem, x0, null, scale) -> tuple[np.ndarray, np.ndarray]:
    """``(N,)`` a strictly feasible member of the nominal family exists, and its y ``(N, d)``."""
    found, z, _ = strictly_feasible(family_constraints(problem, x0, null, scale))
    return found, z[:, :-1]


def _rays(problem, family, start, owners, directions) -> tuple[np.ndarray, np.ndarray]:
    """Ray lengths ``(R,)`` (points inside S) and upper bounds ``(R,)`` (inf if unproven).

    Args:
        problem: the grasps (rows G).
        family: ``x0 (G, q)``, ``null (G, q, d)``, responses ``(G, q, 3)``, scales ``(G,)``.
        start: ``(G, d)`` strictly feasible y of the nominal load.
        owners: ``(R,)`` the grasp row (into ``problem``) of each ray.
        directions: ``(R, 3)`` unit offsets.
    """
    x0, null, responses, scale = (part[owners] for part in family)
    along = -np.einsum("nqk,nk->nq", responses, directions)[..., None]
    columns = np.concatenate([null, along], axis=2)  # z = (y, -t), t in scaled units
    program = _ray_program(problem.rows(owners), x0, columns, scale)
    z0 = np.concatenate([start[owners], np.zeros((len(owners), 1))], axis=1)
    z, status = barrier.minimise(program, z0, relative_gap=RAY_GAP)
    for _ in range(RAY_RETRIES):  # a stalled ray's point is inside: go on from it
        stalled = np.flatnonzero(status == barrier.STALLED)
        if not stalled.size:
            break
        z[stalled], status[stalled] = barrier.minimise(
            program.take(stalled), z[stalled], relative_gap=RAY_GAP, centred_start=True
        )
    length = -z[:, -1]
    gap = RAY_GAP * np.maximum(1.0, np.abs(length))
    upper = np.where(status == barrier.CONVERGED, length + gap, np.inf)
    return length * scale, upper * scale


def _planes(points: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance ``(T,)`` from 0 to each triangle of ray points ``(P, 3)``, and its direction.

    Every ray from 0 inside a triangle's cone leaves the tetrahedron ``conv(0, p_a, p_b, p_c)``
    through the triangle itself, so the ball of this radius, within the cone, is held. The
    triangle, not its plane: a small triangle whose ray points differ by the rays' own
    tolerance can tilt its plane toward 0 (a plane distance of 1e-9 on TriFinger's home grasp,
    whose rays are all about 33 long), while its nearest point stays about as far as its
    vertices. The direction ``(T, 3)`` is the unit vector to that nearest point (0 where the
    triangle touches 0).
    """
    a, b, c = (points[triangles[:, i]] for i in range(3))
    nearest = _closest_to_origin(a, b, c)
    distance = np.linalg.norm(nearest, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = np.where((distance > 0)[:, None], nearest / distance[:, None], 0.0)
    return distance, unit


def _closest_to_origin(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``(T, 3)`` the point of each triangle ``(a, b, c)`` nearest 0 (Ericson's regions)."""
    ab, ac = b - a, c - a
    dot = lambda u, v: np.einsum("ti,ti->t", u, v)  # noqa: E731
    d1, d2 = -dot(ab, a), -dot(ac, a)
    d3, d4 = -dot(ab, b), -dot(ac, b)
    d5, d6 = -dot(ab, c), -dot(ac, c)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        on_ab = a + (d1 / (d1 - d3))[:, None] * ab
        on_ac = a + (d2 / (d2 - d6))[:, None] * ac
        on_bc = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6)))[:, None] * (c - b)
        total = va + vb + vc
        inside = a + (vb / total)[:, None] * ab + (vc / total)[:, None] * ac
    regions = [  # in Ericson's order: the first that holds decides
        (d1 <= 0) & (d2 <= 0),
        (d3 >= 0) & (d4 <= d3),
        (vc <= 0) & (d1 >= 0) & (d3 <= 0),
        (d6 >= 0) & (d5 <= d6),
        (vb <= 0) & (d2 >= 0) & (d6 <= 0),
        (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0),
    ]
    points = [a, b, on_ab, c, on_ac, on_bc]
    out = inside
    for region, point in zip(regions[::-1], points[::-1], strict=True):
        out = np.where(region[:, None], point, out)
    return np.nan_to_num(out)


def _lowest(owners: np.ndarray, values: np.ndarray, count: int, wanted: np.ndarray) -> np.ndarray:
    """Indices of the ``count`` smallest ``values`` of every owner where ``wanted`` holds."""
    order = np.lexsort((values, owners))
    sorted_owners = owners[order]
    first = np.searchsorted(sorted_owners, sorted_owners)
    rank = np.arange(len(order)) - first
    picked = order[(rank < count) & wanted[order]]
    return np.sort(picked)


class _Sphere:
    """Directions, their ray points and spherical triangles of every grasp, refined together."""

    def __init__(self, grasps: int):
        unit, faces = _icosphere()
        self.directions = np.tile(unit, (grasps, 1))
        self.owners = np.repeat(np.arange(grasps), len(unit))
        self.triangles = (faces[None] + len(unit) * np.arange(grasps)[:, None, None]).reshape(-1, 3)
        self.triangle_owners = np.repeat(np.arange(grasps), len(faces))
        self.lengths = np.zeros(0)
        self.uppers = np.zeros(0)

    def split(self, chosen: np.ndarray) -> np.ndarray:
        """Split triangles ``chosen`` in four; returns the indices of the new directions."""
        middles: dict[tuple[int, int], int] = {}
        new_directions, new_owners, added, added_owners = [], [], [], []
        first = len(self.directions)

        def middle(a: int, b: int, owner: int) -> int:
            key = (min(a, b), max(a, b))
            if key not in middles:
                m = self.directions[a] + self.directions[b]
                new_directions.append(m / np.linalg.norm(m))
                new_owners.append(owner)
                middles[key] = first + len(new_directions) - 1
            return middles[key]

        split = np.zeros(len(self.triangles), dtype=bool)
        split[chosen] = True
        for t in np.flatnonzero(split):
            a, b, c = self.triangles[t]
            owner = int(self.triangle_owners[t])
            ab, bc, ca = middle(a, b, owner), middle(b, c, owner), middle(c, a, owner)
            added += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
            added_owners += [owner] * 4
        kept = ~split
        self.triangles = np.concatenate([self.triangles[kept], np.array(added, dtype=int)])
        self.triangle_owners = np.concatenate(
            [self.triangle_owners[kept], np.array(added_owners, dtype=int)]
        )
        if new_directions:
            self.directions = np.concatenate([self.directions, np.array(new_directions)])
            self.owners = np.concatenate([self.owners, np.array(new_owners, dtype=int)])
        return np.arange(first, len(self.directions))


def _bounds(sphere: _Sphere, probes, grasps: int):
    """Upper and lower bounds ``(G,)``, and the triangles' plane distances and normals."""
    upper = np.full(grasps, np.inf)
    np.minimum.at(upper, sphere.owners, sphere.uppers)
    np.minimum.at(upper, probes[0], probes[2])
    points = sphere.lengths[:, None] * sphere.directions
    distances, normals = _planes(points, sphere.triangles)
    lower = np.full(grasps, np.inf)
    np.minimum.at(lower, sphere.triangle_owners, distances)
    return upper, lower, distances, normals


def _refine(sub: GraspProblem, family, start, tolerance: float):
    """Solve and split until the bounds meet; the sphere, probes, bounds and capped grasps."""
    grasps = len(start)
    sphere = _Sphere(grasps)
    probes = (np.zeros(0, dtype=int), np.zeros((0, 3)), np.zeros(0))  # owner, direction, upper
    fresh = np.arange(len(sphere.directions))
    asked = (probes[0], probes[1])
    for level in range(MAX_LEVELS + 1):
        owners = np.concatenate([sphere.owners[fresh], asked[0]])
        directions = np.concatenate([sphere.directions[fresh], asked[1]])
        lengths, uppers = _rays(sub, family, start, owners, directions)
        sphere.lengths = np.concatenate([sphere.lengths, lengths[: len(fresh)]])
        sphere.uppers = np.concatenate([sphere.uppers, uppers[: len(fresh)]])
        new = (*asked, uppers[len(fresh) :])
        probes = tuple(np.concatenate(pair) for pair in zip(probes, new, strict=True))
        upper, lower, distances, normals = _bounds(sphere, probes, grasps)
        at_cap = sphere.lengths >= (RADIUS_CAP * (1 - 1e-6)) * family[3][sphere.owners]
        capped = np.ones(grasps, dtype=bool)
        np.logical_and.at(capped, sphere.owners, at_cap)
        active = ~capped & ~(upper - lower <= tolerance * upper)
        owners = sphere.triangle_owners
        wanted = active[owners] & (distances < (upper * (1 - tolerance))[owners])
        if not wanted.any() or level == MAX_LEVELS:
            return sphere, probes, lower, upper, capped
        probing = _lowest(owners, distances, PROBES, wanted)
        asked = (owners[probing], normals[probing])
        fresh = sphere.split(_lowest(owners, distances, SPLITS, wanted))
    raise AssertionError("unreachable")  # pragma: no cover


def ray_margin(
    problem: GraspProblem, held: np.ndarray, axes: tuple[int, ...], tolerance: float = TOLERANCE
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lower and upper bounds ``(N,)`` of the margin along ``axes`` and a nearest direction.

    Args:
        problem: the grasps.
        held: ``(N,)`` the grasps whose margin is wanted (others get 0).
        axes: three load components (0-2 the force, 3-5 the moment).
        tolerance: relative gap ``(upper - lower) / upper`` to reach.

    Returns:
        ``lower (N,)`` and ``upper (N,)`` [load units] (both the cap where every ray reaches
        it, 0 where not held), and ``direction (N, 3)``: the unit offset of the ray that gave
        the upper bound.
    """
    batch = problem.batch
    lower, upper = np.zeros(batch), np.zeros(batch)
    direction = np.zeros((batch, 3))
    x0, null, responses, scale, regular = _family(problem, axes)
    rows = np.flatnonzero(held & regular)
    if not rows.size:
        return lower, upper, direction
    found, start = _strict_start(problem.rows(rows), x0[rows], null[rows], scale[rows])
    rows, start = rows[found], start[found]
    family = (x0[rows], null[rows], responses[rows], scale[rows])
    sphere, probes, low, up, capped = _refine(problem.rows(rows), family, start, tolerance)
    cap = RADIUS_CAP * family[3]
    owners = np.concatenate([sphere.owners, probes[0]])
    uppers = np.concatenate([sphere.uppers, probes[2]])
    nearest = _lowest(owners, uppers, 1, np.ones(len(owners), dtype=bool))
    lower[rows] = np.where(capped, cap, np.minimum(low, up))
    upper[rows] = np.where(capped, cap, up)
    direction[rows[owners[nearest]]] = np.concatenate([sphere.directions, probes[1]])[nearest]
    return lower, upper, direction
