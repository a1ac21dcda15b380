"""Workspace slices (Sec. III.A): pose grids, the kinematic workspace and the feasible one."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidInput
from .kinematics import (
    IKSolution,
    inverse_kinematics,
    joint_reach,
    poses_to_transforms,
    resolve_method,
    rotation_matrices,
)
from .model import HandModel
from .screws import closed_form_screws, finger_jacobians, screws_from_jacobians
from .statics import (
    PAPER_LOAD,
    Design,
    Load,
    LoadBox,
    RobustFeasibility,
    StaticsResult,
    hand_design,
    robust_feasibility,
    solve_statics,
)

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
        axes: the swept values per axis name, in ``grid_shape`` order.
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
    """``(6,)`` the hand's home grasp ``PX PY PZ YAW PITCH ROLL``.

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
    """``(3, 3)`` the home grasp's orientation R (the identity for the paper's hand)."""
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


@dataclass(frozen=True)
class Grasps:
    """Reachable grasps of a slice with their screws (the input of statics and design search).

    Attributes:
        indices: ``(N,)`` indices into the slice's poses of the kinematic workspace.
        positions: ``(N, 3)``, rotations ``(N, 3, 3)``: object poses, palm frame.
        joint_angles: ``(N, m)`` [rad].
        contact_points: ``(N, n, 3)``, palm frame.
        screws: ``(N, 6, m)`` J^T, moments about the palm origin; None unless every finger
            has three joints.
        jacobians: ``(N, n, 6, s)`` fingertip Jacobians, linear then angular rows, palm axes.
    """

    indices: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray
    joint_angles: np.ndarray
    contact_points: np.ndarray
    screws: np.ndarray | None
    jacobians: np.ndarray

    def rows(self, rows: np.ndarray) -> Grasps:
        """Some of the grasps."""
        return Grasps(
            self.indices[rows],
            self.positions[rows],
            self.rotations[rows],
            self.joint_angles[rows],
            self.contact_points[rows],
            None if self.screws is None else self.screws[rows],
            self.jacobians[rows],
        )


