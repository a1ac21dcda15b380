"""Which grasps of a slice the design search evaluates.

The sample is a sub-lattice of the slice's pose grid, every ``stride``-th sample along each
swept axis, so it is spread uniformly over the slice and is a subset of the whole slice's
kinematic grasps (with the default resolutions 181 and 61 and stride 3 the sub-lattice
keeps both ends of every axis). ``"third"`` keeps, of those, the poses in the sector of
angular width 2 pi / n around finger 1 (the paper's symmetry reduction):

* position slice (R = I): the sector of the azimuth of p. Rotating p by 2 pi / n about the
  palm normal and relabelling the fingers maps a grasp to a grasp with the same joint
  angles, load and forces rotated: the slice is symmetric and a sector stands for the
  whole in the continuum (on the Cartesian grid the sectors hold different lattice points).
* orientation slice (p on the axis, yaw 0): the sector of the azimuth of the normal
  ``R e_z`` of the contact plane. Rotating a grasp by 2 pi / n gives yaw 2 pi / n, off the
  slice, so the slice has no such symmetry: there the third is an approximation.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from ..workspace import Grasps, WorkspaceSlice

SAMPLES = ("whole", "third")
DEFAULT_STRIDE = 3


def lattice_mask(workspace_slice: WorkspaceSlice, stride: int) -> np.ndarray:
    """``(N,)`` True on the poses of the sub-lattice taking every ``stride``-th sample per axis."""
    if int(stride) != stride or stride < 1:
        raise InvalidInput("sample stride", f"need an integer >= 1, got {stride}")
    stride = int(stride)
    index = np.indices(workspace_slice.grid_shape).reshape(len(workspace_slice.grid_shape), -1)
    return np.all(index % stride == 0, axis=0)


def sector_mask(hand: HandModel, workspace_slice: WorkspaceSlice) -> np.ndarray:
    """``(N,)`` True where the pose lies in finger 1's sector of width 2 pi / n.

    The azimuth is that of p (position slice) or of the contact-plane normal ``R e_z``
    (orientation slice); poses on the axis (no azimuth) belong to the sector.
    """
    poses = workspace_slice.poses
    if workspace_slice.name == "position":
        x, y = poses[:, 0], poses[:, 1]
    else:
        yaw, pitch, roll = poses[:, 3], poses[:, 4], poses[:, 5]
        x = np.cos(yaw) * np.sin(pitch) * np.cos(roll) + np.sin(yaw) * np.sin(roll)
        y = np.sin(yaw) * np.sin(pitch) * np.cos(roll) - np.cos(yaw) * np.sin(roll)
    base = hand.base_points[0]
    half = np.pi / hand.finger_count
    relative = np.arctan2(y, x) - np.arctan2(base[1], base[0])
    relative = np.mod(relative + half, 2.0 * np.pi) - half  # in [-half, 2 pi - half)
    on_axis = np.hypot(x, y) <= 1e-12 * max(1.0, float(np.abs(poses[:, :3]).max()))
    return on_axis | (relative < half)


def sample_grasps(
    hand: HandModel,
    workspace_slice: WorkspaceSlice,
    grasps: Grasps,
    sample: str = "whole",
    stride: int = DEFAULT_STRIDE,
) -> Grasps:
    """The grasps of the slice's sample.

    Args:
        hand: the hand.
        workspace_slice: the slice.
        grasps: the slice's reachable grasps (from ``workspace.reachable_grasps``).
        sample: ``"whole"`` or ``"third"``.
        stride: keep every ``stride``-th sample along each swept axis.
    """
    if sample not in SAMPLES:
        raise InvalidInput("sample", f"expected one of {', '.join(SAMPLES)}, got {sample!r}")
    keep = lattice_mask(workspace_slice, stride)
    if sample == "third":
        keep &= sector_mask(hand, workspace_slice)
    rows = np.flatnonzero(keep[grasps.indices])
    return grasps.rows(rows)
