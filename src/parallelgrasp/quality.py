"""The grasping literature's quality indices, from the same grasps: Ferrari-Canny and G.

Conventions (stated in every result):

- each point contact's friction cone is linearised by ``m`` edges
  ``f_kj = n_k + mu (cos a_j t1_k + sin a_j t2_k)``, ``a_j = 2 pi j / m``: unit normal force,
  the first edge in the plane of the normal ``n_k`` and the first tangent ``t1_k`` of the
  contact frame (:func:`parallelgrasp.statics.contact_frames`);
- an edge's wrench is ``(f, (c_k - p) x f / L)``: moments about the object's centre ``p``,
  divided by a characteristic length ``L`` of the object (by default the largest distance
  from the centre to a contact, GraspIt!'s convention with the contacts standing for the
  surface), so forces and moments share one unit;
- epsilon L1: the radius of the largest ball about the origin inside the convex hull of all
  edge wrenches (the normal forces summing to at most 1); epsilon L-infinity: the same for
  the Minkowski sum over contacts of ``conv({0} and the contact's edge wrenches})`` (every
  normal force at most 1). Both are 0 exactly when the wrenches do not positively span the
  wrench space (the origin is not strictly inside);
- volume L1: the 6-D volume of that hull;
- ``sigma_min_G``, ``isotropy_G``: the smallest singular value of the grasp matrix ``G``
  (columns ``(d, (c_k - p) x d / L)`` for the three directions of each contact frame) and its
  ratio to the largest.

Epsilon L1 is computed two ways: from the hull's facets (qhull) and, independently, from the
bases of the linear system ``W y <= 1`` (every vertex of the polar polytope is a basic
solution; ``epsilon = 1 / max |y|``), after a linear program decides positive spanning.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput
from .statics import contact_frames, normal_frames

DEFAULT_CONE_EDGES = 8
# The origin counts as strictly inside the hull when every facet is this far (relative to the
# largest wrench) from it: below, rounding in qhull's facet offsets could decide either way.
INSIDE = 1e-12


def check_cone_edges(edges: int) -> int:
    """Validate the number of edges of the linearised cones (an integer >= 3)."""
    if int(edges) != edges or edges < 3:
        raise InvalidInput("cone edges", f"need an integer >= 3, got {edges}")
    return int(edges)


def default_torque_scale(contact_points: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """``(N,)`` the largest distance from each object's centre to one of its contacts.

    Args:
        contact_points: ``(N, n, 3)`` contact points, palm frame.
        centres: ``(N, 3)`` object centres, palm frame.
    """
    return np.linalg.norm(contact_points - centres[:, None, :], axis=2).max(axis=1)


def edge_wrenches(
    contact_points: np.ndarray,
    frames: np.ndarray,
    centres: np.ndarray,
    friction: float,
    edges: int,
    torque_scale: np.ndarray,
) -> np.ndarray:
    """``(N, n, m, 6)`` the edge wrenches of every contact's linearised cone.

    Args:
        contact_points: ``(N, n, 3)`` palm frame.
        frames: ``(N, n, 3, 3)`` rows ``(n_k, t1_k, t2_k)``.
        centres: ``(N, 3)`` object centres, palm frame.
        friction: mu.
        edges: m.
        torque_scale: ``(N,)`` L [length].
    """
    angles = 2.0 * np.pi * np.arange(edges) / edges
    tangential = (
        np.cos(angles)[:, None] * frames[:, :, None, 1]
        + np.sin(angles)[:, None] * frames[:, :, None, 2]
    )
    forces = frames[:, :, None, 0] + friction * tangential  # (N, n, m, 3)
    arms = (contact_points - centres[:, None, :])[:, :, None, :]
    moments = np.cross(arms, forces) / torque_scale[:, None, None, None]
    return np.concatenate([forces, moments], axis=3)


def positively_spans(wrenches: np.ndarray) -> bool:
    """True when nonnegative combinations of the rows of ``wrenches (P, 6)`` reach every wrench.

    Equivalently the origin is strictly inside their hull: rank 6 and a combination with
    every weight positive sums to zero (a linear program maximising the smallest weight). The
    wrenches may be in any frame, moments about any point (the answer is the same: a change of
    frame or of moment point is linear and invertible).
    """
    from scipy.optimize import linprog

    if np.linalg.matrix_rank(wrenches) < wrenches.shape[1]:
        return False
    count = len(wrenches)
    # variables (alpha, t): max t, sum alpha = 1, W^T alpha = 0, alpha_i >= t
    cost = np.zeros(count + 1)
    cost[-1] = -1.0
    equality = np.zeros((wrenches.shape[1] + 1, count + 1))
    equality[:-1, :count] = wrenches.T
    equality[-1, :count] = 1.0
    target = np.zeros(wrenches.shape[1] + 1)
    target[-1] = 1.0
    upper = np.concatenate([-np.eye(count), np.ones((count, 1))], axis=1)
    solved = linprog(
        cost, upper, np.zeros(count), equality, target, bounds=[(0, None)] * count + [(None, 1)]
    )
    return bool(solved.status == 0 and -solved.fun > INSIDE / count)


def hull_epsilon(points: np.ndarray) -> tuple[float, float]:
    """Epsilon and volume of the hull of ``points (P, 6)`` (wrench space) from its facets.

    Epsilon is the distance from the origin to the nearest facet; ``(0, 0)`` for a flat hull,
    epsilon 0 when the origin is not strictly inside.
    """
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(points)
    except QhullError:  # flat: the wrenches span less than the wrench space
        return 0.0, 0.0
    offsets = hull.equations[:, -1]  # unit normals; n . x + offset <= 0 inside
    scale = np.abs(points).max()
    if not np.all(offsets < -INSIDE * scale):
        return 0.0, float(hull.volume)
    return float(-offsets.max()), float(hull.volume)


def enumerated_epsilon(points: np.ndarray) -> float:
    """Epsilon L1 of ``points (P, 6)`` (wrench space) without a hull, from the polar polytope.

    ``1 / max |y|`` over the vertices y of ``{y : points y <= 1}``, each the solution of 6 of
    its constraints taken as equalities that satisfies the others (C(P, 6) small systems),
    once a linear program has shown that the points positively span.
    """
    if not positively_spans(points):
        return 0.0
    dimension = points.shape[1]
    subsets = np.array(list(itertools.combinations(range(len(points)), dimension)))
    systems = points[subsets]  # (S, 6, 6)
    regular = np.abs(np.linalg.det(systems)) > 1e-12 * np.abs(points).max() ** dimension
    ones = np.ones((int(regular.sum()), dimension, 1))
    solutions = np.linalg.solve(systems[regular], ones)[..., 0]
    admissible = np.all(solutions @ points.T <= 1.0 + 1e-9, axis=1)
    return float(1.0 / np.linalg.norm(solutions[admissible], axis=1).max())


def minkowski_points(per_contact: np.ndarray) -> np.ndarray:
    """``(P, 6)`` points whose hull is the L-infinity grasp wrench space.

    The Minkowski sum over contacts of ``conv({0} and the contact's edge wrenches)``.

    Args:
        per_contact: ``(n, m, 6)`` each contact's edge wrenches (wrench space).
    """
    from scipy.spatial import ConvexHull, QhullError

    total = np.zeros((1, per_contact.shape[2]))
    for contact in per_contact:
        options = np.concatenate([np.zeros((1, contact.shape[1])), contact])
        total = (total[:, None, :] + options[None, :, :]).reshape(-1, contact.shape[1])
        try:  # keep only the vertices: the sum of hulls is the hull of sums of vertices
            total = total[ConvexHull(total).vertices]
        except QhullError:  # still flat (too few contacts so far): keep every point
            pass
    return total


@dataclass(frozen=True)
class GraspQuality:
    """Quality indices of N grasps and how they were computed.

    Attributes:
        epsilon_l1, epsilon_linf: ``(N,)`` Ferrari-Canny epsilons (0: not force closure);
            ``epsilon_linf`` NaN when not computed.
        volume_l1: ``(N,)`` 6-D volume of the L1 grasp wrench space.
        sigma_min_G: ``(N,)`` smallest singular value of G; isotropy_G ``(N,)`` its ratio to
            the largest.
        contact_points: ``(N, n, 3)``, contact_normals ``(N, n, 3)`` unit inward,
            contact_tangents ``(N, n, 3)`` each frame's first tangent; palm frame.
        object_centre: ``(N, 3)`` palm frame.
        friction: mu; cone_edges: m; torque_scale ``(N,)`` L [length].
    """

    epsilon_l1: np.ndarray
    epsilon_linf: np.ndarray
    volume_l1: np.ndarray
    sigma_min_G: np.ndarray  # noqa: N815 (the literature's name)
    isotropy_G: np.ndarray  # noqa: N815
    contact_points: np.ndarray
    contact_normals: np.ndarray
    contact_tangents: np.ndarray
    object_centre: np.ndarray
    friction: float
    cone_edges: int
    torque_scale: np.ndarray

    def as_dict(self, row: int = 0) -> dict[str, object]:
        """One grasp's indices and conventions, the keys of ``parallelgrasp quality --json``."""
        return {
            "epsilon_l1": self.epsilon_l1[row],
            "epsilon_linf": self.epsilon_linf[row],
            "volume_l1": self.volume_l1[row],
            "sigma_min_G": self.sigma_min_G[row],
            "isotropy_G": self.isotropy_G[row],
            "contact_points": self.contact_points[row],
            "contact_normals": self.contact_normals[row],
            "contact_tangents": self.contact_tangents[row],
            "object_centre": self.object_centre[row],
            "friction": self.friction,
            "cone_edges": self.cone_edges,
            "torque_scale": self.torque_scale[row],
        }


def grasp_matrix_singular_values(
    contact_points: np.ndarray, frames: np.ndarray, centres: np.ndarray, torque_scale: np.ndarray
) -> np.ndarray:
    """``(N, 6)`` singular values (descending) of G, moments about the centre over L.

    Args:
        contact_points: ``(N, n, 3)`` contact points, palm frame.
        frames: ``(N, n, 3, 3)`` contact frames (normal, two tangents), palm axes.
        centres: ``(N, 3)`` object centres, palm frame.
        torque_scale: ``(N,)`` L [length].
    """
    arms = contact_points - centres[:, None, :]
    moments = np.cross(arms[:, :, None, :], frames) / torque_scale[:, None, None, None]
    columns = np.concatenate([frames, moments], axis=3).reshape(len(frames), -1, 6)
    return np.linalg.svd(columns.transpose(0, 2, 1), compute_uv=False)


def grasp_quality(
    contact_points: object,
    centres: object,
    friction: float,
    cone_edges: int = DEFAULT_CONE_EDGES,
    torque_scale: float | None = None,
    linf: bool = True,
    normals: object | None = None,
) -> GraspQuality:
    """Quality indices of N grasps.

    Args:
        contact_points: ``(N, n, 3)`` palm frame.
        centres: ``(N, 3)`` object centres, palm frame.
        friction: mu.
        cone_edges: edges of each linearised cone.
        torque_scale: L [length]; default :func:`default_torque_scale` per grasp.
        linf: also compute epsilon L-infinity (a hull of up to ``(m + 1)^n`` points per
            grasp, the slow part); NaN otherwise.
        normals: ``(N, n, 3)`` unit inward surface normals, palm frame
            (:func:`parallelgrasp.kinematics.surface_contacts`); None: toward the centre,
            ``(p - c_k) / |p - c_k|`` (a sphere).
    """
    points = np.asarray(contact_points, dtype=float)
    centres = np.asarray(centres, dtype=float)
    if points.ndim != 3 or points.shape[2] != 3 or centres.shape != (len(points), 3):
        raise InvalidInput(
            "contact points", f"expected (N, n, 3) and (N, 3), got {points.shape}, {centres.shape}"
        )
    edges = check_cone_edges(cone_edges)
    if not (np.isfinite(friction) and friction > 0):
        raise InvalidInput("friction", f"need a positive number, got {friction}")
    if torque_scale is None:
        scale = default_torque_scale(points, centres)
    else:
        if not (np.isfinite(torque_scale) and torque_scale > 0):
            raise InvalidInput("torque scale", f"need a positive length, got {torque_scale}")
        scale = np.full(len(points), float(torque_scale))
    if normals is None:
        frames = contact_frames(centres, points)
    else:
        normals = np.asarray(normals, dtype=float)
        if normals.shape != points.shape:
            raise InvalidInput(
                "normals", f"expected shape {points.shape} (one a contact), got {normals.shape}"
            )
        frames = normal_frames(normals)
    wrenches = edge_wrenches(points, frames, centres, friction, edges, scale)
    batch = len(points)
    epsilon, volume, epsilon_inf = np.zeros(batch), np.zeros(batch), np.full(batch, np.nan)
    for g in range(batch):
        epsilon[g], volume[g] = hull_epsilon(wrenches[g].reshape(-1, 6))
        if linf:
            epsilon_inf[g] = hull_epsilon(minkowski_points(wrenches[g]))[0]
    singular = grasp_matrix_singular_values(points, frames, centres, scale)
    return GraspQuality(
        epsilon, epsilon_inf, volume, singular[:, -1], singular[:, -1] / singular[:, 0],
        points, frames[:, :, 0], frames[:, :, 1], centres, float(friction), edges, scale,
    )  # fmt: skip
