"""The fixed parts of the grasp page: camera, background, cone and arrow objects, the cloud.

Everything is in the palm frame (z normal to the palm, towards the object), which is the
world frame of the meshcat scene. Sizes are scaled to the hand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import joint_reach
from ..model import HandModel
from ..workspace import WorkspaceResult
from . import meshes

CAMERA_FOV = 40.0  # [deg] vertical
BACKGROUND_TOP = (0.98, 0.98, 0.99)
BACKGROUND_BOTTOM = (0.80, 0.83, 0.88)
CONE_NODE = "contacts/{finger}/cone"
FORCE_NODE = "contacts/{finger}/force"


@dataclass(frozen=True)
class Layout:
    """Sizes and placements of the page's objects.

    Attributes:
        scale: the hand's size (largest distance of a finger base from the palm centre).
        cone_height: length of the drawn friction cones.
        force_length: arrow length of the reference force (see ``tracks.force_scale``).
        head_length, head_radius, shaft_radius: arrow proportions.
        sphere_centre: ``(3,)`` centre of the orientation slice's direction sphere.
        sphere_radius: its radius.
        camera_target: ``(3,)`` point the camera looks at and orbits, on the palm's x axis.
        camera_position: ``(3,)`` camera position.
    """

    scale: float
    cone_height: float
    force_length: float
    head_length: float
    head_radius: float
    shaft_radius: float
    sphere_centre: np.ndarray
    sphere_radius: float
    camera_target: np.ndarray
    camera_position: np.ndarray


def layout_for(hand: HandModel, height: float, beside: bool) -> Layout:
    """The layout of a hand holding objects at about ``height`` above the palm.

    Args:
        hand: the hand (its finger bases set the scale).
        height: typical object height above the palm.
        beside: leave room for the orientation slice's sphere on the hand's +x side.
    """
    # The finger bases' ring, or half a finger's length for a hand whose bases sit close.
    reach = float(joint_reach(hand)[0][:, 0].max())
    scale = max(float(np.linalg.norm(hand.base_points[:, :2], axis=1).max()), 0.55 * reach)
    sphere_centre = np.array([2.35 * scale, 0.0, 0.55 * height + 0.2 * scale])
    # The orbit centre lies on the palm's x axis: meshcat's orbit controls mix the camera's
    # y-up frame and the palm frame, which agree only there.
    if beside:
        target = np.array([0.5 * sphere_centre[0], 0.0, 0.0])
        position = target + np.array([0.9, -5.9, 3.1]) * scale
    else:
        target = np.zeros(3)
        position = target + np.array([1.4, -4.3, 2.3]) * scale
    return Layout(
        scale=scale,
        cone_height=0.42 * scale,
        force_length=0.36 * scale,
        head_length=0.13 * scale,
        head_radius=0.07 * scale,
        shaft_radius=0.026 * scale,
        sphere_centre=sphere_centre,
        sphere_radius=0.75 * scale,
        camera_target=target,
        camera_position=position,
    )


def place_camera(vis, layout: Layout) -> None:
    """A perspective camera at ``layout.camera_position`` (the page script sets its target)."""
    import meshcat.geometry as mg

    # meshcat's camera sits in a y-up frame rotated about x: (x, y, z) there is (x, -z, y)
    # in the palm frame.
    camera = mg.PerspectiveCamera(fov=CAMERA_FOV, aspect=1.6, near=0.01, far=100.0)
    node = vis["/Cameras/default/rotated/<object>"]
    node.set_object(camera)
    x, y, z = (float(v) for v in layout.camera_position)
    node.set_property("position", [x, z, -y])


def draw_background(vis) -> None:
    """A light background, without meshcat's grid and axes (the palm is the reference)."""
    vis["/Background"].set_property("top_color", list(BACKGROUND_TOP))
    vis["/Background"].set_property("bottom_color", list(BACKGROUND_BOTTOM))
    vis["/Axes"].set_property("visible", False)
    vis["/Grid"].set_property("visible", False)


def draw_contacts(vis, hand: HandModel, layout: Layout, friction: float) -> None:
    """Per finger a friction cone of half-angle atan(friction) and a force arrow, two colours each.

    Cones open along +z of their node, apex at its origin; arrows point along -z of theirs,
    tip at its origin (a pushing force drawn on the finger's side of the contact).
    """
    cone = meshes.cone_geometry(layout.cone_height, layout.cone_height * friction, closed=False)
    head = meshes.cone_geometry(layout.head_length, layout.head_radius, closed=True)
    shaft = meshes.shaft_geometry(layout.shaft_radius)
    for finger in hand.fingers:
        node = vis[CONE_NODE.format(finger=finger.name)]
        pull = meshes.translucent(meshes.CONE_PULL_COLOR, meshes.CONE_OPACITY)
        push = meshes.translucent(meshes.CONE_PUSH_COLOR, meshes.CONE_OPACITY + 0.1)
        node["pull"].set_object(cone, pull)
        node["push"].set_object(cone, push)
        force = vis[FORCE_NODE.format(finger=finger.name)]
        for kind, color in (("in", meshes.ARROW_COLOR), ("out", meshes.ARROW_OUT_COLOR)):
            force[f"{kind}/head"].set_object(meshes.overlay_mesh(head, color))
            force[f"{kind}/shaft"].set_object(meshes.overlay_mesh(shaft, color))


