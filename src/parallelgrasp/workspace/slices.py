"""Workspace slices (Sec. III.A): the pose grids of the paper's two slices and their defaults."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInput
from ..kinematics import (
    joint_reach,
    rotation_matrices,
)
from ..model import HandModel

SLICES = ("orientation", "position")
# Samples per swept axis at which the feasible percentage has converged to within 0.3 points
# (benchmarks/convergence.py prints the study).
DEFAULT_RESOLUTION = {"orientation": 181, "position": 61}
PAPER_Z = 1.15
HALF_PI = 0.5 * np.pi


@dataclass(frozen=True)
class WorkspaceSlice:
    """A grid of object poses.

    Attributes:
        name: ``"orientation"`` or ``"position"``.
        poses: ``(N, 6)`` ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad].
        grid_shape: samples per swept axis; ``N = prod(grid_shape)``.
        axes: per axis name the swept values ``(k,)``, palm frame [rad or model length], in
            ``grid_shape`` order.
    """

    name: str
    poses: np.ndarray
    grid_shape: tuple[int, ...]
    axes: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def sample_count(self) -> int:
        """Number of poses N."""
        return len(self.poses)


def _check_resolution(resolution: int) -> int:
    if int(resolution) != resolution or resolution < 2:
        raise InvalidInput("resolution", f"need an integer >= 2 samples per axis, got {resolution}")
    return int(resolution)


def _check_range(name: str, bounds: Sequence[float]) -> tuple[float, float]:
    values = np.asarray(bounds, dtype=float)
    if values.shape != (2,) or not np.all(np.isfinite(values)):
        raise InvalidInput(name, f"expected two finite numbers LO HI, got {bounds}")
    if not values[0] < values[1]:
        raise InvalidInput(name, f"empty range [{values[0]:g}, {values[1]:g}]")
    return float(values[0]), float(values[1])


def home_pose(hand: HandModel) -> np.ndarray:
    """``(6,)`` the hand's home grasp ``PX PY PZ YAW PITCH ROLL``, palm frame [rad].

    The paper's ``(0, 0, 1.15, 0, 0, 0)`` for a hand that declares none.
    """
    if hand.home_pose is None:
        return np.array([0.0, 0.0, PAPER_Z, 0.0, 0.0, 0.0])
    return np.array(hand.home_pose, dtype=float)


def orientation_slice(
    resolution: int = DEFAULT_RESOLUTION["orientation"],
    z: float = PAPER_Z,
    pitch_range: Sequence[float] = (-HALF_PI, HALF_PI),
    roll_range: Sequence[float] = (-HALF_PI, HALF_PI),
    centre: Sequence[float] = (0.0, 0.0),
    yaw: float = 0.0,
) -> WorkspaceSlice:
    """The orientation slice: p = (x, y, z), a fixed yaw, pitch and roll swept, ends included.

    ``centre`` is (x, y) of the object's position, ``yaw`` its fixed yaw [rad]; the paper's
    slice has both 0.
    """
    resolution = _check_resolution(resolution)
    if not np.isfinite(z):
        raise InvalidInput("z", "not finite")
    pitch = np.linspace(*_check_range("pitch range", pitch_range), resolution)
    roll = np.linspace(*_check_range("roll range", roll_range), resolution)
    pp, rr = np.meshgrid(pitch, roll, indexing="ij")
    poses = np.zeros((resolution * resolution, 6))
    poses[:, :2] = centre
    poses[:, 2] = z
    poses[:, 3] = yaw
    poses[:, 4] = pp.reshape(-1)
    poses[:, 5] = rr.reshape(-1)
    return WorkspaceSlice(
        "orientation", poses, (resolution, resolution), {"pitch": pitch, "roll": roll}
    )


def home_rotation(hand: HandModel) -> np.ndarray:
    """``(3, 3)`` the home grasp's orientation R, palm from object (identity: the paper's hand)."""
    pose = home_pose(hand)
    return rotation_matrices(pose[3:4], pose[4:5], pose[5:6])[0]


def default_position_box(hand: HandModel) -> tuple[float, ...]:
    """A box ``(xlo, xhi, ylo, yhi, zlo, zhi)`` holding every reachable position.

    The orientation is the home grasp's R (R = I for the paper's hand).

    Each contact must lie within the finger's reach (the sum of its link lengths) of the
    finger's base, so p lies in the ball of that radius about ``a_k - R c~_k``; the box is
    the intersection of those balls' bounding boxes, cut at the palm plane.
    """
    reach = joint_reach(hand)[0][:, :1]  # chain length from each finger's first joint
    contacts = hand.contact_points @ home_rotation(hand).T
    centres = hand.base_points - contacts
    lower = (centres - reach).max(axis=0)
    upper = (centres + reach).min(axis=0)
    lower[2] = max(lower[2], -contacts[:, 2].min())
    return (lower[0], upper[0], lower[1], upper[1], lower[2], upper[2])


def position_slice(
    hand: HandModel,
    resolution: int = DEFAULT_RESOLUTION["position"],
    box: Sequence[float] | None = None,
) -> WorkspaceSlice:
    """The position slice: p on a ``resolution^3`` grid over ``box``, home orientation.

    The home orientation of the paper's hand is R = I.
    """
    resolution = _check_resolution(resolution)
    box = default_position_box(hand) if box is None else box
    if len(box) != 6:
        raise InvalidInput("box", f"expected XLO XHI YLO YHI ZLO ZHI, got {len(box)} values")
    axes = {
        name: np.linspace(*_check_range(f"box {name}", box[2 * i : 2 * i + 2]), resolution)
        for i, name in enumerate("xyz")
    }
    grid = np.stack(np.meshgrid(axes["x"], axes["y"], axes["z"], indexing="ij"), axis=-1)
    poses = np.zeros((resolution**3, 6))
    poses[:, :3] = grid.reshape(-1, 3)
    poses[:, 3:] = home_pose(hand)[3:]
    return WorkspaceSlice("position", poses, (resolution,) * 3, axes)


def make_slice(
    hand: HandModel, name: str, resolution: int | None = None, **options
) -> WorkspaceSlice:
    """Build the named slice with its default resolution unless one is given.

    The orientation slice is taken at the hand's home position and yaw (``z`` from the home
    pose when not given or None).
    """
    if name not in SLICES:
        raise InvalidInput("slice", f"expected one of {', '.join(SLICES)}, got {name!r}")
    resolution = DEFAULT_RESOLUTION[name] if resolution is None else resolution
    if name == "orientation":
        home = home_pose(hand)
        if options.get("z") is None:
            options["z"] = home[2]
        options.setdefault("centre", tuple(home[:2]))
        options.setdefault("yaw", float(home[3]))
        return orientation_slice(resolution, **options)
    return position_slice(hand, resolution, **options)
