"""An object read from a triangle mesh (STL, OBJ, PLY) with trimesh.

The object frame's origin is the mesh's centre of mass (of the uniform solid the closed mesh
bounds), its axes the file's; the mesh is scaled, then translated so that its centre of mass
is the origin (``--pose`` and the load refer to that point). Contacts are points in that
frame, projected onto the surface; the inward normal at each is its face's (or, smoothed,
the vertex normals interpolated across the face). A mesh that is not closed or bounds no
volume is refused; so is a file whose reading would need more memory than the machine has.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...machine import available_memory, format_bytes

MESH_SUFFIXES = (".stl", ".obj", ".ply")
# Peak bytes a face: trimesh's arrays, its tests, centre and inertia, the nearest-point tree
# (measured 0.74 kB a face on an 82k-face sphere in STL, OBJ and PLY), rounded up twofold.
BYTES_PER_FACE = 1536
MIN_BYTES_PER_FACE = 19  # the smallest file a face: binary PLY (about half a vertex a face)
CONTACT_TOLERANCE = 1e-3  # of the mesh's largest extent: the default contact tolerance


class MeshRefused(ValueError):
    """A mesh the toolkit cannot take: ``args[0]`` says why, in words for one line."""


@dataclass(frozen=True)
class MeshObject:
    """A closed mesh in the object frame and what the model needs of it.

    Attributes:
        path: the file.
        scale: ``(3,)`` scale applied to the file's coordinates.
        centre: ``(3,)`` the scaled mesh's centre of mass in the file's (scaled) coordinates
            [m]: the object frame is the file's frame moved there.
        volume: [m^3]; extents ``(3,)`` of its bounding box [m].
        vertices: ``(V, 3)`` object frame [m]; faces ``(F, 3)`` vertex indices.
        unit_inertia: ``(3, 3)`` inertia about the centre of mass, object axes, of the solid
            of density 1 [m^5]: ``mass / volume`` times it is the object's.
    """

    path: Path
    scale: tuple[float, float, float]
    centre: tuple[float, float, float]
    volume: float
    extents: tuple[float, float, float]
    vertices: np.ndarray
    faces: np.ndarray
    unit_inertia: np.ndarray

    def trimesh(self):
        """The mesh in the object frame, as a ``trimesh.Trimesh``."""
        import trimesh

        return trimesh.Trimesh(self.vertices, self.faces, process=False)


def estimated_bytes(path: Path) -> int:
    """Bytes reading the mesh needs: its faces times :data:`BYTES_PER_FACE`.

    The faces are a binary STL's count, else at most the file's size over
    :data:`MIN_BYTES_PER_FACE`.
    """
    size = os.path.getsize(path)
    faces = size // MIN_BYTES_PER_FACE
    if path.suffix.lower() == ".stl":
        with open(path, "rb") as stream:
            header = stream.read(84)
        if len(header) == 84 and not header[:5].lower() == b"solid":
            count = int.from_bytes(header[80:84], "little")
            if size == 84 + 50 * count:  # a binary STL: the header's count is exact
                faces = count
    return faces * BYTES_PER_FACE


def read_mesh(path: Path, scale: tuple[float, float, float]) -> MeshObject:
    """The closed mesh of a file, scaled and moved to its centre of mass.

    Raises:
        MeshRefused: an unknown suffix, a file trimesh cannot read, too large for the
            machine's memory, not watertight, or bounding no volume.
    """
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise MeshRefused(f"a mesh file ending {', '.join(MESH_SUFFIXES)}, got {path.name!r}")
    need, (limit, source) = estimated_bytes(path), available_memory()
    if need > limit:
        raise MeshRefused(
            f"{path.name} needs about {format_bytes(need)} of memory to read, more than the "
            f"{format_bytes(limit)} of {source}; simplify the mesh"
        )
    try:
        import trimesh
    except ImportError as e:  # a dependency, but say what to do when it is missing
        raise MeshRefused("trimesh to read meshes: pip install trimesh rtree") from e
    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as e:  # trimesh raises many kinds for a broken file
        raise MeshRefused(f"a mesh trimesh can read ({path.name}: {e})") from e
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshRefused(f"a triangle mesh with faces, got none in {path.name}")
    mesh.apply_scale(np.asarray(scale, dtype=float))
    if not mesh.is_watertight:
        raise MeshRefused(
            f"a closed (watertight) mesh: {path.name} has holes or open edges, so it bounds no "
            "solid whose mass centre and inertia could be known"
        )
    if not mesh.is_volume or not mesh.volume > 0:
        raise MeshRefused(
            f"a mesh bounding a volume: {path.name} has {mesh.volume:.3g} m^3 (inverted or "
            "inconsistent faces, or flat)"
        )
    centre = np.array(mesh.center_mass, dtype=float)
    mesh.apply_translation(-centre)
    mesh.density = 1.0
    return MeshObject(
        path=path,
        scale=tuple(float(s) for s in scale),
        centre=tuple(float(c) for c in centre),
        volume=float(mesh.volume),
        extents=tuple(float(e) for e in mesh.extents),
        vertices=np.array(mesh.vertices, dtype=float),
        faces=np.array(mesh.faces, dtype=np.int64),
        unit_inertia=np.array(mesh.moment_inertia, dtype=float),
    )


def project_contacts(
    mesh: MeshObject, points: np.ndarray, smooth: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The nearest surface points, their distances and the inward normals there.

    Args:
        mesh: the mesh, object frame.
        points: ``(n, 3)`` contacts as given, object frame [m].
        smooth: interpolate the vertex normals across the face (barycentric) rather than take
            the face's own normal.

    Returns:
        ``(n, 3)`` points on the surface, ``(n,)`` distances [m], ``(n, 3)`` unit inward normals.
    """
    import trimesh

    body = mesh.trimesh()
    closest, distance, face = body.nearest.on_surface(np.asarray(points, dtype=float))
    if smooth:
        corners = body.vertex_normals[body.faces[face]]  # (n, 3 corners, 3)
        weights = trimesh.triangles.points_to_barycentric(body.triangles[face], closest)
        outward = np.einsum("nc,nci->ni", weights, corners)
    else:
        outward = body.face_normals[face]
    normals = -outward / np.linalg.norm(outward, axis=1, keepdims=True)
    return np.asarray(closest, dtype=float), np.asarray(distance, dtype=float), normals
