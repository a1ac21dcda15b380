"""The inward surface normal of a primitive object (box, sphere, cylinder) at a contact.

A contact is a point of the surface, object frame, within ``SURFACE_TOLERANCE`` of the
object's size. Its normal is the surface's, pointing into the object: a sphere's radial
normal, a box face's normal, a cylinder's radial normal on its side and axial on its caps.
Where the surface has no normal (a box's edge or corner, a cylinder's rim, within the same
tolerance of two faces) the contact is refused unless the sidecar states one
(``object.normals``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

SURFACE_TOLERANCE = 1e-3  # of the object's largest size: a contact this close is on a face


class OffSurface(ValueError):
    """A point that is not on the surface, or where it has no normal: ``args[0]`` says why."""


def _unit(vector: Sequence[float]) -> tuple[float, float, float]:
    norm = math.sqrt(sum(v * v for v in vector))
    return tuple(v / norm for v in vector)


def primitive_normal(
    shape: str, size: Sequence[float], point: Sequence[float],
    stated: Sequence[float] | None = None,
) -> tuple[float, float, float]:  # fmt: skip
    """The unit inward normal at a contact of a primitive, object frame.

    Args:
        shape: ``"box"``, ``"sphere"`` or ``"cylinder"`` (axis along z).
        size: box edge lengths; sphere diameter; cylinder diameter and length [m].
        point: ``(3,)`` the contact, object frame [m].
        stated: ``(3,)`` a normal the sidecar gives (any length, pointing into the object);
            None: the surface's.

    Raises:
        OffSurface: the point is off the surface, on an edge with no stated normal, or the
            stated normal points out of the object.
    """
    tolerance = SURFACE_TOLERANCE * max(size)
    faces = _faces(shape, size, point, tolerance)
    if stated is not None:
        norm = math.sqrt(sum(v * v for v in stated))
        if not norm > 0:
            raise OffSurface("a non-zero stated normal")
        inward = [-c for c in point]
        if sum(a * b for a, b in zip(stated, inward, strict=True)) <= 0:
            raise OffSurface(f"a stated normal pointing into the object, got {list(stated)}")
        return _unit(stated)
    if len(faces) > 1:
        raise OffSurface(
            f"a point inside one face of the {shape} (this one is on an edge or corner, where "
            "the surface has no normal: move it, or give its normal in object.normals)"
        )
    return faces[0]


def _faces(shape: str, size, point, tolerance: float) -> list[tuple[float, float, float]]:
    """The inward normals of every face within ``tolerance`` of the point (at least one)."""
    x, y, z = point
    if shape == "sphere":
        radius = 0.5 * size[0]
        distance = math.sqrt(x * x + y * y + z * z)
        if abs(distance - radius) > tolerance:
            raise OffSurface(f"a point on the sphere (distance {radius:g} from the centre)")
        return [_unit((-x, -y, -z))]
    if shape == "box":
        half = [0.5 * s for s in size]
        if any(abs(c) > h + tolerance for c, h in zip(point, half, strict=True)):
            raise OffSurface("a point on the surface of the box")
        faces = []
        for i, (c, h) in enumerate(zip(point, half, strict=True)):
            if abs(abs(c) - h) <= tolerance:
                normal = [0.0, 0.0, 0.0]
                normal[i] = -1.0 if c > 0 else 1.0
                faces.append(tuple(normal))
        if not faces:
            raise OffSurface("a point on the surface of the box (this one is inside)")
        return faces
    radius, half = 0.5 * size[0], 0.5 * size[1]
    rho = math.hypot(x, y)
    if rho > radius + tolerance or abs(z) > half + tolerance:
        raise OffSurface("a point on the cylinder's surface")
    faces = []
    if abs(rho - radius) <= tolerance:
        faces.append((-x / rho, -y / rho, 0.0))
    if abs(abs(z) - half) <= tolerance:
        faces.append((0.0, 0.0, -1.0 if z > 0 else 1.0))
    if not faces:
        raise OffSurface("a point on the cylinder's surface (this one is inside)")
    return faces
