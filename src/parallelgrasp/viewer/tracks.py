"""Per-configuration placements of the page's nodes, sent as meshcat's animation.

Keyframe k of every track is configuration k: the hand and object (through Pinocchio's meshcat
visualizer), the friction cones and force arrows, the workspace marker. The configuration a
page opens at is also set directly, so the scene is right before any control is touched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import HandModel
from . import meshes
from .scene import CONE_NODE, FORCE_NODE, Layout, cloud_points
from .sequence import GraspSequence

FRAMES_PER_SECOND = 4  # meshcat's "play" steps through this many configurations per second
MIN_FORCE = 1e-12
MAX_ARROW = 3.0  # arrows are clipped at this many force_length (forces blow up near singularities)


@dataclass(frozen=True)
class NodeTrack:
    """Placements of one node over K configurations (``None``: not animated).

    Attributes:
        path: the node, relative to the viewer's root.
        position: ``(K, 3)``, parent frame.
        quaternion: ``(K, 4)`` x, y, z, w.
        scale: ``(K, 3)``.
        visible: ``(K,)``.
    """

    path: str
    position: np.ndarray | None = None
    quaternion: np.ndarray | None = None
    scale: np.ndarray | None = None
    visible: np.ndarray | None = None


def force_scale(frames: GraspSequence, force_length: float) -> float:
    """Arrow length per unit force.

    The median force of the feasible configurations (of all, when none is feasible) is drawn
    ``force_length`` long.
    """
    magnitude = np.linalg.norm(frames.statics.fingertip_forces, axis=2)
    usable = np.isfinite(magnitude) & (magnitude > MIN_FORCE)
    feasible = usable & frames.statics.feasible[:, None]
    chosen = magnitude[feasible] if feasible.any() else magnitude[usable]
    reference = float(np.median(chosen)) if chosen.size else 1.0
    return force_length / reference


def contact_tracks(
    hand: HandModel, frames: GraspSequence, layout: Layout, scale: float
) -> list[NodeTrack]:
    """Cones and arrows of every finger; ``scale`` is the arrow length per unit force.

    A cone has its apex at the contact and opens along the outward normal, in the colour of
    the finger's cable (pulls / would push); an arrow ends at the contact and points along
    the fingertip force, in the colour of its cone test (inside / outside), its length
    clipped at ``MAX_ARROW`` reference lengths. Singular grasps have no arrows and neutral
    cones.
    """
    statics = frames.statics
    tracks = []
    for k, finger in enumerate(hand.fingers):
        cone, arrow = CONE_NODE.format(finger=finger.name), FORCE_NODE.format(finger=finger.name)
        contact = statics.contact_points[:, k]  # on the surface (a pad's centre is beyond)
        outward = -statics.contact_normals[:, k]
        pulls = statics.cable_positive[:, k] | statics.singular
        tracks += [
            NodeTrack(
                cone,
                position=contact,
                quaternion=meshes.quaternions_xyzw(meshes.frames_from_z(outward)),
            ),
            NodeTrack(f"{cone}/pull", visible=pulls),
            NodeTrack(f"{cone}/push", visible=~pulls),
        ]
        force = statics.fingertip_forces[:, k]
        magnitude = np.linalg.norm(force, axis=1)
        valid = np.isfinite(magnitude) & (magnitude > MIN_FORCE)
        tail = np.where(valid[:, None], -np.nan_to_num(force), outward)
        length = np.where(valid, scale * np.nan_to_num(magnitude), 0.0)
        length = np.minimum(length, MAX_ARROW * layout.force_length)
        # short arrows get a smaller head; never a zero scale (no rotation can be read back)
        head = np.clip(length / (1.5 * layout.head_length), 1e-3, 1.0)
        shaft = np.maximum(length - head * layout.head_length, 1e-4)
        inside = statics.in_friction_cone[:, k]
        tracks.append(
            NodeTrack(
                arrow,
                position=contact,
                quaternion=meshes.quaternions_xyzw(meshes.frames_from_z(tail)),
            )
        )
        for kind, shown in (("in", valid & inside), ("out", valid & ~inside)):
            tracks += [
                NodeTrack(f"{arrow}/{kind}", visible=shown),
                NodeTrack(f"{arrow}/{kind}/head", scale=np.repeat(head[:, None], 3, axis=1)),
                NodeTrack(
                    f"{arrow}/{kind}/shaft",
                    position=np.column_stack(
                        [np.zeros_like(head), np.zeros_like(head), head * layout.head_length]
                    ),
                    scale=np.column_stack([np.ones_like(shaft), np.ones_like(shaft), shaft]),
                ),
            ]
    return tracks


def workspace_tracks(slice_name: str, layout: Layout, frames: GraspSequence) -> list[NodeTrack]:
    """The marker of the current configuration in the cloud and the object's attitude."""
    points = cloud_points(slice_name, layout, frames.positions, frames.rotations)
    tracks = [NodeTrack("workspace/marker", position=points)]
    if slice_name == "orientation":
        centre = np.repeat(layout.sphere_centre[None], frames.count, axis=0)
        quaternion = meshes.quaternions_xyzw(frames.rotations)
        tracks.append(NodeTrack("workspace/attitude", position=centre, quaternion=quaternion))
    return tracks


