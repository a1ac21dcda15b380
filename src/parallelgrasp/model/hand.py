"""What a hand is to the toolkit: its fingers, actuators and :class:`HandModel`."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .couplings import Coordinates, Coupling, independent_coordinates


def ik_box_problem(
    joints: Sequence[str],
    lower: Sequence[float],
    upper: Sequence[float],
    limit_lower: Sequence[float] | None = None,
    limit_upper: Sequence[float] | None = None,
) -> str | None:
    """Why a finger's assembly-mode box ``[ik_lower, ik_upper]`` is empty; None when it is not.

    Args:
        joints: the finger's joint names.
        lower: the box's lower bounds, one a joint [rad].
        upper: its upper bounds [rad].
        limit_lower: the joints' lower limits, when known (the box must meet the limits).
        limit_upper: the joints' upper limits.
    """
    for name, low, high in zip(joints, lower, upper, strict=True):
        if low > high:
            return f"ik_lower {low:g} is above ik_upper {high:g} for joint {name!r}"
    if limit_lower is None or limit_upper is None:
        return None
    for name, low, high, a, b in zip(joints, lower, upper, limit_lower, limit_upper, strict=True):
        if max(low, a) > min(high, b):
            return (
                f"the ik box [{low:g}, {high:g}] of joint {name!r} misses its joint limits "
                f"[{a:g}, {b:g}]: no pose is in the assembly mode"
            )
    return None


@dataclass(frozen=True)
class Finger:
    """One finger: its joints (base to tip), fingertip frame and the object's contact frame.

    ``ik_lower``/``ik_upper`` bound the finger's assembly mode (the branch of its inverse
    kinematics that grasps), ``ik_seed`` is where the numeric IK starts inside it.
    """

    name: str
    joint_names: tuple[str, ...]
    tip_frame: str
    contact_frame: str
    ik_seed: tuple[float, ...]
    ik_lower: tuple[float, ...]
    ik_upper: tuple[float, ...]


@dataclass(frozen=True)
class Actuator:
    """One actuator and the joints it drives: ``tau_joint = reduction * effort``.

    ``pull_only``: a cable (effort >= 0) or not (a motor, a gear coupling); None: a cable when
    it couples two joints or more.
    """

    name: str
    joint_indices: tuple[int, ...]
    reductions: tuple[float, ...]
    pull_only: bool | None = None

    @property
    def is_cable(self) -> bool:
        """True for a pulling cable (by default: an actuator coupling two or more joints)."""
        if self.pull_only is not None:
            return self.pull_only
        return len(self.joint_indices) > 1


@dataclass(frozen=True, eq=False)
class HandModel:
    """A hand read from URDF: the Pinocchio model and what the parallel-robot view needs.

    Joint arrays are finger-major, shape ``(m,)``: finger 1 joints 1..s, then finger 2, ...

    Attributes:
        name: the URDF robot name.
        source: where the model came from (a path or ``"<urdf text>"``).
        urdf: the URDF text.
        model: the ``pinocchio.Model`` (fingers and the object's free joint).
        fingers: the fingers, in order.
        joint_names: ``(m,)`` finger joint names.
        q_indices: ``(m,)`` index of each finger joint in Pinocchio's q (not v: the object's
            free joint may come first, with 7 coordinates but 6 velocities).
        lower, upper: ``(m,)`` joint limits [rad].
        stiffness: ``(m,)`` spring constants K [torque/rad]; ``c_tau = -K (theta - delta)``.
        rest_angles: ``(m,)`` spring rest angles delta [rad].
        actuators: the actuators from the URDF transmissions.
        friction: Coulomb friction coefficient mu at every contact.
        contact_points: ``(n, 3)`` contact points in the object frame.
        base_points: ``(n, 3)`` first-joint origins of the fingers, palm frame.
        tip_frame_ids: ``(n,)`` Pinocchio frame ids of the fingertips.
        object_joint: name of the object's floating joint.
        parameters: the xacro args the model was generated with (empty for plain URDF).
        home_pose: ``(6,)`` ``PX PY PZ YAW PITCH ROLL`` of the home grasp, palm frame; None:
            the paper's ``(0, 0, 1.15, 0, 0, 0)``.
        torque_limit: limit on |actuation torque| the hand declares (a sidecar, or its URDF
            effort limits): one number for every actuator, or a tuple, one an actuator (in
            the order of ``actuators``) where they differ; None for none.
        weight: ``(3,)`` the object's weight in the palm frame [N]; None: the paper's unit
            load ``(0, 0, -1)``.
        contact_model: ``"point"`` or ``"soft"``, the hand's default; torsional_friction its
            gamma [length].
        package_dirs: folders holding the packages of ``package://`` mesh URIs.
        description: where the hand comes from (one line; empty for the project's models).
        couplings: the position couplings of finger joints, each follower to its independent
            leader (:mod:`.couplings`); empty: every joint is a coordinate.
        contact_normals: ``(n, 3)`` unit inward surface normal at each contact, object frame
            (from the object's geometry, computed once at load); None: radial, ``-c~_k /
            |c~_k|`` (a sphere about the object's centre, the paper's hand).
        pad_radii: ``(n,)`` fingertip pad radii r_k [length]: ``contact_points`` are then the
            pad centres, ``r_k`` out of the surface along the normal; None: no pads.
        object_summary: one line on the object (its shape or mesh, mass, and how far each
            contact was moved onto a mesh's surface); empty for the project's models.
    """

    name: str
    source: str
    urdf: str
    model: object
    fingers: tuple[Finger, ...]
    joint_names: tuple[str, ...]
    q_indices: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    stiffness: np.ndarray
    rest_angles: np.ndarray
    actuators: tuple[Actuator, ...]
    friction: float
    contact_points: np.ndarray
    base_points: np.ndarray
    tip_frame_ids: np.ndarray
    object_joint: str
    parameters: Mapping[str, str] = field(default_factory=dict)
    home_pose: tuple[float, ...] | None = None
    torque_limit: float | tuple[float, ...] | None = None
    weight: tuple[float, ...] | None = None
    contact_model: str = "point"
    torsional_friction: float = 0.0
    package_dirs: tuple[str, ...] = ()
    description: str = ""
    couplings: tuple[Coupling, ...] = ()
    contact_normals: np.ndarray | None = None
    pad_radii: np.ndarray | None = None
    object_summary: str = ""

    @property
    def surface_normals(self) -> np.ndarray:
        """``(n, 3)`` unit inward normal at each contact, object frame."""
        if self.contact_normals is not None:
            return self.contact_normals
        return -self.contact_points / np.linalg.norm(self.contact_points, axis=1, keepdims=True)

    @property
    def pads(self) -> np.ndarray:
        """``(n,)`` fingertip pad radii r_k [length] (zeros without pads)."""
        if self.pad_radii is None:
            return np.zeros(self.finger_count)
        return self.pad_radii

    @property
    def surface_points(self) -> np.ndarray:
        """``(n, 3)`` the contacts on the object's surface, object frame: ``c~_k + r_k n~_k``.

        ``c~_k`` the pad centre, ``n~_k`` the inward normal: the pad touches one radius from its
        centre toward the object.
        """
        return self.contact_points + self.pads[:, None] * self.surface_normals

    @property
    def radial_normals(self) -> bool:
        """True when every normal points to the centre and there are no pads.

        Then the contact frame at a pose is the one the centre gives, ``(p - c_k) / |p - c_k|``
        (the paper's formula, used for these hands to the last bit).
        """
        return _radial_normals(self)

    @property
    def coordinates(self) -> Coordinates:
        """The independent coordinates, ``theta = E u + c`` (E the identity without couplings)."""
        return _coordinates(self)

    @property
    def coordinate_count(self) -> int:
        """Number of independent joint coordinates u (m without couplings)."""
        return self.coordinates.count

    @property
    def finger_count(self) -> int:
        """Number of fingers n."""
        return len(self.fingers)

    @property
    def joint_count(self) -> int:
        """Number of finger joints m."""
        return len(self.joint_names)

    @property
    def finger_joint_counts(self) -> tuple[int, ...]:
        """``(n,)`` joints s_k of each finger."""
        return tuple(len(f.joint_names) for f in self.fingers)

    @property
    def uniform_joints(self) -> int | None:
        """Joints a finger when every finger has the same number s, else None."""
        counts = set(self.finger_joint_counts)
        return counts.pop() if len(counts) == 1 else None

    @property
    def joints_per_finger(self) -> int:
        """Joints per finger s, for a hand whose fingers all have the same number.

        Raises:
            ModelError: the fingers have different joint counts (use
                :attr:`finger_joint_counts`).
        """
        s = self.uniform_joints
        if s is None:
            from ..errors import ModelError

            counts = "+".join(str(c) for c in self.finger_joint_counts)
            raise ModelError(self.source, f"fingers of {counts} joints: no one joint count")
        return s

    @property
    def max_joints(self) -> int:
        """The most joints of any finger (the padded width of per-finger Jacobian arrays)."""
        return max(self.finger_joint_counts)

    @property
    def finger_columns(self) -> tuple[np.ndarray, ...]:
        """Per finger, the indices of its joints in the finger-major joint arrays ``(m,)``."""
        ends = np.cumsum((0,) + self.finger_joint_counts)
        return tuple(np.arange(a, b) for a, b in zip(ends[:-1], ends[1:], strict=True))

    def finger_groups(self) -> tuple[tuple[tuple[int, ...], HandModel], ...]:
        """The fingers grouped by joint count: ``((finger indices, sub-hand), ...)``.

        Each sub-hand holds only its fingers (same Pinocchio model, joints, limits, fingertip
        frames and contacts of those fingers) so that code written for one joint count per
        finger runs on it; a hand of one joint count is its own single group. Cached.
        """
        return _finger_groups(self)

    def coupling_matrix(self, ratio: float | None = None) -> np.ndarray:
        """Joint torques from actuator efforts, ``a_tau = C @ effort``.

        Args:
            ratio: when given, every cable's transmission ratio: the reduction of each further
                joint of a cable becomes ``ratio`` times the reduction of its first joint.

        Returns:
            ``(m, n_act)`` matrix C.
        """
        matrix = np.zeros((self.joint_count, len(self.actuators)))
        for column, actuator in enumerate(self.actuators):
            reductions = list(actuator.reductions)
            if ratio is not None and actuator.is_cable and len(reductions) > 1:
                reductions = [reductions[0]] + [ratio * reductions[0]] * (len(reductions) - 1)
            matrix[list(actuator.joint_indices), column] = reductions
        return matrix

    @property
    def transmission_ratio(self) -> float:
        """The cable ratio r = r_3 / r_2 of the first cable (1.0 when there is no cable)."""
        for actuator in self.actuators:
            if actuator.is_cable and len(actuator.reductions) > 1:
                return actuator.reductions[1] / actuator.reductions[0]
        return 1.0

    def configuration(self, joint_angles: np.ndarray, object_pose: np.ndarray | None = None):
        """Pinocchio's q from finger joint angles ``(m,)`` and an optional object pose.

        Args:
            joint_angles: ``(m,)`` finger joint angles [rad].
            object_pose: ``(7,)`` ``[x, y, z, qx, qy, qz, qw]`` of the object in the palm frame.
        """
        import pinocchio as pin

        q = pin.neutral(self.model)
        q[self.q_indices] = joint_angles
        if object_pose is not None:
            joint_id = self.model.getJointId(self.object_joint)
            start = self.model.idx_qs[joint_id]
            q[start : start + 7] = object_pose
        return q


@functools.lru_cache(maxsize=32)
def _coordinates(hand: HandModel) -> Coordinates:
    return independent_coordinates(hand.joint_names, hand.couplings)


@functools.lru_cache(maxsize=32)
def _radial_normals(hand: HandModel) -> bool:
    if np.any(hand.pads != 0):
        return False
    if hand.contact_normals is None:
        return True
    radial = -hand.contact_points / np.linalg.norm(hand.contact_points, axis=1, keepdims=True)
    return bool(np.abs(hand.contact_normals - radial).max() <= 1e-12)


@functools.lru_cache(maxsize=32)
def _finger_groups(hand: HandModel) -> tuple[tuple[tuple[int, ...], HandModel], ...]:
    counts = hand.finger_joint_counts
    if len(set(counts)) == 1:
        groups = ((tuple(range(len(counts))), hand),)
    else:
        groups = []
        for s in sorted(set(counts), reverse=True):
            fingers = tuple(k for k, c in enumerate(counts) if c == s)
            joints = np.concatenate([hand.finger_columns[k] for k in fingers])
            sub = dataclasses.replace(
                hand,
                fingers=tuple(hand.fingers[k] for k in fingers),
                joint_names=tuple(hand.joint_names[j] for j in joints),
                q_indices=hand.q_indices[joints],
                lower=hand.lower[joints],
                upper=hand.upper[joints],
                stiffness=hand.stiffness[joints],
                rest_angles=hand.rest_angles[joints],
                actuators=(),
                couplings=(),
                contact_points=hand.contact_points[list(fingers)],
                contact_normals=hand.surface_normals[list(fingers)],
                pad_radii=hand.pads[list(fingers)],
                base_points=hand.base_points[list(fingers)],
                tip_frame_ids=hand.tip_frame_ids[list(fingers)],
                torque_limit=None,
            )
            groups.append((fingers, sub))
        groups = tuple(groups)
    return groups