def grasp_jacobians(
    hand: HandModel,
    joint_angles: np.ndarray,
    method: str,
    jacobians: np.ndarray | None = None,
    tips: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Fingertip Jacobians ``(N, n, 6, s)`` and screws J^T ``(N, 6, m)`` of grasps.

    ``method`` ``"pinocchio"`` derives both from Pinocchio's frame Jacobians (``jacobians``
    and fingertips ``(N, n, 3)`` when the IK has them: its contact points, within its
    tolerance); ``"closed_form"`` uses the U-R-S Jacobians and eq. (12). The screws are None
    unless every finger has three joints (a joint a screw).
    """
    s = hand.joints_per_finger
    if not len(joint_angles):
        return np.zeros((0, hand.finger_count, 6, s)), (
            np.zeros((0, 6, hand.joint_count)) if s == 3 else None
        )
    if method == "pinocchio":
        if jacobians is None or tips is None:
            jacobians, tips = finger_jacobians(hand, joint_angles, method)
        if s != 3:
            return jacobians, None
        return jacobians, screws_from_jacobians(jacobians[:, :, :3], tips)[0]
    jacobians, _ = finger_jacobians(hand, joint_angles, method)
    return jacobians, closed_form_screws(hand, joint_angles)[0]


WARM_STRIDE = 16  # a grid slab in this many is solved cold; the others are warm-started
WARM_MINIMUM = 4096  # poses of a slice from which map_workspace warm-starts the numeric IK


def grid_neighbours(grid_shape: Sequence[int], stride: int = WARM_STRIDE) -> np.ndarray:
    """``(N,)`` for each sample of a C-ordered grid the sample whose IK warm-starts its own.

    Along the first axis one slab in ``stride`` is solved cold (-1); every other slab takes
    its neighbour toward the nearest such slab, so the IK runs in about ``stride / 2`` waves
    of many poses rather than one wave a slab.
    """
    shape = tuple(int(v) for v in grid_shape)
    slab = np.arange(shape[0])
    seeds = np.arange(min(stride // 2, shape[0] - 1), shape[0], stride)
    nearest = seeds[np.argmin(np.abs(slab[:, None] - seeds[None, :]), axis=1)]
    previous = np.where(nearest > slab, slab + 1, slab - 1)
    previous[slab == nearest] = -1
    index = np.arange(int(np.prod(shape))).reshape(shape)
    neighbours = np.where(
        previous[:, None] >= 0, index[np.maximum(previous, 0)].reshape(shape[0], -1), -1
    )
    return neighbours.reshape(-1)


def reachable_grasps(
    hand: HandModel,
    poses: np.ndarray,
    method: str = "closed_form",
    joint_limits: bool = True,
    grid_shape: Sequence[int] | None = None,
) -> tuple[IKSolution, Grasps]:
    """IK over every pose, then the screws of the reachable ones.

    Args:
        hand: the hand.
        poses: ``(N, 6)`` object poses.
        method: ``"closed_form"``, ``"pinocchio"`` or ``"auto"`` for the IK and the screws.
        joint_limits: see :func:`parallelgrasp.kinematics.inverse_kinematics`.
        grid_shape: the poses form this C-ordered grid: the numeric IK warm-starts each pose
            from its predecessor along the first axis.
    """
    method = resolve_method(hand, method)
    positions, rotations = poses_to_transforms(poses)
    neighbours = None
    if grid_shape is not None and method == "pinocchio":
        if int(np.prod(grid_shape)) != len(positions):
            raise InvalidInput("grid_shape", f"{tuple(grid_shape)} does not hold {len(poses)}")
        neighbours = grid_neighbours(grid_shape)
    ik = inverse_kinematics(
        hand, positions, rotations, method=method, joint_limits=joint_limits,
        neighbours=neighbours,
    )  # fmt: skip
    indices = np.flatnonzero(ik.reachable)
    angles = ik.joint_angles[indices]
    known = ik.jacobians[indices] if ik.jacobians is not None else None
    jacobians, screws = grasp_jacobians(hand, angles, method, known, ik.contact_points[indices])
    return ik, Grasps(
        indices,
        positions[indices],
        rotations[indices],
        angles,
        ik.contact_points[indices],
        screws,
        jacobians,
    )


@dataclass(frozen=True)
class WorkspaceResult:
    """Kinematic and feasible workspace of a slice.

    Attributes:
        slice: the pose grid.
        kinematic: ``(N,)`` the IK has a solution (kinematic workspace).
        feasible: ``(N,)`` a grasp in static equilibrium with pulling cables and every force in
            its friction cone (feasible workspace); with a load box, for every load of the box.
        singular: ``(N,)`` reachable but singular (det J_a^T ~ 0).
        max_actuation_torque: ``(N,)`` max |actuation torque|; NaN outside the kinematic set.
        grasps: the reachable grasps; ``statics`` their solution (rows follow ``grasps.indices``).
        design, load, method, joint_limits: what was used (the actuation, contact model and
            torque limit are the statics').
        seconds: wall time of the computation.
        robust: with a load box, which grasps hold every load of it (rows follow
            ``grasps.indices``); None for the nominal load only.
        nominal_feasible: ``(N,)`` feasible under the nominal load (``feasible`` without a box).
    """

    slice: WorkspaceSlice
    kinematic: np.ndarray
    feasible: np.ndarray
    singular: np.ndarray
    max_actuation_torque: np.ndarray
    grasps: Grasps
    statics: StaticsResult
    design: Design
    load: Load
    method: str
    joint_limits: bool
    seconds: float
    robust: RobustFeasibility | None = None
    nominal_feasible: np.ndarray | None = None

    @property
    def load_box(self) -> LoadBox | None:
        """The box of loads the feasible set holds, None for the nominal load only."""
        return None if self.robust is None else self.robust.box

    @property
    def actuation(self) -> str:
        """``"cable"`` or ``"full"``, as the statics were solved."""
        return self.statics.actuation

    @property
    def torque_limit(self) -> float | None:
        """The per-actuator torque limit of the statics, None for none."""
        return self.statics.torque_limit

    @property
    def contact_model(self) -> str:
        """``"point"`` or ``"soft"``, as the statics were solved."""
        return self.statics.contact_model.name

    @property
    def kinematic_count(self) -> int:
        """Poses in the kinematic workspace."""
        return int(self.kinematic.sum())

    @property
    def feasible_count(self) -> int:
        """Poses in the feasible workspace."""
        return int(self.feasible.sum())

    @property
    def feasible_percent(self) -> float:
        """Feasible / kinematic x 100 (0 when the kinematic workspace is empty)."""
        return 100.0 * self.feasible_count / self.kinematic_count if self.kinematic_count else 0.0

    def parameters(self) -> dict[str, object]:
        """Every value the map used."""
        return {
            **self.design.describe(),
            "load": [float(v) for v in self.load.wrench],
            "load_point": self.load.point,
            "method": self.method,
            "joint_limits": "model" if self.joint_limits else "ignored (paper: real IK only)",
            "actuation": self.actuation,
            "torque_limit": self.torque_limit,
            "contact_model": self.contact_model,
            "torsional_friction": self.statics.contact_model.torsional_friction,
            "solver": self.statics.solver,
        }

    def summary(self) -> dict[str, object]:
        """The JSON summary of ``parallelgrasp workspace``."""
        torque = self.max_actuation_torque[self.feasible]
        return {
            "slice": self.slice.name,
            "grid_shape": list(self.slice.grid_shape),
            "sample_count": self.slice.sample_count,
            "kinematic_count": self.kinematic_count,
            "feasible_count": self.feasible_count,
            "feasible_percent": self.feasible_percent,
            "singular_count": int(self.singular.sum()),
            "limit_blocked_count": int(self.statics.limit_blocks.sum()),
            "contact_model": self.contact_model,
            "actuation": self.actuation,
            "max_actuation_torque": {
                "min": float(torque.min()) if torque.size else None,
                "max": float(torque.max()) if torque.size else None,
            },
            "parameters": self.parameters(),
            "seconds": self.seconds,
        } | self._box_summary()

    def _box_summary(self) -> dict[str, object]:
        if self.robust is None:
            return {}
        nominal = int(self.nominal_feasible.sum())
        return {
            "load_box": {
                **self.robust.describe(self.load),
                "nominal_feasible_count": nominal,
                "nominal_feasible_percent": (
                    100.0 * nominal / self.kinematic_count if self.kinematic_count else 0.0
                ),
            }
        }


def map_workspace(
    hand: HandModel,
    workspace_slice: WorkspaceSlice,
    design: Design | None = None,
    load: Load = PAPER_LOAD,
    method: str = "closed_form",
    grasps: Grasps | None = None,
    joint_limits: bool = True,
    actuation: str = "cable",
    torque_limit: float | None = None,
    contact: str = "point",
    torsional_friction: float = 0.0,
    load_box: LoadBox | None = None,
) -> WorkspaceResult:
    """Kinematic and feasible workspace of a slice.

    Args:
        hand: the hand.
        workspace_slice: the pose grid.
        design: springs, ratio, mu (the model's when omitted).
        load: external wrench.
        method: ``"closed_form"`` (eqs. 9-12), ``"pinocchio"`` (numeric IK, frame Jacobians)
            or ``"auto"`` (the closed form where the hand has one); the result holds the
            resolved name.
        grasps: reachable grasps of this slice computed before (re-used, e.g. across designs).
        joint_limits: the kinematic workspace respects the model's joint limits; ``False`` is
            the paper's definition (every real IK solution in the assembly mode).
        actuation: ``"cable"`` (the model's transmissions) or ``"full"`` (a motor a joint).
        torque_limit: per-actuator limit on |actuation torque| [torque]; None for none.
        contact: ``"point"`` or ``"soft"``.
        torsional_friction: a soft finger's gamma [length].
        load_box: half-widths around ``load`` (in its reading); a grasp is feasible only if
            it holds every load of the box (:func:`parallelgrasp.statics.robust_feasibility`).
    """
    started = time.perf_counter()
    method = resolve_method(hand, method)
    design = design or hand_design(hand)
    if grasps is None:
        # Warm starts pay once the waves are large; a small grid is solved cold at once.
        large = workspace_slice.sample_count >= WARM_MINIMUM
        _, grasps = reachable_grasps(
            hand, workspace_slice.poses, method, joint_limits,
            workspace_slice.grid_shape if large else None,
        )  # fmt: skip
    statics = solve_statics(
        hand,
        grasps.joint_angles,
        grasps.screws,
        grasps.positions,
        grasps.contact_points,
        design,
        load,
        actuation=actuation,
        contact=contact,
        torsional_friction=torsional_friction,
        torque_limit=torque_limit,
        jacobians=grasps.jacobians,
    )
    robust = None if load_box is None else robust_feasibility(statics, load_box)
    count = workspace_slice.sample_count
    kinematic = np.zeros(count, dtype=bool)
    kinematic[grasps.indices] = True
    nominal = np.zeros(count, dtype=bool)
    nominal[grasps.indices] = statics.feasible
    feasible = nominal.copy()
    if robust is not None:
        feasible[grasps.indices] = robust.feasible
    singular = np.zeros(count, dtype=bool)
    singular[grasps.indices] = statics.singular
    torque = np.full(count, np.nan)
    torque[grasps.indices] = statics.max_actuation_torque
    return WorkspaceResult(
        workspace_slice,
        kinematic,
        feasible,
        singular,
        torque,
        grasps,
        statics,
        design,
        load,
        method,
        joint_limits,
        time.perf_counter() - started,
        robust,
        nominal,
    )
