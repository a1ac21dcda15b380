"""Meshes, materials, colours and rotations of the grasp page (palm frame = meshcat's world)."""

from __future__ import annotations

import numpy as np

# colours, 0xRRGGBB
CONE_PULL_COLOR = 0x19B5D8  # friction cone of a finger whose cable pulls
CONE_PUSH_COLOR = 0xF03A3A  # ... whose cable would have to push
CONE_OPACITY = 0.32
ARROW_COLOR = 0x26282E  # fingertip force inside its friction cone
ARROW_OUT_COLOR = 0xE01B1B  # ... outside it
INFEASIBLE_GREY = 0.70  # reachable but not feasible points
UNSTABLE_COLOR = 0xE040FB  # feasible but unstable points (coloured by stability)
MARKER_COLOR = 0xE8232A
ATTITUDE_COLOR = 0x4DBF66
NORMAL_COLOR = 0x333333
EQUATOR_COLOR = 0x8A93A6
COLORMAP = "viridis"


# ---------------------------------------------------------------------------------------------
# meshes


def cone_geometry(height: float, radius: float, closed: bool, segments: int = 48):
    """A cone with its apex at the origin, opening along +z to a circle at ``z = height``."""
    import meshcat.geometry as mg

    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    rim = np.column_stack(
        [radius * np.cos(angles), radius * np.sin(angles), np.full_like(angles, height)]
    )
    # one apex vertex per side so that the computed normals follow the cone's surface
    apexes = np.zeros((segments, 3))
    vertices = [apexes, rim]
    i = np.arange(segments)
    faces = [np.column_stack([i, segments + i, segments + (i + 1) % segments])]
    if closed:
        vertices.append(rim.copy())
        vertices.append([[0.0, 0.0, height]])
        centre = 3 * segments
        faces.append(
            np.column_stack(
                [2 * segments + (i + 1) % segments, 2 * segments + i, np.full(segments, centre)]
            )
        )
    return mg.TriangularMeshGeometry(np.vstack(vertices), np.vstack(faces))


def shaft_geometry(radius: float, segments: int = 24):
    """A closed cylinder of the given radius from ``z = 0`` to ``z = 1`` (scaled along z)."""
    import meshcat.geometry as mg

    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    bottom = np.column_stack([ring, np.zeros(segments)])
    top = np.column_stack([ring, np.ones(segments)])
    i = np.arange(segments)
    j = (i + 1) % segments
    sides = np.vstack(
        [np.column_stack([i, j, segments + j]), np.column_stack([i, segments + j, segments + i])]
    )
    centres = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    caps = np.vstack(
        [
            np.column_stack([j, i, np.full(segments, 2 * segments)]),
            np.column_stack([segments + i, segments + j, np.full(segments, 2 * segments + 1)]),
        ]
    )
    return mg.TriangularMeshGeometry(np.vstack([bottom, top, centres]), np.vstack([sides, caps]))


def hemisphere_geometry(radius: float, rings: int = 24, segments: int = 64):
    """The upper half (z >= 0) of a sphere about the origin."""
    import meshcat.geometry as mg

    polar = np.linspace(0.0, 0.5 * np.pi, rings + 1)
    azimuth = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    pp, aa = np.meshgrid(polar, azimuth, indexing="ij")
    vertices = radius * np.stack(
        [np.sin(pp) * np.cos(aa), np.sin(pp) * np.sin(aa), np.cos(pp)], axis=-1
    ).reshape(-1, 3)
    r, a = np.meshgrid(np.arange(rings), np.arange(segments), indexing="ij")
    here, right = r * segments + a, r * segments + (a + 1) % segments
    faces = np.concatenate(
        [
            np.stack([here, here + segments, right + segments], axis=-1).reshape(-1, 3),
            np.stack([here, right + segments, right], axis=-1).reshape(-1, 3),
        ]
    )
    return mg.TriangularMeshGeometry(vertices, faces)


def circle_line(radius: float, color: int, segments: int = 96):
    """A circle of the given radius in the xy plane, drawn as a line."""
    import meshcat.geometry as mg

    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    points = np.stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(segments)])
    return mg.LineLoop(
        mg.PointsGeometry(points.astype(np.float32)), mg.LineBasicMaterial(color=color)
    )


