"""Finger chains through Pinocchio: fingertip positions, fingertip Jacobians and joint reach.

These work for any hand whose fingers are serial chains of one-degree-of-freedom joints.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..model import HandModel
from .poses import as_batch

LIMIT_SLACK = 1e-12  # [rad] rounding slack on joint limits and the palm plane


def joint_reach(hand: HandModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reach of each finger joint, whether it is revolute, and each finger's folded length.

    Returns:
        ``(n, s)`` (``s`` the most joints of a finger; a shorter finger's extra entries are 0
        and not revolute) the chain length from each joint's origin to the fingertip (the distance
        from a revolute joint's axis to the tip never exceeds it, so it bounds
        |d tip / d theta_j|); ``(n, s)`` revolute joints; ``(n,)`` the longest segment minus
        the others (at least 0), which the tip's distance from the first joint never falls
        below.
    """
    import pinocchio as pin

    model, data = hand.model, hand.model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    reach, periodic, inner = [], [], []
    for finger, tip in zip(hand.fingers, hand.tip_frame_ids, strict=True):
        ids = [model.getJointId(j) for j in finger.joint_names]
        points = [data.oMi[j].translation for j in ids] + [data.oMf[int(tip)].translation]
        segments = [np.linalg.norm(b - a) for a, b in zip(points, points[1:], strict=False)]
        reach.append([sum(segments[j:]) for j in range(len(ids))])
        periodic.append([model.joints[j].shortname().startswith("JointModelR") for j in ids])
        inner.append(max(0.0, 2.0 * max(segments) - sum(segments)))
    width = max(len(r) for r in reach)  # a shorter finger is padded: no reach, not revolute
    reach = [r + [0.0] * (width - len(r)) for r in reach]
    periodic = [p + [False] * (width - len(p)) for p in periodic]
    return np.array(reach), np.array(periodic), np.array(inner)


@dataclass(frozen=True)
class _FingerChain:
    """One finger as its own Pinocchio model: every other joint locked at its neutral value."""

    model: object
    data: object
    tip: int  # frame id in ``model``


@functools.lru_cache(maxsize=32)
def finger_chains(hand: HandModel) -> tuple[_FingerChain, ...]:
    """Each finger's reduced model (``pin.buildReducedModel``): its q is the finger's angles.

    The fingers are separate branches from the palm, so a finger's fingertip and Jacobian do
    not depend on the other joints, which :meth:`HandModel.configuration` holds at neutral.
    """
    import pinocchio as pin

    model = hand.model
    chains = []
    for finger in hand.fingers:
        keep = {model.getJointId(j) for j in finger.joint_names}
        lock = [j for j in range(1, model.njoints) if j not in keep]
        reduced = pin.buildReducedModel(model, lock, pin.neutral(model))
        order = [reduced.getJointId(j) for j in finger.joint_names]
        if [reduced.idx_qs[j] for j in order] != list(range(len(order))):
            raise ModelError(hand.source, f"finger {finger.name}: joints not base to tip")
        chains.append(
            _FingerChain(reduced, reduced.createData(), reduced.getFrameId(finger.tip_frame))
        )
    return tuple(chains)


