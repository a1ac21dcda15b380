"""Finger chains through Pinocchio: fingertip positions, fingertip Jacobians and joint reach.

These work for any hand whose fingers are serial chains of one-degree-of-freedom joints.
"""

from __future__ import annotations

import numpy as np

from ..model import HandModel
from .poses import as_batch

LIMIT_SLACK = 1e-12  # [rad] rounding slack on joint limits and the palm plane


def joint_reach(hand: HandModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reach of each finger joint, whether it is revolute, and each finger's folded length.

    Returns:
        ``(n, s)`` the chain length from each joint's origin to the fingertip (the distance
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
    return np.array(reach), np.array(periodic), np.array(inner)


def fingertip_jacobians(
    hand: HandModel, joint_angles: object, angular: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio fingertip Jacobians (LOCAL_WORLD_ALIGNED): linear rows, or all six.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` finger joint angles [rad].
        angular: also return the angular-velocity rows.

    Returns:
        ``J`` ``(N, n, 3, s)`` (``(N, n, 6, s)``, linear then angular, with ``angular``)
        columns for the finger's own joints, palm axes, and fingertip positions
        ``(N, n, 3)``, palm frame.
    """
    import pinocchio as pin

    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    model, data = hand.model, hand.model.createData()
    n = hand.finger_count
    # Jacobian columns are velocity indices: they differ from q's after the object's free joint.
    columns = [[model.idx_vs[model.getJointId(j)] for j in f.joint_names] for f in hand.fingers]
    frames = [int(f) for f in hand.tip_frame_ids]
    world = pin.LOCAL_WORLD_ALIGNED
    jacobians = np.empty((len(joint_angles), n, 6, model.nv))
    tips = np.empty((len(joint_angles), n, 3))
    q = hand.configuration(np.zeros(hand.joint_count))
    for i, angles in enumerate(joint_angles):
        q[hand.q_indices] = angles
        pin.computeJointJacobians(model, data, q)
        for k in range(n):
            # Only the fingertip frames: updating each one is cheaper than every frame.
            tips[i, k] = pin.updateFramePlacement(model, data, frames[k]).translation
            jacobians[i, k] = pin.getFrameJacobian(model, data, frames[k], world)
    rows = 6 if angular else 3
    jacobians = np.stack([jacobians[:, k, :rows][..., columns[k]] for k in range(n)], axis=1)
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