def translucent(color: int, opacity: float):
    """A lit translucent material that does not hide what lies behind it."""
    import meshcat.geometry as mg

    return mg.MeshLambertMaterial(color=color, opacity=opacity, transparent=True, depthWrite=False)


def opaque(color: int):
    """A lit opaque material."""
    import meshcat.geometry as mg

    return mg.MeshLambertMaterial(color=color)


def overlay_mesh(geometry, color: int):
    """A mesh drawn over everything else: no depth test, last in three.js's render order.

    For the force arrows: a fingertip force often runs along the distal link, which would
    hide it, and the object is translucent.
    """
    import meshcat.geometry as mg

    class OverlayMesh(mg.Mesh):
        def lower(self):
            data = super().lower()
            data["object"]["renderOrder"] = 1  # after the translucent objects (order 0)
            return data

    material = mg.MeshLambertMaterial(
        color=color, opacity=1.0, transparent=True, depthTest=False, depthWrite=False
    )
    return OverlayMesh(geometry, material)


def point_cloud(positions: np.ndarray, colors: np.ndarray, size: float, opacity: float = 1.0):
    """Points ``(N, 3)`` with colours ``(N, 3)`` in [0, 1], ``size`` in world units."""
    import meshcat.geometry as mg

    class PointsMaterial(mg.PointsMaterial):  # meshcat's, with opacity
        def lower(self, object_data):
            data = super().lower(object_data)
            if opacity < 1.0:
                data.update(transparent=True, opacity=opacity, depthWrite=False)
            return data

    return mg.Points(
        mg.PointsGeometry(
            np.asarray(positions, dtype=np.float32).T, np.asarray(colors, dtype=np.float32).T
        ),
        PointsMaterial(size=size),
    )


# ---------------------------------------------------------------------------------------------
# rotations and colours


def frames_from_z(directions: np.ndarray) -> np.ndarray:
    """Rotations ``(..., 3, 3)`` whose z axis is the unit vector of ``directions (..., 3)``."""
    z = directions / np.linalg.norm(directions, axis=-1, keepdims=True)
    helper = np.where(np.abs(z[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=-1)


def quaternions_xyzw(rotations: np.ndarray) -> np.ndarray:
    """Quaternions ``(..., 4)`` in three.js order (x, y, z, w) of rotations ``(..., 3, 3)``."""
    from scipy.spatial.transform import Rotation

    shape = rotations.shape[:-2]
    return Rotation.from_matrix(rotations.reshape(-1, 3, 3)).as_quat().reshape(*shape, 4)


def transform(rotation: np.ndarray, position: np.ndarray, scale=(1.0, 1.0, 1.0)) -> np.ndarray:
    """A 4x4 homogeneous matrix ``[R diag(scale), p]``."""
    matrix = np.eye(4)
    matrix[:3, :3] = rotation * np.asarray(scale, dtype=float)
    matrix[:3, 3] = position
    return matrix


def torque_colors(values: np.ndarray, low: float, high: float) -> np.ndarray:
    """Colours ``(N, 3)`` of the colour map for values ``(N,)`` over ``[low, high]``."""
    from matplotlib import colormaps

    span = high - low if high > low else 1.0
    return colormaps[COLORMAP](np.clip((values - low) / span, 0.0, 1.0))[:, :3]


def colormap_css(stops: int = 9) -> str:
    """A CSS linear gradient of the colour map, low on the left."""
    from matplotlib import colormaps

    cmap = colormaps[COLORMAP]
    colors = [
        "#{:02x}{:02x}{:02x}".format(*(int(round(255 * c)) for c in cmap(t)[:3]))
        for t in np.linspace(0.0, 1.0, stops)
    ]
    return f"linear-gradient(to right, {', '.join(colors)})"


def rgb(color: int) -> np.ndarray:
    """``0xRRGGBB`` as ``(3,)`` floats in [0, 1]."""
    return np.array([(color >> 16) & 0xFF, (color >> 8) & 0xFF, color & 0xFF]) / 255.0


def hex_color(color: int) -> str:
    """``0xRRGGBB`` as ``#rrggbb``."""
    return f"#{color:06x}"
