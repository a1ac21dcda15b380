"""Unilateral frictional point contacts between the fingertips and the object (Pinocchio 4.1).

Each fingertip touches the object through a ``pinocchio.PointContactConstraintModel`` whose
first joint is the finger's last joint and whose second is the object's free joint: the
constraint velocity ``J v`` is the object's contact point minus the fingertip's, and the
constraint impulse acts on the object (its opposite on the finger). The friction cone of a
point contact is about the z axis of its placements, so the placements' axes are the grasp
problem's contact frame reordered ``(t1, t2, n)`` with ``n`` the inward surface normal
(:func:`parallelgrasp.statics.contact_frames`): ``t1 x t2 = n`` makes them a rotation, a
positive normal impulse pushes the object along n, and a positive normal velocity separates
it from the fingertip. Pinocchio's default friction coefficient is 0.5; every constraint here
is given the grasp's mu through ``setFriction`` (assigning a cone to ``set`` would not change it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel

CONTACT_AXES = ("t1", "t2", "n")
# the fingertip frame and the object's contact point of a closed loop: a larger gap is a
# configuration that is not a grasp (the placements would join points that do not touch)
CLOSURE_TOLERANCE = 1e-9  # [model length]


@dataclass(frozen=True)
class FrictionalContacts:
    """Pinocchio's frictional point contacts of one grasp.

    Attributes:
        models: ``pinocchio.StdVec_ConstraintModel``, one point contact a finger.
        datas: their ``pinocchio.StdVec_ConstraintData``.
        friction: mu set on every contact.
        rotations: ``(n, 3, 3)`` palm from contact frame, columns ``(t1, t2, n)``, at the start.
    """

    models: object
    datas: object
    friction: float
    rotations: np.ndarray

    @property
    def count(self) -> int:
        """Number of contacts n."""
        return len(self.rotations)

    def frictions(self) -> np.ndarray:
        """``(n,)`` the friction coefficient each Pinocchio constraint holds (read back)."""
        return np.array([model.extract().getFriction() for model in self.models])


def contact_rotations(frames: np.ndarray) -> np.ndarray:
    """``(n, 3, 3)`` palm from contact frame, columns ``(t1, t2, n)``.

    Args:
        frames: ``(n, 3, 3)`` rows ``(n_k, t1_k, t2_k)`` of each contact frame, palm axes (the
            grasp problem's :attr:`~parallelgrasp.statics.GraspProblem.frames`).
    """
    return np.ascontiguousarray(frames[:, [1, 2, 0], :].transpose(0, 2, 1))


def frictional_contacts(
    hand: HandModel, model, data, frames: np.ndarray, contact_points: np.ndarray, friction: float
) -> FrictionalContacts:
    """The point contacts of the grasp whose frames are placed at ``data`` (kinematics done).

    Args:
        hand: the hand (its fingers' tip frames; the object's free joint).
        model: the Pinocchio model of the hand and object (``data`` after
            ``forwardKinematics`` and ``updateFramePlacements`` at the grasp).
        data: its data.
        frames: ``(n, 3, 3)`` rows ``(n_k, t1_k, t2_k)`` of each contact frame, palm axes.
        contact_points: ``(n, 3)`` contact points c_k on the surface, palm frame (the
            problem's: a pad's centre, at the fingertip frame, is ``c_k - r_k n_k``, n_k the
            inward normal; the contact is the fingertip body's point at c_k: no rolling).
        friction: Coulomb's mu, set on every contact.

    Raises:
        InvalidInput: a fingertip that is not on its contact point (the loop is open).
    """
    import pinocchio as pin

    rotations = contact_rotations(np.asarray(frames, dtype=float))
    object_joint = model.getJointId(hand.object_joint)
    models, datas = pin.StdVec_ConstraintModel(), pin.StdVec_ConstraintData()
    pads = hand.pads[:, None] * np.asarray(frames, dtype=float)[:, 0]
    for finger, rotation, point, pad in zip(
        hand.fingers, rotations, contact_points, pads, strict=True
    ):
        tip = model.getFrameId(finger.tip_frame)
        gap = float(np.linalg.norm(data.oMf[tip].translation - (point - pad)))
        if gap > CLOSURE_TOLERANCE:
            raise InvalidInput(
                "grasp", f"{finger.name}'s fingertip is {gap:.3g} from its contact point"
            )
        finger_joint = model.frames[tip].parentJoint
        palm_from_contact = pin.SE3(rotation, np.asarray(point, dtype=float))
        contact = pin.PointContactConstraintModel(
            model,
            finger_joint,
            data.oMi[finger_joint].actInv(palm_from_contact),
            object_joint,
            data.oMi[object_joint].actInv(palm_from_contact),
        )
        contact.setFriction(float(friction))
        models.append(pin.ConstraintModel(contact))
    for contact in models:
        datas.append(contact.createData())
    return FrictionalContacts(models, datas, float(friction), rotations)
