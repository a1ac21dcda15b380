"""Fingertip pads that do not roll: each contact a point fixed on both bodies from a grasp on.

A pad of radius r centred at ``o_k`` touches the object at ``c_k = o_k + r n_k``. The
framework's contacts are points fixed on both bodies (the paper's spherical joints): once a
grasp is taken, the point of the fingertip that touches ``c_k`` stays joined to the object's
point ``c_k`` while the object moves; the pad does not roll. The anchored hand is that
contact made explicit: the same hand whose fingertip frames are moved onto those points (a
fixed offset in each fingertip's frame, read at the reference grasp) and whose contact points
are the surface points, with no pads. Every tool of point contacts (the IK, the closed loop,
the statics, the stiffness, the planners) then holds the pads' contacts as the framework
says; at the reference grasp its statics are the padded hand's (the real contact points and
their Jacobians, :func:`parallelgrasp.statics.pad_contacts`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..model import HandModel


def anchored_hand(
    hand: HandModel, joint_angles: object, position: object, rotation: object
) -> HandModel:
    """The hand with each pad's contact fixed on its fingertip at this grasp (no rolling).

    Args:
        hand: the hand; without pads it is returned as it is.
        joint_angles: ``(m,)`` the reference grasp's joint angles [rad] (the pads' centres on
            the hand's contact points, as the IK puts them).
        position: ``(3,)`` the object's centre at the reference grasp, palm frame.
        rotation: ``(3, 3)`` its orientation (palm from object).

    Returns:
        A hand of point contacts: fingertip frames on the contact points of the reference
        grasp, contact points (object frame) on the surface, the same normals.
    """
    if not np.any(hand.pads):
        return hand
    import pinocchio as pin

    position = np.asarray(position, dtype=float)
    rotation = np.asarray(rotation, dtype=float)
    model = pin.Model(hand.model)
    data = model.createData()
    quaternion = pin.Quaternion(rotation).coeffs()
    q = hand.configuration(np.asarray(joint_angles, dtype=float), np.r_[position, quaternion])
    pin.framesForwardKinematics(model, data, q)
    surface = hand.surface_points  # (n, 3) object frame
    for k, finger in enumerate(hand.fingers):
        tip = model.getFrameId(finger.tip_frame)
        oMtip = data.oMf[tip]
        touching = oMtip.rotation.T @ (position + rotation @ surface[k] - oMtip.translation)
        model.frames[tip].placement = model.frames[tip].placement * pin.SE3(np.eye(3), touching)
        contact = model.getFrameId(finger.contact_frame)
        shift = surface[k] - hand.contact_points[k]  # object frame: the object joint's
        placement = model.frames[contact].placement
        model.frames[contact].placement = pin.SE3(placement.rotation,
                                                  placement.translation + shift)  # fmt: skip
    return dataclasses.replace(
        hand,
        model=model,
        contact_points=surface.copy(),
        contact_normals=hand.surface_normals.copy(),
        pad_radii=None,
    )