def fingertip_jacobians(
    hand: HandModel, joint_angles: object, angular: bool = False, active: object = None
) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio fingertip Jacobians (LOCAL_WORLD_ALIGNED): linear rows, or all six.

    Each finger is computed on its own chain (:func:`finger_chains`).

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` finger joint angles [rad].
        angular: also return the angular-velocity rows.
        active: ``(N, n)`` the fingers to compute (others are left NaN); all when omitted.

    Returns:
        ``J`` ``(N, n, 3, s)`` (``(N, n, 6, s)``, linear then angular, with ``angular``)
        columns for the finger's own joints, palm axes (``s`` the most joints of a finger: a
        finger of fewer joints fills its first columns, the others are zero; NaN for the
        fingers not computed), and fingertip positions ``(N, n, 3)``, palm frame.
    """
    import pinocchio as pin

    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    n, s = hand.finger_count, hand.max_joints
    batch = len(joint_angles)
    rows = 6 if angular else 3
    world = pin.LOCAL_WORLD_ALIGNED
    jacobians = np.zeros((batch, n, rows, s))  # a shorter finger's extra columns stay zero
    tips = np.full((batch, n, 3), np.nan)
    jacobian, place = pin.computeFrameJacobian, pin.updateFramePlacement
    chains = zip(finger_chains(hand), hand.finger_columns, strict=True)
    for k, (chain, columns) in enumerate(chains):
        model, data, frame = chain.model, chain.data, chain.tip
        todo = np.arange(batch) if active is None else np.flatnonzero(np.asarray(active)[:, k])
        jacobians[np.setdiff1d(np.arange(batch), todo), k, :, : len(columns)] = np.nan
        if not todo.size:
            continue
        found_jacobians, found_tips = [], []
        for q in joint_angles[todo][:, columns]:
            # computeFrameJacobian runs the forward kinematics that the placement reads.
            found_jacobians.append(jacobian(model, data, q, frame, world))
            found_tips.append(place(model, data, frame).translation)
        jacobians[todo, k, :, : len(columns)] = np.array(found_jacobians)[:, :rows]
        tips[todo, k] = np.array(found_tips)
    return jacobians, tips


@dataclass(frozen=True)
class ChainArrays:
    """Each finger's chain as arrays read from its Pinocchio model, for batched evaluation.

    Attributes:
        placements: ``(n, s + 1, 4, 4)`` each joint's placement in its parent joint's frame
            (the first in the palm frame), then the fingertip frame's in the last joint's.
        axes: ``(n, s, 3)`` each joint's axis in its own frame.
        revolute: ``(n, s)`` revolute (else prismatic) joints.
    """

    placements: np.ndarray
    axes: np.ndarray
    revolute: np.ndarray


@functools.lru_cache(maxsize=32)
def chain_arrays(hand: HandModel) -> ChainArrays:
    """The fingers' chains as arrays, checked against Pinocchio's fingertips and Jacobians.

    Raises:
        ModelError: a joint is neither revolute nor prismatic about a fixed axis, or the
            fingers have different joint counts (take each of ``hand.finger_groups()``).
    """
    import pinocchio as pin

    hand.joints_per_finger  # noqa: B018  one joint count (a mixed hand: its finger_groups)
    placements, axes, revolute = [], [], []
    for finger, chain in zip(hand.fingers, finger_chains(hand), strict=True):
        model, data = chain.model, chain.model.createData()
        pin.computeJointJacobians(model, data, pin.neutral(model))
        ids = [model.getJointId(j) for j in finger.joint_names]
        frames = [model.jointPlacements[j].homogeneous for j in ids]
        frames.append(model.frames[chain.tip].placement.homogeneous)
        motion = [pin.getJointJacobian(model, data, j, pin.LOCAL)[:, model.idx_vs[j]] for j in ids]
        placements.append(frames)
        turns = [np.linalg.norm(m[3:]) > 0.5 for m in motion]
        axes.append([m[3:] if t else m[:3] for m, t in zip(motion, turns, strict=True)])
        revolute.append(turns)
        if model.frames[chain.tip].parentJoint != ids[-1]:
            raise ModelError(hand.source, f"finger {finger.name}: tip not on its last joint")
    arrays = ChainArrays(np.array(placements), np.array(axes), np.array(revolute))
    rng = np.random.default_rng(0)
    angles = rng.uniform(-1.0, 1.0, (4, hand.joint_count))
    expected, tips = fingertip_jacobians(hand, angles)
    found, found_tips = chain_jacobians(arrays, angles.reshape(4, hand.finger_count, -1))
    error = max(np.abs(found - expected).max(), np.abs(found_tips - tips).max())
    if not error < 1e-12:
        raise ModelError(hand.source, f"finger chains do not match Pinocchio ({error:.1e})")
    return arrays


def _times(rotations: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``rotations @ matrix`` for a stack ``(N, 3, 3)`` and one matrix: a single product."""
    return (rotations.reshape(-1, 3) @ matrix).reshape(rotations.shape[0], 3, -1)


def chain_jacobians(
    arrays: ChainArrays, angles: np.ndarray, active: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Fingertip linear Jacobians ``(N, n, 3, s)`` and fingertips ``(N, n, 3)``, batched.

    The product of each chain's placements and joint motions (Rodrigues' formula), the same
    kinematics as Pinocchio's (held to it by :func:`chain_arrays`), vectorised over N for the
    numeric IK's iterations. ``angles`` ``(N, n, s)``; only ``active`` ``(N, n)`` fingers.
    """
    batch, n, s = angles.shape
    jacobians = np.full((batch, n, 3, s), np.nan)
    tips = np.full((batch, n, 3), np.nan)
    for k in range(n):
        rows = np.arange(batch) if active is None else np.flatnonzero(active[:, k])
        if not rows.size:
            continue
        rotation = np.broadcast_to(np.eye(3), (rows.size, 3, 3))
        position = np.zeros((rows.size, 3))
        origins, directions = [], []
        for j in range(s + 1):
            placement = arrays.placements[k, j]
            position = position + _times(rotation, placement[:3, 3:])[..., 0]
            rotation = _times(rotation, placement[:3, :3])
            if j == s:
                break
            axis = arrays.axes[k, j]
            theta = angles[rows, k, j]
            direction = _times(rotation, axis[:, None])[..., 0]
            origins.append(position)
            directions.append(direction)
            if arrays.revolute[k, j]:
                cross = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]],
                                  [-axis[1], axis[0], 0]])  # fmt: skip
                rotation = (
                    rotation
                    + np.sin(theta)[:, None, None] * _times(rotation, cross)
                    + (1.0 - np.cos(theta))[:, None, None] * _times(rotation, cross @ cross)
                )
            else:
                position = position + theta[:, None] * direction
        for j in range(s):
            column = directions[j]
            if arrays.revolute[k, j]:
                lever = position - origins[j]
                column = np.stack(
                    [
                        column[:, 1] * lever[:, 2] - column[:, 2] * lever[:, 1],
                        column[:, 2] * lever[:, 0] - column[:, 0] * lever[:, 2],
                        column[:, 0] * lever[:, 1] - column[:, 1] * lever[:, 0],
                    ],
                    axis=-1,
                )
            jacobians[rows, k, :, j] = column
        tips[rows, k] = position
    return jacobians, tips


def pinocchio_fingertips(hand: HandModel, joint_angles: object) -> np.ndarray:
    """Fingertip positions ``(N, n, 3)``, palm frame, from joint angles ``(N, m)`` [rad]."""
    import pinocchio as pin

    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    model, data = hand.model, hand.model.createData()
    tips = np.empty((len(joint_angles), hand.finger_count, 3))
    for i, angles in enumerate(joint_angles):
        pin.framesForwardKinematics(model, data, hand.configuration(angles))
        for k, frame in enumerate(hand.tip_frame_ids):
            tips[i, k] = data.oMf[int(frame)].translation
    return tips
