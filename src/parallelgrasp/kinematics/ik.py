"""Inverse and forward kinematics of the closed hand-object chain, batched over N.

Two paths produce the same arrays: the closed form of the paper's U-R-S finger (eqs. 9-11,
:mod:`.urs`) and a numeric one through Pinocchio for any hand whose fingers have three joints
(:mod:`.numeric`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from .chains import LIMIT_SLACK, finger_ranks, pinocchio_fingertips
from .coupled import coupled_ik
from .methods import resolve_method
from .numeric import solve_fingers
from .poses import as_batch, check_rotations, contact_points
from .urs import closed_form_ik, urs_fingertips, urs_geometry

# Finger status codes of an IK solution.
REACHED = 0
OUT_OF_REACH = 1
JOINT_LIMIT = 2
BELOW_PALM = 3
NO_CONVERGENCE = 4
OFF_SURFACE = 5
STATUS_TEXT = {
    REACHED: "reached",
    OUT_OF_REACH: "out of reach (the contact is farther than the finger can stretch)",
    JOINT_LIMIT: "needs a joint angle outside its limits",
    BELOW_PALM: "fingertip below the palm plane",
    NO_CONVERGENCE: "no solution in the assembly mode within the joint limits",
    OFF_SURFACE: (
        "no solution within the joint limits: its joints move the fingertip in fewer than "
        "three directions at every configuration (two joints, or parallel axes: a planar "
        "finger), so it reaches only contacts on the surface they sweep (to 1e-6 of its reach)"
    ),
}


@dataclass(frozen=True)
class IKSolution:
    """Inverse kinematics of N poses.

    Attributes:
        joint_angles: ``(N, m)`` finger-major joint angles [rad]; NaN where a finger fails.
        contact_points: ``(N, n, 3)`` contact points c_k, palm frame.
        finger_status: ``(N, n)`` status codes (``REACHED``, ``OUT_OF_REACH``, ...).
        jacobians: ``(N, n, 6, s)`` fingertip Jacobians at the solutions, linear then angular
            rows, palm axes (NaN where a finger fails), when the numeric path computed them;
            None from the closed form.
    """

    joint_angles: np.ndarray
    contact_points: np.ndarray
    finger_status: np.ndarray
    jacobians: np.ndarray | None = None

    @property
    def reachable(self) -> np.ndarray:
        """``(N,)`` True where every finger reaches its contact: the kinematic workspace."""
        return np.all(self.finger_status == REACHED, axis=1)

    def failures(self, index: int, finger_names: tuple[str, ...]) -> list[str]:
        """Readable reasons why pose ``index`` is unreachable, one per failing finger."""
        return [
            f"{name} {STATUS_TEXT[int(code)]}"
            for name, code in zip(finger_names, self.finger_status[index], strict=True)
            if code != REACHED
        ]


def kinematic_failures(
    hand: HandModel, joint_angles: np.ndarray, contacts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The kinematic-workspace rule on configurations found by any means (IK, forward, play).

    A configuration is in the kinematic workspace when (besides solving the IK in the
    assembly mode) every joint is within the model's limits (when they are enforced) and every
    fingertip is on or above the palm plane, both to :data:`.chains.LIMIT_SLACK`.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` [rad]; NaN (an unsolved finger) is never beyond a limit.
        contacts: ``(N, n, 3)`` contact points, palm frame.

    Returns:
        ``(N, m)`` the joints beyond their limits and ``(N, n)`` the fingertips below the palm.
    """
    with np.errstate(invalid="ignore"):
        beyond = (joint_angles < hand.lower - LIMIT_SLACK) | (
            joint_angles > hand.upper + LIMIT_SLACK
        )
    return beyond, contacts[..., 2] < -LIMIT_SLACK


