"""The sidecar's ``object``: a primitive (box, sphere, cylinder) or a mesh, and its contacts.

Each contact gets its unit inward surface normal in the object frame, computed once here
from the object's geometry (:mod:`.surface` for primitives, :mod:`.mesh` for meshes).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..packages import resolve_uri
from .mesh import CONTACT_TOLERANCE, MeshRefused, project_contacts, read_mesh
from .reader import Reader
from .spec import SHAPES, ObjectSpec, Vector
from .surface import OffSurface, primitive_normal

PRIMITIVE_KEYS = ("shape", "size", "mass", "contacts", "normals")
MESH_KEYS = (
    "mesh", "scale", "mass", "density", "contacts", "normals", "contact_tolerance",
    "smooth_normals",
)  # fmt: skip


def read_object(
    reader: Reader, value: object, finger_count: int, base: Path, package_dirs
) -> ObjectSpec:
    """``object``: ``{shape, size, mass, contacts[, normals]}`` or ``{mesh, ...}``."""
    if isinstance(value, dict) and "mesh" in value:
        return _read_mesh_object(reader, value, finger_count, base, package_dirs)
    obj = reader.table(value, "object", PRIMITIVE_KEYS)
    shape = reader.text(reader.required(obj, "shape", "object."), "object.shape")
    if shape not in SHAPES:
        raise reader.fail("object.shape", "one of " + ", ".join(SHAPES) + " (or a mesh)", shape)
    size = reader.numbers(reader.required(obj, "size", "object."), "object.size", SHAPES[shape])
    for i, v in enumerate(size):
        if v <= 0:
            raise reader.fail(f"object.size[{i}]", "a positive length", v)
    points = _read_points(reader, obj, finger_count)
    stated = _read_normals(reader, obj.get("normals"), finger_count)
    normals = tuple(
        check_contact(reader, shape, size, point, f"object.contacts[{k}]", stated[k])
        for k, point in enumerate(points)
    )
    mass = reader.number(obj.get("mass", 0.0), "object.mass", minimum=0.0)
    return ObjectSpec(shape, size, mass, points, normals)


def _read_points(reader: Reader, obj, finger_count: int) -> tuple[Vector, ...]:
    contacts = reader.items(reader.required(obj, "contacts", "object."), "object.contacts")
    if len(contacts) != finger_count:
        raise reader.fail("object.contacts", f"{finger_count} points, one a finger", len(contacts))
    return tuple(reader.numbers(c, f"object.contacts[{k}]", 3) for k, c in enumerate(contacts))


def _read_normals(reader: Reader, value: object, count: int) -> tuple[Vector | None, ...]:
    """``object.normals``: one entry a contact, a vector or null (the surface's normal)."""
    if value is None:
        return (None,) * count
    entries = reader.items(value, "object.normals")
    if len(entries) != count:
        raise reader.fail("object.normals", f"{count} entries, one a contact", len(entries))
    return tuple(
        None if e is None else reader.numbers(e, f"object.normals[{k}]", 3)
        for k, e in enumerate(entries)
    )


def check_contact(
    reader: Reader, shape: str, size, point: Vector, key: str, stated: Vector | None = None
) -> Vector:
    """The unit inward surface normal at a contact (:func:`.surface.primitive_normal`).

    Raises:
        ModelError: the point is off the surface, or on an edge with no stated normal.
    """
    try:
        return primitive_normal(shape, size, point, stated)
    except OffSurface as e:
        raise reader.fail(key, e.args[0], list(point)) from e


def _read_scale(reader: Reader, value: object) -> tuple[float, float, float]:
    if isinstance(value, (list, tuple)):
        scale = reader.numbers(value, "object.scale", 3)
    else:
        scale = (reader.number(value, "object.scale"),) * 3
    if any(not s > 0 for s in scale):
        raise reader.fail("object.scale", "positive factors (one, or one an axis)", value)
    return scale


def _read_mesh_object(
    reader: Reader, value: object, finger_count: int, base: Path, package_dirs
) -> ObjectSpec:
    """A mesh object: its file read by trimesh, its mass, contacts projected onto it."""
    obj = reader.table(value, "object", MESH_KEYS)
    uri = reader.text(obj["mesh"], "object.mesh")
    path = resolve_uri(uri, base, package_dirs, reader.source, "object.mesh")
    try:
        mesh = read_mesh(path, _read_scale(reader, obj.get("scale", 1.0)))
    except MeshRefused as e:
        raise reader.fail("object.mesh", e.args[0]) from e
    if "mass" in obj and "density" in obj:
        raise reader.fail("object", "one of mass and density, not both")
    if "density" in obj:
        mass = reader.number(obj["density"], "object.density", positive=True) * mesh.volume
    else:
        mass = reader.number(obj.get("mass", 0.0), "object.mass", minimum=0.0)
    tolerance = reader.number(
        obj.get("contact_tolerance", CONTACT_TOLERANCE * max(mesh.extents)),
        "object.contact_tolerance", positive=True,
    )  # fmt: skip
    smooth = obj.get("smooth_normals", False)
    if not isinstance(smooth, bool):
        raise reader.fail("object.smooth_normals", "true or false", smooth)
    given = np.array(_read_points(reader, obj, finger_count), dtype=float)
    points, distances, normals = project_contacts(mesh, given, smooth)
    for k, distance in enumerate(distances):
        if distance > tolerance:
            raise reader.fail(
                f"object.contacts[{k}]", f"a point within {tolerance:.3g} m of the mesh's "
                f"surface (object.contact_tolerance), this one is {distance:.3g} m from it",
                [float(c) for c in given[k]],
            )  # fmt: skip
    stated = _read_normals(reader, obj.get("normals"), finger_count)
    for k, normal in enumerate(stated):
        if normal is not None:
            normals[k] = _stated_normal(reader, normal, normals[k], k)
    return ObjectSpec(
        "mesh", mesh.extents, mass,
        tuple(tuple(float(c) for c in p) for p in points),
        tuple(tuple(float(c) for c in n) for n in normals),
        mesh=mesh, projections=tuple(float(d) for d in distances),
    )  # fmt: skip


def _stated_normal(reader: Reader, normal: Vector, surface: np.ndarray, k: int) -> np.ndarray:
    """A stated normal, made unit; it must point into the object (as the surface's does)."""
    vector = np.asarray(normal, dtype=float)
    norm = float(np.linalg.norm(vector))
    if not norm > 0 or float(vector @ surface) <= 0:
        raise reader.fail(
            f"object.normals[{k}]", "a normal pointing into the object (the face's inward "
            f"normal there is {np.round(surface, 6).tolist()})", list(normal),
        )  # fmt: skip
    return vector / norm
