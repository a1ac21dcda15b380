"""The grasp's generalized forces: efforts and springs on the fingers, the load on the object."""

from __future__ import annotations

import numpy as np

from ..statics import Actuation, Design, Load, spring_torques


def grasp_forces(
    nv: int,
    places: object,
    q: np.ndarray,
    joint_angles: np.ndarray,
    efforts: np.ndarray,
    actuation: Actuation,
    design: Design,
    load: Load,
    *,
    free: np.ndarray | slice = slice(None),
    cables_pull_only: bool = False,
) -> np.ndarray:
    """``(nv,)`` ``T e + c_tau(theta)`` on the fingers, the load on the object's free joint.

    Args:
        nv: the model's velocity dimension.
        places: where the finger velocities (``finger_v``) and the object's free joint
            (``object_q``, ``object_v``) sit in q and v.
        q: ``(nq,)`` the configuration (the object's pose at ``places.object_q``, palm frame).
        joint_angles: ``(m,)`` every finger joint's angle theta [rad].
        efforts: ``(a,)`` the actuators' efforts e.
        actuation: the transmission T (``coupling``) and which actuators only pull.
        design: the springs K, delta.
        load: the load on the object.
        free: ``(m,)`` mask (or a slice) of the joints whose torques are applied (those of
            ``places.finger_v``): a locked joint takes whatever torque lands on it.
        cables_pull_only: apply a pushing effort of a pull-only actuator as 0.
    """
    import pinocchio as pin

    if cables_pull_only:
        # a cable goes slack rather than push: a negative tension (the statics of an
        # infeasible grasp) acts as none in a physical hold
        efforts = np.where(actuation.pull_only, np.maximum(efforts, 0.0), efforts)
    tau = np.zeros(nv)
    finger_torques = actuation.coupling @ efforts + spring_torques(design, joint_angles)
    tau[places.finger_v] = finger_torques[free]
    placement = pin.XYZQUATToSE3(q[places.object_q])  # palm from object
    about_palm = load.about_palm(placement.translation[None])[0]
    # the free joint's generalized force is the spatial force in the object's own frame
    tau[places.object_v] = placement.actInv(pin.Force(about_palm)).vector
    return tau
