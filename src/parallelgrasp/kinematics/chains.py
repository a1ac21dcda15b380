"""Finger chains through Pinocchio: fingertip positions, fingertip Jacobians and joint reach.

These work for any hand whose fingers are serial chains of one-degree-of-freedom joints.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..model import HandModel
from .batched import ChainArrays, chain_jacobians
from .poses import as_batch

LIMIT_SLACK = 1e-12  # [rad] rounding slack on joint limits and the palm plane
# URDF numbers carry about six significant digits (half a unit of the sixth is 5e-7 relative;
# axes such as (0, -1, -4.37114e-08), the float32 rounding of cos 90 deg): relative to a
# finger's reach, geometry finer than this is noise of the model's data, not of its design.
MODEL_PRECISION = 1e-6
RANK_SAMPLES = 16  # random configurations a finger's generic rank is read at


def joint_reach(hand: HandModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reach of each finger joint, whether it is revolute, and each finger's folded length.

    Returns:
        ``(n, s)`` per finger and joint (``s`` the most joints of a finger; a shorter finger's
        extra entries are 0 and not revolute) the chain length [model length] from each joint's
        origin to the fingertip (the distance from a revolute joint's axis to the tip never
        exceeds it, so it bounds |d tip / d theta_j|); ``(n, s)`` boolean, revolute joints;
        ``(n,)`` per finger, the longest segment minus the others (at least 0), which the tip's
        distance from the first joint never falls below.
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
class FingerRanks:
    """What each finger's joints can do at generic configurations (its design, not its pose).

    Attributes:
        ranks: ``(n,)`` one a finger: the largest rank of its fingertip's 3 x s linear
            Jacobian over :data:`RANK_SAMPLES` random configurations, singular values below
            :data:`MODEL_PRECISION` times the largest counted as zero (a finger of three
            parallel joints has rank 2 everywhere).
        reach: ``(n,)`` one a finger: the chain's length from its first joint to the
            fingertip [model length].
    """

    ranks: np.ndarray
    reach: np.ndarray

    def stall_tolerance(self) -> np.ndarray:
        """``(n,)`` the fingertip error a rank-deficient finger's IK may end at [model length].

        A finger of rank below 3 reaches only a surface (or curve); a contact within
        :data:`MODEL_PRECISION` of its reach of it is reached to what the model's numbers
        resolve. 0 for a finger of rank 3 (its IK must meet its own tolerance).
        """
        return np.where(self.ranks < 3, MODEL_PRECISION * self.reach, 0.0)


@functools.lru_cache(maxsize=32)
def finger_ranks(hand: HandModel) -> FingerRanks:
    """:class:`FingerRanks` of the hand (seeded samples inside the joint limits, or +-pi)."""
    rng = np.random.default_rng(0)
    lower = np.where(np.isfinite(hand.lower), hand.lower, -np.pi)
    upper = np.where(np.isfinite(hand.upper), hand.upper, np.pi)
    angles = rng.uniform(lower, upper, (RANK_SAMPLES, hand.joint_count))
    jacobians, _ = fingertip_jacobians(hand, angles, with_tips=False)  # (S, n, 3, s)
    values = np.linalg.svd(jacobians, compute_uv=False)  # (S, n, min(3, s))
    counted = values > MODEL_PRECISION * values[..., :1]
    reach, _, _ = joint_reach(hand)
    return FingerRanks(counted.sum(axis=-1).max(axis=0), reach[:, 0])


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
    hand: HandModel,
    joint_angles: object,
    angular: bool = False,
    active: object = None,
    with_tips: bool = True,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Pinocchio fingertip Jacobians (LOCAL_WORLD_ALIGNED): linear rows, or all six.

    Each finger is computed on its own chain (:func:`finger_chains`).

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` finger joint angles [rad].
        angular: also return the angular-velocity rows.
        active: ``(N, n)`` the fingers to compute (others are left NaN); all when omitted.
        with_tips: also return the fingertips (Pinocchio's frame placements); ``False``
            returns None for them and saves about half the time of a call.

    Returns:
        ``J`` ``(N, n, 3, s)`` (``(N, n, 6, s)``, linear then angular, with ``angular``)
        columns for the finger's own joints, palm axes (``s`` the most joints of a finger: a
        finger of fewer joints fills its first columns, the others are zero; NaN for the
        fingers not computed), and fingertip positions ``(N, n, 3)``, palm frame.
    """
    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    n, s = hand.finger_count, hand.max_joints
    batch = len(joint_angles)
    rows = 6 if angular else 3
    jacobians = np.zeros((batch, n, rows, s))  # a shorter finger's extra columns stay zero
    tips = np.full((batch, n, 3), np.nan) if with_tips else None
    active = np.ones((batch, n), dtype=bool) if active is None else np.asarray(active, dtype=bool)
    chains = zip(finger_chains(hand), hand.finger_columns, strict=True)
    for k, (chain, columns) in enumerate(chains):
        todo = np.flatnonzero(active[:, k])
        jacobians[~active[:, k], k, :, : len(columns)] = np.nan
        if not todo.size:
            continue
        found, found_tips = _chain_jacobians(chain, joint_angles[todo][:, columns], with_tips)
        jacobians[todo, k, :, : len(columns)] = found[:, :rows]
        if with_tips:
            tips[todo, k] = found_tips
    return jacobians, tips


def _chain_jacobians(
    chain: _FingerChain, angles: np.ndarray, with_tips: bool
) -> tuple[np.ndarray, np.ndarray | None]:
    """``(N, 6, s)`` one finger's Pinocchio frame Jacobians and ``(N, 3)`` its fingertips.

    Without tips the Jacobians are a read-only view of the bytes Pinocchio returned.
    """
    import pinocchio as pin

    model, data, frame = chain.model, chain.data, chain.tip
    world = pin.LOCAL_WORLD_ALIGNED
    if not with_tips:
        # The IK's many calls: map keeps the loop in C, and joining the returned (6, s) arrays'
        # bytes copies them at a third of np.array's cost (an array that is not C-contiguous
        # would refuse its buffer, never be misread).
        found = map(
            pin.computeFrameJacobian, *_repeated(model, data), angles, *_repeated(frame, world)
        )
        return np.frombuffer(b"".join(found)).reshape(len(angles), 6, angles.shape[1]), None
    found = np.empty((len(angles), 6, angles.shape[1]))
    tips = np.empty((len(angles), 3))
    for i, q in enumerate(angles):
        # computeFrameJacobian runs the forward kinematics that the placement reads.
        found[i] = pin.computeFrameJacobian(model, data, q, frame, world)
        tips[i] = pin.updateFramePlacement(model, data, frame).translation
    return found, tips


def _repeated(*values: object) -> tuple[itertools.repeat, ...]:
    """Each value repeated without end, for ``map`` over a batch."""
    return tuple(itertools.repeat(value) for value in values)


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
