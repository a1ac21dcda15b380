"""The configurations a page steps through: grasps of given poses or of a workspace slice."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from ..statics import Design, Load, StaticsResult
from ..workspace import WorkspaceResult, reachable_grasps


@dataclass(frozen=True)
class GraspSequence:
    """K configurations with their statics.

    Attributes:
        poses: ``(K, 6)`` ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad].
        positions: ``(K, 3)`` and rotations ``(K, 3, 3)``: object poses, palm frame.
        joint_angles: ``(K, m)`` [rad].
        contact_points: ``(K, n, 3)``, palm frame.
        statics: the statics of the K grasps.
        slice_indices: ``(K,)`` index of each pose in its workspace slice, -1 for a pose
            given to :meth:`GraspViewer.show`.
        margins: ``(K, 2)`` force and moment disturbance margins when shown, else None.
        stable: ``(K,)`` with actuator models: feasible and stable; else None.
        stability_margin: ``(K,)`` with actuator models: the smallest eigenvalue of the
            restricted stiffness, scaled coordinates (NaN where not feasible, inf where
            rigid); else None.
    """

    poses: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray
    joint_angles: np.ndarray
    contact_points: np.ndarray
    statics: StaticsResult
    slice_indices: np.ndarray
    margins: np.ndarray | None = None
    stable: np.ndarray | None = None
    stability_margin: np.ndarray | None = None

    @property
    def count(self) -> int:
        """Number of configurations K."""
        return len(self.poses)


def statics_rows(statics: StaticsResult, rows: np.ndarray) -> StaticsResult:
    """The statics of some rows (every per-grasp array indexed, scalars kept)."""
    return statics.rows(rows)


def pose_frames(
    hand: HandModel,
    poses: np.ndarray,
    method: str,
    joint_limits: bool,
    design: Design,
    load: Load,
    **statics_options: object,
) -> tuple[GraspSequence | None, list[str]]:
    """Grasps of poses ``(N, 6)``, or ``None`` and the reasons when one is unreachable.

    ``statics_options`` (actuation, contact, torque_limit) go to
    :func:`parallelgrasp.statics.solve_statics`.
    """
    ik, grasps = reachable_grasps(hand, poses, method, joint_limits)
    if not ik.reachable.all():
        names = tuple(f.name for f in hand.fingers)
        first = int(np.flatnonzero(~ik.reachable)[0])
        return None, ik.failures(first, names)
    statics = grasps.statics(hand, design, load, **statics_options)
    frames = GraspSequence(
        poses,
        grasps.positions,
        grasps.rotations,
        grasps.joint_angles,
        grasps.contact_points,
        statics,
        np.full(len(poses), -1),
    )
    return frames, []


def browse_indices(
    grid_shape: tuple[int, ...], kinematic: np.ndarray, max_frames: int
) -> np.ndarray:
    """Slice indices of at most ``max_frames`` reachable poses on a regular sub-grid.

    The sub-grid takes every s-th sample along each axis (s as small as the budget allows),
    placed so that it holds the grid's centre; the poses are ordered as a snake through the
    grid, so that consecutive configurations are one sub-grid step apart where the
    workspace allows.

    Args:
        grid_shape: samples per swept axis of the slice.
        kinematic: ``(N,)`` boolean, per pose of the slice (grid order): reachable.
        max_frames: the budget.

    Returns:
        ``(F,)`` indices into the slice, ``F <= max_frames``.
    """
    shape = np.array(grid_shape)
    coords = np.stack(np.unravel_index(np.arange(int(shape.prod())), grid_shape), axis=1)
    for stride in range(1, int(shape.max()) + 1):
        offset = ((shape - 1) // 2) % stride
        on = np.all((coords - offset) % stride == 0, axis=1) & kinematic
        if on.sum() <= max_frames:
            break
    indices = np.flatnonzero(on)
    steps = (coords[indices] - offset) // stride
    snake = steps.copy()
    for axis in range(1, steps.shape[1]):
        backwards = steps[:, :axis].sum(axis=1) % 2 == 1
        snake[backwards, axis] = -steps[backwards, axis]
    return indices[np.lexsort(snake.T[::-1])]


def workspace_frames(result: WorkspaceResult, indices: np.ndarray) -> GraspSequence:
    """The grasps of some reachable poses of a slice (by slice index)."""
    indices = np.asarray(indices, dtype=int).reshape(-1)
    count = result.slice.sample_count
    bad = indices[(indices < 0) | (indices >= count)]
    if bad.size:
        raise InvalidInput("frames", f"slice index {bad[0]} outside 0..{count - 1}")
    outside = indices[~result.kinematic[indices]]
    if outside.size:
        raise InvalidInput("frames", f"slice pose {outside[0]} is not reachable")
    if indices.size == 0:
        raise InvalidInput("frames", "no reachable pose to show")
    rows = np.searchsorted(result.grasps.indices, indices)
    grasps = result.grasps
    stable = margin = None
    if result.stability is not None:
        stable, margin = result.stable[indices], slice_stability_margin(result)[indices]
    return GraspSequence(
        result.slice.poses[indices],
        grasps.positions[rows],
        grasps.rotations[rows],
        grasps.joint_angles[rows],
        grasps.contact_points[rows],
        statics_rows(result.statics, rows),
        indices,
        stable=stable,
        stability_margin=margin,
    )


def slice_stability_margin(result: WorkspaceResult) -> np.ndarray:
    """``(N,)`` the stability margin of each slice pose: NaN where not feasible, inf rigid."""
    margin = np.full(result.slice.sample_count, np.nan)
    margin[result.stable_indices] = result.stability.margin
    return margin


def central_frame(result: WorkspaceResult, frames: GraspSequence) -> int:
    """The feasible configuration nearest the slice's centre (any, when none is feasible)."""
    shape = np.array(result.slice.grid_shape)
    coords = np.stack(np.unravel_index(frames.slice_indices, result.slice.grid_shape), axis=1)
    distance = np.linalg.norm((coords - (shape - 1) / 2) / shape, axis=1)
    # a normalised distance is at most sqrt(d)/2 < 10: feasible ones always come first
    distance = np.where(frames.statics.feasible, distance, distance + 10.0)
    return int(np.argmin(distance))


def path_frames(hand: HandModel, path) -> tuple[GraspSequence, np.ndarray]:
    """The grasps of a manipulation path's steps that have one, and those steps ``(K,)``.

    Raises:
        InvalidInput: no step has a grasp, or the path is of another hand.
    """
    rows = np.flatnonzero(path.statics_rows >= 0)
    if rows.size == 0:
        raise InvalidInput("path", "no step of the path has a grasp to show")
    if path.joint_angles.shape[1] != hand.joint_count:
        raise InvalidInput("path", "the path is of another hand")
    frames = GraspSequence(
        path.poses[rows],
        path.positions[rows],
        path.rotations[rows],
        path.joint_angles[rows],
        path.contact_points[rows],
        path.statics.rows(path.statics_rows[rows]),
        np.full(rows.size, -1),
    )
    return frames, rows