def cloud_points(
    slice_name: str, layout: Layout, positions: np.ndarray, rotations: np.ndarray
) -> np.ndarray:
    """Where object poses ``(N, 3)``, ``(N, 3, 3)`` appear in the cloud, ``(N, 3)``.

    Orientation slice: the contact-plane normal ``R e_z`` on the sphere beside the hand.
    Position slice: the object centre itself.
    """
    if slice_name == "orientation":
        return layout.sphere_centre + layout.sphere_radius * rotations[:, :, 2]
    return positions


def draw_workspace(
    vis,
    result: WorkspaceResult,
    layout: Layout,
    values: np.ndarray | None = None,
    unstable: np.ndarray | None = None,
) -> tuple[float, float] | None:
    """The slice's point cloud, the direction sphere (orientation slice) and the marker.

    Feasible poses are coloured by ``values`` (by default their maximum actuation torque),
    those marked ``unstable`` in the unstable colour, the other reachable poses grey;
    unreachable poses are not drawn.

    Args:
        vis: the meshcat visualizer.
        result: the mapped slice.
        layout: where things go.
        values: ``(G,)`` the colour value of each reachable grasp (rows of
            ``result.grasps``); None for the max |actuation torque|. Infinite values take
            the end of the map.
        unstable: ``(G,)`` feasible grasps drawn in :data:`meshes.UNSTABLE_COLOR`.

    Returns:
        The range of the colour map, ``None`` when no pose takes it.
    """
    import meshcat.geometry as mg

    node = vis["workspace"]
    node.delete()
    orientation = result.slice.name == "orientation"
    grasps = result.grasps
    feasible = result.feasible[grasps.indices]
    unstable = np.zeros(len(feasible), bool) if unstable is None else feasible & unstable
    mapped = feasible & ~unstable
    points = cloud_points(result.slice.name, layout, grasps.positions, grasps.rotations)
    if values is None:
        values = result.max_actuation_torque[grasps.indices]
    values = np.asarray(values, dtype=float)[mapped]
    size, other_size, other_opacity = _point_sizes(result, layout)
    finite = values[np.isfinite(values)]
    torque_range = (float(finite.min()), float(finite.max())) if finite.size else None
    if values.size:
        colors = meshes.torque_colors(values, *(torque_range or (0.0, 1.0)))
        node["feasible"].set_object(meshes.point_cloud(points[mapped], colors, size))
    if unstable.any():
        red = np.tile(meshes.rgb(meshes.UNSTABLE_COLOR), (int(unstable.sum()), 1))
        node["unstable"].set_object(meshes.point_cloud(points[unstable], red, size))
    if (~feasible).any():
        grey = np.full((int((~feasible).sum()), 3), meshes.INFEASIBLE_GREY)
        cloud = meshes.point_cloud(points[~feasible], grey, other_size, other_opacity)
        node["infeasible"].set_object(cloud)
    if orientation:
        _draw_sphere(node, layout)
    marker = mg.Sphere(0.045 * layout.scale)
    node["marker"].set_object(marker, meshes.opaque(meshes.MARKER_COLOR))
    return torque_range


def _point_sizes(result: WorkspaceResult, layout: Layout) -> tuple[float, float, float]:
    """Sizes of the feasible and the other points, and the others' opacity."""
    if result.slice.name == "orientation":
        size = 1.6 * np.pi * layout.sphere_radius / max(result.slice.grid_shape)
        return size, 0.65 * size, 1.0
    # a volume: the reachable shell must not hide the feasible core
    axes = result.slice.axes.values()
    spacing = min(np.ptp(axis) / max(len(axis) - 1, 1) for axis in axes)
    return 0.9 * spacing, 0.45 * spacing, 0.3


def _draw_sphere(node, layout: Layout) -> None:
    """The direction sphere, its equator and the object's attitude at its centre."""
    import meshcat.geometry as mg

    sphere = node["sphere"]
    sphere.set_object(
        meshes.hemisphere_geometry(0.985 * layout.sphere_radius),
        meshes.translucent(0xFFFFFF, 0.45),
    )
    sphere.set_transform(meshes.transform(np.eye(3), layout.sphere_centre))
    sphere["equator"].set_object(meshes.circle_line(layout.sphere_radius, meshes.EQUATOR_COLOR))
    # the object's attitude at the sphere's centre: a disc and its normal up to the marker
    disc = mg.Cylinder(0.02 * layout.scale, radius=0.16 * layout.scale)  # axis along y
    node["attitude/disc"].set_object(disc, meshes.opaque(meshes.ATTITUDE_COLOR))
    y_to_z = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    node["attitude/disc"].set_transform(meshes.transform(y_to_z, np.zeros(3)))
    normal = meshes.shaft_geometry(0.008 * layout.scale)
    node["attitude/normal"].set_object(normal, meshes.opaque(meshes.NORMAL_COLOR))
    node["attitude/normal"].set_transform(
        meshes.transform(np.eye(3), np.zeros(3), (1.0, 1.0, layout.sphere_radius))
    )