def inverse_kinematics(
    hand: HandModel,
    positions: object,
    rotations: object,
    method: str = "closed_form",
    tolerance: float = 1e-13,
    max_iterations: int = 40,
    joint_limits: bool = True,
    neighbours: object = None,
) -> IKSolution:
    """Joint angles that put every fingertip on its contact point, in the assembly mode.

    Never raises for an unreachable pose: the pose is marked in ``finger_status``.

    Args:
        hand: the hand.
        positions: ``(N, 3)`` object positions p, palm frame.
        rotations: ``(N, 3, 3)`` object orientations R, palm from object.
        method: ``"closed_form"`` (eqs. 9-11, U-R-S fingers), ``"pinocchio"`` (numeric, any
            hand with three joints a finger; a hand with couplings is solved in its
            independent coordinates, :mod:`.coupled`) or ``"auto"`` (see :mod:`.methods`).
        tolerance: numeric path, fingertip position error to stop at.
        max_iterations: numeric path, Newton steps per attempt.
        joint_limits: reject solutions outside the model's joint limits. ``False`` keeps
            every real solution in the assembly mode: the paper's kinematic workspace, which
            discards only non-real solutions (Sec. III.A).
        neighbours: numeric path, ``(N,)`` for each pose the index of a nearby pose (-1 for
            none) whose solution warm-starts its IK (a grid's previous sample along an axis).
    """
    method = resolve_method(hand, method)
    if method == "closed_form" and hand.couplings:
        raise InvalidInput(
            "method", "the closed form (eqs. 9-11) solves each finger's joints freely; this "
            "hand's joints are coupled: use 'pinocchio' or 'auto'"
        )  # fmt: skip
    positions = as_batch(positions, "position", (3,))
    rotations = check_rotations(rotations)
    if len(positions) != len(rotations):
        raise InvalidInput("pose", f"{len(positions)} positions but {len(rotations)} rotations")
    contacts = contact_points(hand, positions, rotations)
    jacobians = None
    if method == "closed_form":
        angles, in_reach = closed_form_ik(hand, contacts)
    elif hand.couplings:  # the fingers share coordinates: one problem in u, not n
        angles, in_reach, jacobians = coupled_ik(
            hand, contacts, tolerance, max_iterations, joint_limits
        )
    else:
        if neighbours is not None:
            neighbours = np.asarray(neighbours)
            if neighbours.shape != (len(contacts),):
                raise InvalidInput("neighbours", f"expected shape ({len(contacts)},)")
        angles, in_reach, jacobians = _numeric_ik(
            hand, contacts, tolerance, max_iterations, joint_limits, neighbours
        )
    status = _finger_status(hand, method, contacts, angles, in_reach, joint_limits)
    failed = np.repeat(status != REACHED, hand.finger_joint_counts, axis=1)
    angles = np.where(failed, np.nan, angles)
    if jacobians is not None:
        jacobians = np.where((status != REACHED)[..., None, None], np.nan, jacobians)
    return IKSolution(angles, contacts, status, jacobians)


def _finger_status(hand, method, contacts, angles, in_reach, joint_limits) -> np.ndarray:
    """``(N, n)`` each finger's status code: reached, or the first reason it is not."""
    beyond, below = kinematic_failures(hand, angles, contacts)
    within = np.stack([~beyond[:, c].any(axis=1) for c in hand.finger_columns], axis=1)
    status = np.full((len(angles), hand.finger_count), REACHED, dtype=np.int8)
    status[below] = BELOW_PALM
    if joint_limits:
        status[~within] = JOINT_LIMIT
    status[~in_reach] = OUT_OF_REACH if method == "closed_form" else NO_CONVERGENCE
    if method != "closed_form" and not hand.couplings:  # a rank-deficient finger's cause
        deficient = finger_ranks(hand).ranks < 3
        status[~in_reach & deficient[None, :]] = OFF_SURFACE
    return status


def _numeric_ik(hand, contacts, tolerance, max_iterations, joint_limits, neighbours):
    """:func:`.numeric.solve_fingers` on each group of fingers of one joint count.

    Returns:
        ``(N, m)`` angles, ``(N, n)`` solved, ``(N, n, 6, s)`` fingertip Jacobians (``s`` the
        most joints of a finger; a shorter finger's extra columns are zero).
    """
    groups = hand.finger_groups()
    if len(groups) == 1:
        return solve_fingers(hand, contacts, tolerance, max_iterations, joint_limits, neighbours)
    batch = len(contacts)
    angles = np.full((batch, hand.joint_count), np.nan)
    solved = np.zeros((batch, hand.finger_count), dtype=bool)
    jacobians = np.zeros((batch, hand.finger_count, 6, hand.max_joints))
    for fingers, sub in groups:
        found, ok, jac = solve_fingers(
            sub, contacts[:, list(fingers)], tolerance, max_iterations, joint_limits, neighbours
        )
        columns = np.concatenate([hand.finger_columns[k] for k in fingers])
        angles[:, columns] = found
        solved[:, list(fingers)] = ok
        jacobians[:, list(fingers), :, : sub.max_joints] = jac
    return angles, solved, jacobians


# ---------------------------------------------------------------------------------------------
# Forward kinematics and loop constraints


def fingertip_positions(
    hand: HandModel, joint_angles: object, method: str = "pinocchio"
) -> np.ndarray:
    """Fingertip positions ``(N, n, 3)``, palm frame, from ``joint_angles (N, m)`` [rad].

    ``method``: ``"pinocchio"`` (frame placements), ``"closed_form"`` (eqs. 10-11) or ``"auto"``.
    """
    method = resolve_method(hand, method)
    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    if method == "closed_form":
        return urs_fingertips(urs_geometry(hand), joint_angles)[0]
    return pinocchio_fingertips(hand, joint_angles)


