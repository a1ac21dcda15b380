"""Reachable grasps of a slice: the IK over its poses and the screws of the reachable ones."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..kinematics import (
    IKSolution,
    Mobility,
    finger_ranks,
    grasp_mobility,
    inverse_kinematics,
    poses_to_transforms,
    resolve_method,
)
from ..model import HandModel
from ..screws import closed_form_screws, finger_jacobians, screws_from_jacobians
from ..statics import PAPER_LOAD, Design, Load, StaticsResult, solve_statics
from .slices import home_pose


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

    def statics(
        self,
        hand: HandModel,
        design: Design | None = None,
        load: Load = PAPER_LOAD,
        **options: object,
    ) -> StaticsResult:
        """The statics of these grasps, by :func:`parallelgrasp.statics.solve_statics`.

        ``design`` and ``load`` default as there; ``options``: its ``actuation``, ``contact``
        (a :class:`~parallelgrasp.statics.ContactModel`), ``torque_limit`` and ``solver``.
        """
        return solve_statics(
            hand,
            self.joint_angles,
            self.screws,
            self.positions,
            self.contact_points,
            design,
            load,
            jacobians=self.jacobians,
            **options,
        )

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
    unless every finger has three joints (a joint a screw). ``s`` is the most joints of a
    finger; a shorter finger fills the first columns of its Jacobian.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` grasp joint angles [rad].
        method: ``"pinocchio"`` or ``"closed_form"``.
        jacobians: ``(N, n, 6, s)`` the IK's fingertip Jacobians, palm axes, when it has them.
        tips: ``(N, n, 3)`` the fingertips, palm frame, with ``jacobians``.
    """
    square = hand.uniform_joints == 3
    if not len(joint_angles):
        return np.zeros((0, hand.finger_count, 6, hand.max_joints)), (
            np.zeros((0, 6, hand.joint_count)) if square else None
        )
    if method == "pinocchio":
        if jacobians is None or tips is None:
            jacobians, tips = finger_jacobians(hand, joint_angles, method)
        if not square:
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
    of many poses rather than one wave a slab. The result holds indices into the grid (C order),
    one a sample.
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
        poses: ``(N, 6)`` object poses ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad].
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


def deficient_mobility(hand: HandModel) -> Mobility | None:
    """The mobility of the home grasp when the object has fewer than six DoF there, else None.

    Only a hand with a finger of rank below three can lack them (a finger whose joints move
    its fingertip in three directions reaches every nearby contact point unless singular), so
    the others return None without any IK: a finger's rank, not its joint count (three
    parallel joints make a planar finger of rank 2), or a hand with position couplings (fewer
    coordinates: Romeo's one is a structure). None too when the home grasp is out of reach.
    """
    if (finger_ranks(hand).ranks >= 3).all() and not hand.couplings:
        return None
    pose = home_pose(hand)
    positions, rotations = poses_to_transforms(pose[None])
    ik = inverse_kinematics(hand, positions, rotations, method="pinocchio")
    if not ik.reachable[0]:
        return None
    coordinates = hand.coordinates.matrix if hand.couplings else None
    mobility = grasp_mobility(
        ik.jacobians[0], hand.finger_joint_counts, ik.contact_points[0], positions[0],
        coordinates,
    )  # fmt: skip
    return mobility if mobility.object_dof < 6 else None
