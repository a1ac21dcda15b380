"""Grasps along a manipulation: statics at every step, actuator coordinates, why a step fails.

A path is a sequence of object poses with, at each, the joint angles that hold it (from the
IK, or from the forward problem when the motors are played), the statics of that grasp
(:func:`parallelgrasp.statics.solve_statics`, the one grasp problem) and the actuator
coordinates ``s = T^T theta`` (:mod:`.conditions`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import contact_points as object_contacts
from ..kinematics import (
    euler_angles,
    inverse_kinematics,
    kinematic_failures,
    poses_to_transforms,
)
from ..model import HandModel
from ..statics import StaticsResult, limit_text, solve_statics
from ..workspace import grasp_jacobians
from .conditions import Conditions, actuator_coordinates, pose_distance

# The kinds of blocking region a step can be in, as messages name them.
KINEMATIC_BOUNDARY = "kinematic boundary"
SINGULAR = "singular configuration"
CABLE_SLACK = "cable slack"
OUT_OF_CONE = "force out of cone"
TORQUE_LIMIT = "torque limit"
NO_ACTUATION = "no admissible actuation"
NO_SOLUTION = "no forward solution"


def grasp_statics(
    hand: HandModel,
    joint_angles: np.ndarray,
    positions: np.ndarray,
    contact_points: np.ndarray,
    conditions: Conditions,
) -> StaticsResult:
    """Statics of N grasps, under the conditions of a manipulation.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` grasp joint angles [rad].
        positions: ``(N, 3)`` object positions, palm frame.
        contact_points: ``(N, n, 3)`` contact points, palm frame.
        conditions: resolved (:meth:`Conditions.for_hand`).
    """
    jacobians, screws = grasp_jacobians(hand, joint_angles, conditions.method)
    return solve_statics(
        hand,
        joint_angles,
        screws,
        positions,
        contact_points,
        conditions.design,
        conditions.load,
        jacobians=jacobians,
        **conditions.statics_options(),
    )


def statics_reasons(hand: HandModel, statics: StaticsResult, row: int) -> list[str]:
    """Why grasp ``row`` of ``statics`` is not feasible, each reason starting with its kind."""
    if statics.singular[row]:
        return [f"{SINGULAR}: the equilibrium equations are singular, no unique actuation"]
    if np.isnan(statics.efforts[row]).all():  # the conic solver found no admissible member
        if statics.limit_blocks[row]:
            limit = limit_text(statics.torque_limit)
            return [f"{TORQUE_LIMIT}: every admissible actuation exceeds {limit}"]
        return [f"{NO_ACTUATION}: equilibrium, cones and pulling cables cannot all be met"]
    reasons = []
    for k, finger in enumerate(hand.fingers):
        if not statics.cable_positive[row, k]:
            reasons.append(f"{CABLE_SLACK}: {finger.name}'s cable would have to push")
        if not statics.in_friction_cone[row, k]:
            reasons.append(f"{OUT_OF_CONE}: {finger.name}'s force leaves its friction cone")
    if statics.limit_blocks[row]:
        reasons.append(
            f"{TORQUE_LIMIT}: |actuation torque| {statics.max_actuation_torque[row]:.4g} above "
            f"{limit_text(statics.torque_limit)}"
        )
    return reasons


def limit_reasons(
    hand: HandModel, joint_angles: np.ndarray, contacts: np.ndarray, joint_limits: bool
) -> list[str]:
    """Kinematic-boundary reasons of one configuration ``(m,)`` with contacts ``(n, 3)``.

    The rule of :func:`parallelgrasp.kinematics.kinematic_failures` (the IK's own) on a
    configuration found another way (the forward problem): joint limits and fingertips above
    the palm plane.
    """
    beyond, below = kinematic_failures(hand, joint_angles[None], contacts[None])
    reasons = []
    for k, (finger, columns) in enumerate(zip(hand.fingers, hand.finger_columns, strict=True)):
        outside = beyond[0, columns]
        if joint_limits and outside.any():
            joints = ", ".join(finger.joint_names[j] for j in np.flatnonzero(outside))
            reasons.append(f"{KINEMATIC_BOUNDARY}: {finger.name} beyond the limits of {joints}")
        if below[0, k]:
            reasons.append(f"{KINEMATIC_BOUNDARY}: {finger.name}'s fingertip below the palm")
    return reasons


@dataclass(frozen=True)
class ManipulationPath:
    """Object poses one after the other, with what the motors do and whether the grasp holds.

    Rows are steps 0..K-1. Rows without a grasp (unreachable, or no forward solution) hold
    NaN and are not feasible.

    Attributes:
        poses: ``(K, 6)`` ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad].
        positions: ``(K, 3)``; rotations ``(K, 3, 3)``: palm from object.
        joint_angles: ``(K, m)`` [rad].
        contact_points: ``(K, n, 3)``, palm frame.
        actuator_names: ``(a,)`` the actuators, in the transmission's column order.
        actuator_positions: ``(K, a)`` actuator coordinates ``s = T^T theta`` [rad].
        actuator_efforts: ``(K, a)`` efforts e (``a_tau = T e``).
        actuation_torques: ``(K, a)`` torque each actuator puts on its first joint.
        friction_margin: ``(K,)`` the statics' friction margin (see
            :func:`parallelgrasp.statics.friction_margin`).
        max_torque: ``(K,)`` max |actuation torque|.
        feasible: ``(K,)`` a grasp that holds.
        reasons: per step why it is not feasible, each starting with its kind
            (``"cable slack: ..."``, ``"kinematic boundary: ..."``; empty when feasible).
        statics: the statics of the rows with a grasp (``None`` when none has one).
        statics_rows: ``(K,)`` row of each step in ``statics``, -1 without a grasp.
        step_lengths: ``(K - 1,)`` :func:`.conditions.pose_distance` of consecutive steps.
        step_bound: the bound every step keeps to [model length], in that metric.
        reached: the path reaches its goal with every step feasible.
        planner: how the poses were made (``"straight"``, ``"sampling"``, ``"map"``,
            ``"given"``, ``"actuators"``).
        blocked_by: when not reached, the message naming the blocking region.
        conditions: what the grasps were solved under.
        raw_length: a searched path's length before shortcutting (see :attr:`path_length`);
            ``None`` when the poses were not shortcut (straight, given, played, or a search
            with shortcutting off).
        search_attempts: what the search tried, one entry a round (``samples``, ``seed``,
            ``feasible``: the sampling roadmap's; ``resolution``: a map's), in order.
    """

    poses: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray
    joint_angles: np.ndarray
    contact_points: np.ndarray
    actuator_names: tuple[str, ...]
    actuator_positions: np.ndarray
    actuator_efforts: np.ndarray
    actuation_torques: np.ndarray
    friction_margin: np.ndarray
    max_torque: np.ndarray
    feasible: np.ndarray
    reasons: tuple[tuple[str, ...], ...]
    statics: StaticsResult | None
    statics_rows: np.ndarray
    step_lengths: np.ndarray
    step_bound: float
    reached: bool
    planner: str
    blocked_by: str | None
    conditions: Conditions
    raw_length: float | None = None
    search_attempts: tuple[dict[str, object], ...] = ()

    @property
    def count(self) -> int:
        """Number of poses K (K - 1 steps)."""
        return len(self.poses)

    @property
    def first_failure(self) -> int | None:
        """The first step that is not feasible, ``None`` when all are."""
        bad = np.flatnonzero(~self.feasible)
        return int(bad[0]) if bad.size else None

    @property
    def path_length(self) -> float:
        """The sum of the step lengths in :func:`.conditions.pose_distance` [model length].

        Steps without a grasp at either end are left out.
        """
        return float(np.nansum(self.step_lengths))

    def blocking_kinds(self) -> list[str]:
        """The kinds of blocking region met along the path, in order of first appearance."""
        kinds: list[str] = []
        for reasons in self.reasons:
            for reason in reasons:
                kind = reason.split(":", 1)[0]
                if kind not in kinds:
                    kinds.append(kind)
        return kinds


def assemble_path(
    hand: HandModel,
    positions: np.ndarray,
    rotations: np.ndarray,
    joint_angles: np.ndarray,
    unsolved: dict[int, list[str]],
    conditions: Conditions,
    *,
    poses: np.ndarray | None = None,
    planner: str = "given",
    step_bound: float | None = None,
    reached: bool | None = None,
    blocked_by: str | None = None,
    extra_reasons: dict[int, list[str]] | None = None,
) -> ManipulationPath:
    """A path from K configurations; ``unsolved`` maps the rows without a grasp to reasons.

    Args:
        hand: the hand.
        positions: ``(K, 3)`` object positions (NaN for unsolved rows).
        rotations: ``(K, 3, 3)`` object rotations (NaN for unsolved rows).
        joint_angles: ``(K, m)`` [rad] (NaN for unsolved rows).
        unsolved: row -> reasons for the rows without a grasp.
        conditions: resolved conditions.
        poses: ``(K, 6)`` the poses as given (their Euler angles); from R otherwise.
        planner: how the poses were made.
        step_bound: the bound the steps keep to; their largest length when omitted.
        reached: whether the goal is reached; every step feasible when omitted.
        blocked_by: the message when not reached.
        extra_reasons: row -> further kinematic reasons (a forward solution beyond a limit).
    """
    count = len(positions)
    solved = np.ones(count, dtype=bool)
    solved[list(unsolved)] = False
    if poses is None:
        poses = poses_of(positions, rotations, solved)
    grasps = step_statics(hand, positions, rotations, joint_angles, solved, conditions,
                          extra_reasons or {})  # fmt: skip
    reasons = tuple(grasps.reasons.get(i, tuple(unsolved.get(i, ()))) for i in range(count))
    lengths = step_lengths(hand, poses, solved)
    if step_bound is None:
        step_bound = float(np.nanmax(lengths)) if np.isfinite(lengths).any() else 0.0
    feasible = grasps.feasible
    actuation = conditions.actuators(hand)
    return ManipulationPath(
        poses=poses,
        positions=positions,
        rotations=rotations,
        joint_angles=joint_angles,
        contact_points=grasps.contacts,
        actuator_names=actuation.names,
        actuator_positions=actuator_coordinates(actuation, joint_angles),
        actuator_efforts=grasps.efforts,
        actuation_torques=grasps.torques,
        friction_margin=grasps.margin,
        max_torque=grasps.max_torque,
        feasible=feasible,
        reasons=reasons,
        statics=grasps.statics,
        statics_rows=grasps.rows,
        step_lengths=lengths,
        step_bound=float(step_bound),
        reached=bool(feasible.all() and count > 0) if reached is None else bool(reached),
        planner=planner,
        blocked_by=blocked_by,
        conditions=conditions,
    )


def poses_of(positions: np.ndarray, rotations: np.ndarray, solved: np.ndarray) -> np.ndarray:
    """``(K, 6)`` poses of positions ``(K, 3)`` and rotations ``(K, 3, 3)``; NaN unless solved."""
    poses = np.full((len(positions), 6), np.nan)
    rows = np.flatnonzero(solved)
    poses[rows, :3] = positions[rows]
    poses[rows, 3:] = euler_angles(rotations[rows]) if rows.size else np.zeros((0, 3))
    return poses


def step_lengths(hand: HandModel, poses: np.ndarray, solved: np.ndarray) -> np.ndarray:
    """``(K - 1,)`` :func:`.conditions.pose_distance` of consecutive poses, NaN beside unsolved."""
    lengths = np.full(max(len(poses) - 1, 0), np.nan)
    pairs = np.flatnonzero(solved[1:] & solved[:-1])
    if pairs.size:
        lengths[pairs] = pose_distance(hand, poses[pairs], poses[pairs + 1])
    return lengths


@dataclass
class StepStatics:
    """The statics of a path's solved steps, spread over all K steps (NaN, infeasible elsewhere).

    Attributes are as :class:`ManipulationPath`'s of the same names; ``rows`` is its
    ``statics_rows`` and ``reasons`` maps each solved step to why it fails.
    """

    contacts: np.ndarray
    efforts: np.ndarray
    torques: np.ndarray
    margin: np.ndarray
    max_torque: np.ndarray
    feasible: np.ndarray
    rows: np.ndarray
    reasons: dict[int, tuple[str, ...]]
    statics: StaticsResult | None = None

    @classmethod
    def empty(cls, hand: HandModel, count: int, actuators: int) -> StepStatics:
        """K steps without a grasp."""
        nan = np.full((count, actuators), np.nan)
        return cls(
            contacts=np.full((count, hand.finger_count, 3), np.nan),
            efforts=nan,
            torques=nan.copy(),
            margin=np.full(count, np.nan),
            max_torque=np.full(count, np.nan),
            feasible=np.zeros(count, dtype=bool),
            rows=np.full(count, -1),
            reasons={},
        )


def step_statics(
    hand: HandModel,
    positions: np.ndarray,
    rotations: np.ndarray,
    joint_angles: np.ndarray,
    solved: np.ndarray,
    conditions: Conditions,
    extra_reasons: dict[int, list[str]],
) -> StepStatics:
    """The statics of the ``solved`` steps ``(K,)`` of K configurations, and their reasons."""
    out = StepStatics.empty(hand, len(positions), conditions.actuators(hand).count)
    rows = np.flatnonzero(solved)
    if not rows.size:
        return out
    out.contacts[rows] = object_contacts(hand, positions[rows], rotations[rows])
    statics = grasp_statics(hand, joint_angles[rows], positions[rows], out.contacts[rows],
                            conditions)  # fmt: skip
    out.efforts[rows], out.torques[rows] = statics.efforts, statics.actuation_torques
    out.margin[rows], out.max_torque[rows] = statics.friction_margin, statics.max_actuation_torque
    out.rows[rows] = np.arange(rows.size)
    out.statics = statics
    for i, row in enumerate(rows):
        found = list(extra_reasons.get(int(row), [])) + statics_reasons(hand, statics, i)
        out.reasons[int(row)] = tuple(found)
        out.feasible[row] = bool(statics.feasible[i]) and not found
    return out


def evaluate_path(
    hand: HandModel,
    poses: object,
    conditions: Conditions | None = None,
    *,
    planner: str = "given",
    step_bound: float | None = None,
    reached: bool | None = None,
    blocked_by: str | None = None,
) -> ManipulationPath:
    """The grasps along given object poses ``(K, 6)``: IK, statics, actuator coordinates.

    Unreachable poses are steps without a grasp, their reason the IK's (kinematic boundary).
    """
    conditions = (conditions or Conditions()).for_hand(hand)
    positions, rotations = poses_to_transforms(poses)
    ik = inverse_kinematics(
        hand, positions, rotations, method=conditions.method,
        joint_limits=conditions.joint_limits,
    )  # fmt: skip
    names = tuple(f.name for f in hand.fingers)
    unsolved = {
        int(i): [f"{KINEMATIC_BOUNDARY}: {reason}" for reason in ik.failures(int(i), names)]
        for i in np.flatnonzero(~ik.reachable)
    }
    return assemble_path(
        hand,
        positions,
        rotations,
        ik.joint_angles,
        unsolved,
        conditions,
        poses=np.asarray(poses, dtype=float).reshape(-1, 6),
        planner=planner,
        step_bound=step_bound,
        reached=reached,
        blocked_by=blocked_by,
    )


def feasible_poses(hand: HandModel, poses: np.ndarray, conditions: Conditions) -> np.ndarray:
    """``(N,)`` which poses ``(N, 6)`` have a feasible grasp (batched IK and statics).

    The poses are ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad]; the result is a boolean
    mask, one entry per pose.
    """
    if not len(poses):
        return np.zeros(0, dtype=bool)
    positions, rotations = poses_to_transforms(poses)
    ik = inverse_kinematics(
        hand, positions, rotations, method=conditions.method,
        joint_limits=conditions.joint_limits,
    )  # fmt: skip
    feasible = np.zeros(len(poses), dtype=bool)
    rows = np.flatnonzero(ik.reachable)
    if rows.size:
        statics = grasp_statics(
            hand, ik.joint_angles[rows], positions[rows], ik.contact_points[rows], conditions
        )
        feasible[rows] = statics.feasible
    return feasible