def configurations(hand: HandModel, frames: GraspSequence) -> list[np.ndarray]:
    """Pinocchio's q of every configuration (finger joints and the object's free joint)."""
    quaternions = meshes.quaternions_xyzw(frames.rotations)  # Pinocchio's order too
    return [
        hand.configuration(
            frames.joint_angles[k], np.concatenate([frames.positions[k], quaternions[k]])
        )
        for k in range(frames.count)
    ]


def _matrix(track: NodeTrack, k: int) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    rotation = (
        np.eye(3)
        if track.quaternion is None
        else Rotation.from_quat(track.quaternion[k]).as_matrix()
    )
    position = np.zeros(3) if track.position is None else track.position[k]
    scale = (1.0, 1.0, 1.0) if track.scale is None else track.scale[k]
    return meshes.transform(rotation, position, scale)


def _values(values: np.ndarray) -> list:
    if values.dtype == bool:
        return [bool(v) for v in values]
    return np.asarray(values, dtype=float).tolist()


def send_frames(vis, pinocchio, hand: HandModel, frames: GraspSequence, tracks, start: int) -> None:
    """Send the configurations: the animation (with two or more), then ``start`` directly.

    Args:
        vis: the meshcat visualizer.
        pinocchio: Pinocchio's ``MeshcatVisualizer`` of the hand, drawing into ``vis``.
        hand: the hand.
        frames: the configurations.
        tracks: the :class:`NodeTrack` of the other nodes.
        start: the configuration set directly.
    """
    from meshcat.animation import Animation, AnimationClip, AnimationTrack

    qs = configurations(hand, frames)
    animation = Animation(default_framerate=FRAMES_PER_SECOND)
    if frames.count > 1:
        live = pinocchio.viewer
        try:
            for k, q in enumerate(qs):  # Pinocchio places the hand's visuals: keyframe k
                pinocchio.viewer = animation.at_frame(vis, k)
                pinocchio.display(q)
        finally:
            pinocchio.viewer = live
        keys = list(range(frames.count))
        for track in tracks:
            clip = animation.clips.setdefault(
                vis[track.path].path, AnimationClip(fps=FRAMES_PER_SECOND)
            )
            for name, kind, values in (
                ("position", "vector3", track.position),
                ("quaternion", "quaternion", track.quaternion),
                ("scale", "vector3", track.scale),
                ("visible", "bool", track.visible),
            ):
                if values is not None:
                    clip.tracks[name] = AnimationTrack(name, kind, keys, _values(values))
    vis.set_animation(animation, play=False)  # an empty one clears the page's animation
    pinocchio.display(qs[start])
    for track in tracks:
        node = vis[track.path]
        if track.position is not None or track.quaternion is not None or track.scale is not None:
            node.set_transform(_matrix(track, start))
        if track.visible is not None:
            node.set_property("visible", bool(track.visible[start]))
