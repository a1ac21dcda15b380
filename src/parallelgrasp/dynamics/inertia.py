"""The grasp's inertia in the object's displacement coordinates ``x = (dp, dphi)``.

With the contacts held (the paper's spherical joints: point contacts fixed on the fingertip
and on the object) the fingers follow the object, ``dtheta = L dx``: for finger k of three
joints ``dtheta_k = J_k^-1 (dp - [r_k]x dphi)``, ``J_k`` its fingertip linear Jacobian in
palm axes, ``r_k = c_k - p``. The kinetic energy ``0.5 v^T M(q) v`` of the whole chain is then
``0.5 dx^T M dx`` with ``M = M_object + L^T M_fingers L``: the object's spatial inertia about
its centre, turned into palm axes, plus the fingers' joint-space inertia (Pinocchio's
``crba``) reflected through the loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput, ModelError
from ..kinematics import check_rotations
from ..model import HandModel


@dataclass(frozen=True)
class ChainIndices:
    """Where the fingers and the object sit in Pinocchio's vectors.

    Attributes:
        finger_v: ``(m,)`` one a finger joint: its index into Pinocchio's velocity vector v
            (the velocity space).
        object_q: the object's free joint in q (7 values: position, quaternion x y z w).
        object_v: the object's free joint in v (6 values: local linear, local angular).
        object_joint: the object's joint id.
    """

    finger_v: np.ndarray
    object_q: slice
    object_v: slice
    object_joint: int


def chain_indices(hand: HandModel, three_joints: bool = True) -> ChainIndices:
    """The fingers' and the object's places in q and v, checked.

    Args:
        hand: the hand.
        three_joints: require three joints a finger (the loop map's); False: any number.

    Raises:
        ModelError: a finger without three joints (where required), a finger joint of other
            than one DoF, or an object joint that is not a free joint at the palm origin (its q
            would not be the object's pose).
    """
    model = hand.model
    if three_joints and any(count != 3 for count in hand.finger_joint_counts):
        counts = "+".join(str(c) for c in hand.finger_joint_counts)
        raise ModelError(
            hand.source, f"fingers of {counts} joints: the loop map needs three joints a finger"
        )
    ids = [model.getJointId(name) for name in hand.joint_names]
    if any(model.nvs[i] != 1 for i in ids):
        raise ModelError(hand.source, "a finger joint with other than one velocity")
    joint = model.getJointId(hand.object_joint)
    placement = model.jointPlacements[joint]
    if model.nvs[joint] != 6 or not placement.isIdentity():
        raise ModelError(
            hand.source, f"object joint {hand.object_joint!r} is not a free joint at the origin"
        )
    q0, v0 = model.idx_qs[joint], model.idx_vs[joint]
    return ChainIndices(
        np.array([model.idx_vs[i] for i in ids]), slice(q0, q0 + 7), slice(v0, v0 + 6), joint
    )


def grasp_configuration(
    hand: HandModel, joint_angles: object, position: object, rotation: object
) -> np.ndarray:
    """Pinocchio's ``q`` ``(nq,)`` of finger angles ``(m,)`` and object p ``(3,)``, R ``(3, 3)``.

    Args:
        hand: the hand.
        joint_angles: ``(m,)`` finger joint angles [rad].
        position: ``(3,)`` the object's position p, palm frame.
        rotation: ``(3, 3)`` its orientation R, palm from object.

    Raises:
        InvalidInput: a value of the wrong shape, or not finite, or R not a rotation.
    """
    import pinocchio as pin

    angles = _vector(joint_angles, "joint_angles", hand.joint_count)
    position = _vector(position, "position", 3)
    rotation = check_rotations(np.asarray(rotation, dtype=float).reshape(1, 3, 3))[0]
    quaternion = pin.Quaternion(rotation).coeffs()  # x, y, z, w
    return hand.configuration(angles, np.concatenate([position, quaternion]))


def loop_map(hand: HandModel, q: np.ndarray) -> np.ndarray:
    """``(m, 6)`` L: finger joint velocities ``theta_dot = L x_dot`` with the contacts held.

    Args:
        hand: the hand (three joints a finger).
        q: ``(nq,)`` a configuration where the loop is closed.

    Returns:
        L, rows finger-major; columns ``(dp, dphi)``, palm frame.

    Raises:
        ModelError: a finger's fingertip Jacobian is singular (the finger is stretched or
            folded: it cannot follow every motion of the contact).
    """
    import pinocchio as pin

    model, data = hand.model, hand.model.createData()
    indices = chain_indices(hand)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    position = data.oMi[indices.object_joint].translation
    rows = np.empty((hand.joint_count, 6))
    for finger, columns, frame in zip(
        hand.fingers, hand.finger_columns, hand.tip_frame_ids, strict=True
    ):
        jacobian = pin.getFrameJacobian(model, data, int(frame), pin.LOCAL_WORLD_ALIGNED)
        linear = jacobian[:3, indices.finger_v[columns]]
        lever = data.oMf[int(frame)].translation - position  # r_k = c_k - p on a closed loop
        contact_velocity = np.hstack([np.eye(3), -_cross_matrix(lever)])
        if np.linalg.cond(linear) > 1e12:
            raise ModelError(hand.source, f"finger {finger.name}: singular fingertip Jacobian")
        rows[columns] = np.linalg.solve(linear, contact_velocity)
    return rows


def object_inertia(hand: HandModel, rotation: np.ndarray) -> np.ndarray:
    """``(6, 6)`` the object's inertia in ``x = (dp, dphi)``, palm axes, about its centre.

    Args:
        hand: the hand (the object body's inertia).
        rotation: ``(3, 3)`` the object's orientation, palm from object.

    Pinocchio's spatial inertia of the object body is in its own frame, linear rows first;
    its free-joint velocity is ``(R^T dp_dot, R^T dphi_dot)``, hence ``X I X^T``,
    ``X = diag(R, R)``.
    """
    indices = chain_indices(hand)
    spatial = hand.model.inertias[indices.object_joint].matrix()
    turn = np.kron(np.eye(2), rotation)
    return turn @ spatial @ turn.T


def reflected_inertia(
    hand: HandModel, joint_angles: object, position: object, rotation: object
) -> np.ndarray:
    """The grasp's inertia M ``(6, 6)`` in ``x = (dp, dphi)``: ``M_object + L^T M_fingers L``.

    Args:
        hand: the hand (three joints a finger, the object on a free joint).
        joint_angles: ``(m,)`` finger joint angles of the grasp [rad] (the loop closed).
        position: ``(3,)`` object centre p, palm frame.
        rotation: ``(3, 3)`` object orientation R, palm from object.

    Returns:
        M, symmetric positive definite; rows and columns ``(dp, dphi)`` in the palm frame
        (mass for dp, inertia about the object centre for dphi; model units).
    """
    import pinocchio as pin

    q = grasp_configuration(hand, joint_angles, position, rotation)
    indices = chain_indices(hand)
    full = pin.crba(hand.model, hand.model.createData(), q)
    full = np.triu(full) + np.triu(full, 1).T  # some versions fill the upper triangle only
    fingers = full[np.ix_(indices.finger_v, indices.finger_v)]
    follow = loop_map(hand, q)
    inertia = object_inertia(hand, np.asarray(rotation, dtype=float)) + follow.T @ fingers @ follow
    return 0.5 * (inertia + inertia.T)


def _vector(value: object, name: str, size: int) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (size,):
        raise InvalidInput(name, f"expected shape ({size},), got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InvalidInput(name, "contains NaN or infinite values")
    return array


def _cross_matrix(vector: np.ndarray) -> np.ndarray:
    """``[v]x`` ``(3, 3)``: ``[v]x w = v x w``."""
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
