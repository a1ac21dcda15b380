"""The chain a simulation moves: the hand's Pinocchio model, some finger joints locked.

A position-held base motor keeps its joint where the equilibrium put it: that joint becomes a
fixed joint of a reduced model (``pinocchio.buildReducedModel``, locked at the equilibrium
angles). The reduction keeps the joints' order but renumbers them and reorders the frames, so
everything here is looked up by name, and the closed-loop contact constraints are rebuilt on
the reduced model from the fingertip and contact frames. Gravity is off: the grasp's load is
applied as the statics apply it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from .inertia import chain_indices


@dataclass(frozen=True)
class SimulatedChain:
    """The model a simulation integrates, and where the hand's joints and object sit in it.

    Attributes:
        model: the ``pinocchio.Model`` (a copy, gravity off; reduced where joints are locked).
        locked: ``(m,)`` True for the hand's joints locked (fixed joints of ``model``).
        locked_angles: ``(m,)`` the angles the locked joints keep [rad] (NaN where free).
        finger_q: ``(f,)`` index in q of each free finger joint, in the hand's order.
        finger_v: ``(f,)`` index in v of each free finger joint.
        object_q: the object's free joint in q (7 values); object_v: in v (6 values).
        object_joint: the object's joint id in ``model``.
        fingertips: ``(n,)`` names of the fingertip frames; contacts: of the object's
            contact frames.
    """

    model: object
    locked: np.ndarray
    locked_angles: np.ndarray
    finger_q: np.ndarray
    finger_v: np.ndarray
    object_q: slice
    object_v: slice
    object_joint: int
    fingertips: tuple[str, ...]
    contacts: tuple[str, ...]

    @property
    def free(self) -> np.ndarray:
        """``(m,)`` True for the hand's joints left free."""
        return ~self.locked

    @property
    def loop_columns(self) -> np.ndarray:
        """The velocity columns that close the loop: the free fingers (and the object).

        Where a joint is locked its finger has fewer joints than the contact has directions,
        so the object moves too (the least-squares step: by the square of the start's offset).
        """
        if not self.locked.any():
            return self.finger_v
        return np.r_[self.finger_v, np.arange(self.model.nv)[self.object_v]]

    def constraints(self) -> list[tuple[object, object]]:
        """Per finger a ``RigidConstraintModel`` (CONTACT_3D) and its data, on this model.

        Each ties the fingertip frame to the object's contact frame, by the joint ids and
        placements of this model's own frames (a reduction renumbers them).
        """
        import pinocchio as pin

        model = self.model
        constraints = []
        for fingertip, contact in zip(self.fingertips, self.contacts, strict=True):
            tip = model.frames[model.getFrameId(fingertip)]
            spot = model.frames[model.getFrameId(contact)]
            constraint = pin.RigidConstraintModel(
                pin.ContactType.CONTACT_3D, model, tip.parentJoint, tip.placement,
                spot.parentJoint, spot.placement, pin.LOCAL,
            )  # fmt: skip
            constraints.append((constraint, constraint.createData()))
        return constraints

    def configuration(self, joint_angles: np.ndarray, object_pose: np.ndarray) -> np.ndarray:
        """``q`` of this model from the hand's ``(m,)`` angles and the object's ``(7,)`` pose.

        The pose is ``[x, y, z, qx, qy, qz, qw]``; the locked joints' angles are dropped.
        """
        import pinocchio as pin

        q = pin.neutral(self.model)
        q[self.finger_q] = np.asarray(joint_angles, dtype=float)[self.free]
        q[self.object_q] = object_pose
        return q

    def joint_angles(self, q: np.ndarray) -> np.ndarray:
        """The hand's ``(m,)`` joint angles at q, the locked ones at their angles."""
        angles = self.locked_angles.copy()
        angles[self.free] = q[self.finger_q]
        return angles

    def joint_rates(self, v: np.ndarray) -> np.ndarray:
        """The hand's ``(m,)`` joint rates at v, zero where locked."""
        rates = np.zeros(len(self.locked))
        rates[self.free] = v[self.finger_v]
        return rates


def simulated_chain(
    hand: HandModel, locked: Sequence[int] = (), joint_angles: object | None = None
) -> SimulatedChain:
    """The hand's chain with the joints ``locked`` fixed at their ``joint_angles``.

    Args:
        hand: the hand (three joints a finger, the object on a free joint).
        locked: indices in the hand's joint order of the joints to lock.
        joint_angles: ``(m,)`` the hand's joint angles the locked joints keep [rad]
            (needed when any is locked).

    Raises:
        InvalidInput: a joint index out of range, or locked joints without their angles.
    """
    import pinocchio as pin

    chain_indices(hand)  # checks the fingers and the object joint
    count = hand.joint_count
    mask = np.zeros(count, dtype=bool)
    for index in locked:
        if not 0 <= int(index) < count:
            raise InvalidInput("locked joints", f"joint index {index} outside 0..{count - 1}")
        mask[int(index)] = True
    angles = np.full(count, np.nan)
    if mask.any():
        if joint_angles is None:
            raise InvalidInput("locked joints", "locking joints needs the angles they keep")
        angles[mask] = np.asarray(joint_angles, dtype=float).reshape(count)[mask]
        ids = [hand.model.getJointId(hand.joint_names[i]) for i in np.flatnonzero(mask)]
        reference = hand.configuration(np.nan_to_num(angles))
        model = pin.buildReducedModel(hand.model, ids, reference)
    else:
        model = pin.Model(hand.model)  # a copy: the hand's own model keeps its gravity
    model.gravity = pin.Motion.Zero()
    free = [model.getJointId(hand.joint_names[i]) for i in np.flatnonzero(~mask)]
    joint = model.getJointId(hand.object_joint)
    q0, v0 = model.idx_qs[joint], model.idx_vs[joint]
    return SimulatedChain(
        model,
        mask,
        angles,
        np.array([model.idx_qs[i] for i in free], dtype=int),
        np.array([model.idx_vs[i] for i in free], dtype=int),
        slice(q0, q0 + 7),
        slice(v0, v0 + 6),
        int(joint),
        tuple(f.tip_frame for f in hand.fingers),
        tuple(f.contact_frame for f in hand.fingers),
    )