def forward_kinematics(
    hand: HandModel, joint_angles: object, method: str = "pinocchio"
) -> tuple[np.ndarray, np.ndarray]:
    """FK of eq. (2): the object pose that puts the contact points on the fingertips.

    The pose is the least-squares rigid fit (Kabsch) of the object's contact points onto the
    fingertips; it is exact wherever the loop constraints H(theta) = 0 hold.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` joint angles [rad].
        method: ``"pinocchio"``, ``"closed_form"`` or ``"auto"``, for the fingertips.

    Returns:
        p ``(N, 3)`` and R ``(N, 3, 3)``, palm frame.
    """
    tips = fingertip_positions(hand, joint_angles, method)
    local = hand.contact_points
    local_centre = local.mean(axis=0)
    tip_centre = tips.mean(axis=1)
    cross = np.einsum("ki,nkj->nij", local - local_centre, tips - tip_centre[:, None, :])
    u, _, vt = np.linalg.svd(cross)
    flip = np.sign(np.linalg.det(np.einsum("nij,njk->nik", u, vt)))
    correction = np.ones((len(tips), 3))
    correction[:, 2] = flip
    rotations = np.einsum("nji,nj,nkj->nik", vt, correction, u)
    positions = tip_centre - rotations @ local_centre
    return positions, rotations


def loop_residual(hand: HandModel, joint_angles: object, method: str = "pinocchio") -> np.ndarray:
    """H(theta): ``|c_i - c_j|^2 - |c~_i - c~_j|^2`` for every finger pair, ``(N, n(n-1)/2)``.

    For the paper's hand the constraint reads ``|c_i - c_j|^2 = 3 R_o^2``.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` joint angles [rad].
        method: ``"pinocchio"``, ``"closed_form"`` or ``"auto"``, for the fingertips (palm
            frame).
    """
    tips = fingertip_positions(hand, joint_angles, method)
    i, j = np.triu_indices(hand.finger_count, k=1)
    local = hand.contact_points
    target = np.sum((local[i] - local[j]) ** 2, axis=-1)
    return np.sum((tips[:, i] - tips[:, j]) ** 2, axis=-1) - target


def contact_constraints(hand: HandModel) -> list[tuple[object, object]]:
    """Per finger a Pinocchio ``RigidConstraintModel`` (CONTACT_3D) and its data.

    Each ties the fingertip frame to the object's contact frame (the finger's ``tip_frame``
    and ``contact_frame``): the residual is ``-c1Mc2.translation`` in the tip frame and
    ``pinocchio.getConstraintJacobian`` its Jacobian.
    """
    import pinocchio as pin

    model = hand.model
    constraints = []
    for finger in hand.fingers:
        tip = model.frames[model.getFrameId(finger.tip_frame)]
        contact = model.frames[model.getFrameId(finger.contact_frame)]
        constraint = pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D,
            model,
            tip.parentJoint,
            tip.placement,
            contact.parentJoint,
            contact.placement,
            pin.LOCAL,
        )
        constraints.append((constraint, constraint.createData()))
    return constraints


def contact_constraint_residual(
    hand: HandModel, joint_angles: object, positions: object, rotations: object
) -> np.ndarray:
    """Residual of the closed-loop contact constraints through Pinocchio's constraint models.

    One ``RigidConstraintModel`` (CONTACT_3D) per finger ties the fingertip frame to the
    object's contact frame, the object being the model's free body at pose (p, R). The frames
    are each finger's ``tip_frame`` and ``contact_frame``; the ``<loop>`` elements of the
    bundled models are not read.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` joint angles [rad].
        positions: ``(N, 3)`` object positions p, palm frame.
        rotations: ``(N, 3, 3)`` object orientations R, palm from object.

    Returns:
        ``(N, n, 3)`` contact-point gap, expressed in the fingertip frame.
    """
    import pinocchio as pin

    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    positions = as_batch(positions, "position", (3,))
    rotations = check_rotations(rotations)
    model = hand.model
    data = model.createData()
    constraints = contact_constraints(hand)
    gaps = np.empty((len(joint_angles), hand.finger_count, 3))
    for i, (angles, p, rotation) in enumerate(zip(joint_angles, positions, rotations, strict=True)):
        quaternion = pin.Quaternion(rotation).coeffs()  # x, y, z, w
        q = hand.configuration(angles, np.concatenate([p, quaternion]))
        pin.forwardKinematics(model, data, q)
        for k, (constraint, cdata) in enumerate(constraints):
            constraint.calc(model, data, cdata)
            gaps[i, k] = -cdata.c1Mc2.translation
    return gaps
