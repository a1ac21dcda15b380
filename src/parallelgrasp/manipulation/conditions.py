"""What a manipulation is computed under, actuator coordinates, and the object's pose metric.

Actuator coordinates come from the transmission: a linear transmission ``a_tau = T e`` does
virtual work ``e . ds = a_tau . dtheta``, so the coordinate paired with the efforts is
``s = T^T theta`` (zero at theta = 0). For the paper's hand ``T`` has per finger a column
``(1, 0, 0)`` (the base drive) and ``(0, 1, r)`` (the cable), so ``s = (theta_k1,
theta_k2 + r theta_k3)``; for a motor a joint (``actuation="full"``) ``T = I`` and the
coordinates are the joint angles. Nothing here knows the paper's hand: ``T`` is the model's.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..kinematics import as_batch, resolve_method, rotation_matrices
from ..model import HandModel
from ..statics import (
    DEFAULT_OBJECTIVE,
    PAPER_LOAD,
    Actuation,
    ContactModel,
    Design,
    Load,
    Objective,
    hand_actuation,
    hand_contact,
    hand_design,
)
from ..workspace import deficient_mobility

HOME_POSE = (0.0, 0.0, 1.15, 0.0, 0.0, 0.0)  # the paper's home grasp: p = (0, 0, 1.15), R = I


@dataclass(frozen=True)
class Conditions:
    """How grasps along a manipulation are solved: the statics' settings and the IK's.

    Attributes:
        design: springs, ratio, mu; ``None``: the model's (see :meth:`for_hand`).
        load: the external wrench.
        actuation: ``"cable"`` (the model's transmissions) or ``"full"`` (a motor a joint).
        contact: the contact model; ``None``: the model's (see :meth:`for_hand`).
        torque_limit: per-actuator limit on |actuation torque|; None for none.
        method: ``"auto"``, ``"closed_form"`` or ``"pinocchio"`` (IK, Jacobians, screws).
        joint_limits: grasps must respect the model's joint limits.
        objective: which member of an indeterminate grasp's family the statics report
            (:mod:`parallelgrasp.statics.objectives`).
    """

    design: Design | None = None
    load: Load = PAPER_LOAD
    actuation: str = "cable"
    contact: ContactModel | None = None
    torque_limit: float | None = None
    method: str = "auto"
    objective: Objective = DEFAULT_OBJECTIVE
    joint_limits: bool = True

    def for_hand(self, hand: HandModel) -> Conditions:
        """A copy with the model's design filled in and the method resolved for ``hand``."""
        return dataclasses.replace(
            self,
            design=self.design if self.design is not None else hand_design(hand),
            contact=self.contact if self.contact is not None else hand_contact(hand),
            method=resolve_method(hand, self.method),
        )

    def actuators(self, hand: HandModel) -> Actuation:
        """The actuation of these conditions (its ``coupling`` is the transmission T)."""
        ratio = None if self.design is None else self.design.ratio
        return hand_actuation(hand, self.actuation, ratio)

    def statics_options(self) -> dict[str, object]:
        """Keyword arguments of :func:`parallelgrasp.statics.solve_statics`."""
        return {
            "actuation": self.actuation,
            "contact": self.contact,
            "torque_limit": self.torque_limit,
            "objective": self.objective,
        }


def actuator_coordinates(actuation: Actuation, joint_angles: object) -> np.ndarray:
    """``(N, a)`` actuator coordinates ``s = T^T theta`` of ``joint_angles (N, m)`` [rad]."""
    joint_angles = np.asarray(joint_angles, dtype=float)
    return joint_angles @ actuation.coupling


def contact_radius(hand: HandModel) -> float:
    """The largest distance of a contact from the object's origin (object frame).

    The contacts on the surface (:attr:`HandModel.surface_points`: where the pads touch),
    which a pad anchored for a motion keeps: the same radius for the hand and its anchored
    hand.
    """
    return float(np.linalg.norm(hand.surface_points, axis=1).max())


def rotation_angles(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """``(N,)`` angle [rad] of the relative rotation ``first^T second``, ``(N, 3, 3)`` each.

    From ``|R1 - R2|_F = 2 sqrt(2) sin(theta / 2)``: exact to rounding near theta = 0, where
    the arccos of the trace loses half the digits (1e-8 for equal rotations).
    """
    chord = np.linalg.norm(first - second, axis=(1, 2)) / (2.0 * np.sqrt(2.0))
    return 2.0 * np.arcsin(np.clip(chord, 0.0, 1.0))


def pose_distance(hand: HandModel, first: object, second: object) -> np.ndarray:
    """``(N,)`` ``|dp| + rho theta`` between poses, rho = :func:`contact_radius`.

    Args:
        hand: the hand (its contact radius).
        first: ``(N, 6)`` poses ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad].
        second: ``(N, 6)`` poses, likewise.

    It bounds how far any contact point moves: ``|dc_k| = |dp + dR c~_k| <= |dp| + theta
    |c~_k|``. The path's step bound is stated in this metric [model length].
    """
    first, second = as_batch(first, "pose", (6,)), as_batch(second, "pose", (6,))
    r1 = rotation_matrices(first[:, 3], first[:, 4], first[:, 5])
    r2 = rotation_matrices(second[:, 3], second[:, 4], second[:, 5])
    shift = np.linalg.norm(second[:, :3] - first[:, :3], axis=1)
    return shift + contact_radius(hand) * rotation_angles(r1, r2)


def interpolate_poses(start: object, goal: object, fractions: object) -> np.ndarray:
    """Poses ``(K, 6)`` on the straight path: p linear, R along the geodesic (slerp).

    Args:
        start: ``(6,)`` ``[px, py, pz, yaw, pitch, roll]``, palm frame [rad].
        goal: ``(6,)``, likewise.
        fractions: ``(K,)`` in [0, 1]; 0 gives ``start``, 1 ``goal`` (exactly).
    """
    from scipy.spatial.transform import Rotation

    from ..kinematics import euler_angles

    start = as_batch(start, "pose", (6,))[0]
    goal = as_batch(goal, "pose", (6,))[0]
    t = np.asarray(fractions, dtype=float).reshape(-1)
    r0 = rotation_matrices(start[3], start[4], start[5])[0]
    r1 = rotation_matrices(goal[3], goal[4], goal[5])[0]
    rotvec = Rotation.from_matrix(r0.T @ r1).as_rotvec()
    relative = Rotation.from_rotvec(t[:, None] * rotvec).as_matrix()
    poses = np.empty((len(t), 6))
    poses[:, :3] = start[:3] + t[:, None] * (goal[:3] - start[:3])
    poses[:, 3:] = euler_angles(np.einsum("ij,njk->nik", r0, relative))
    poses[t == 0.0] = start  # the ends exactly as given (Euler angles are not unique)
    poses[t == 1.0] = goal
    return poses


def refuse_structure(hand: HandModel, what: str) -> None:
    """Refuse, in one line, to move the object of a hand that is a structure.

    A hand whose couplings leave its grasp no mobility (Romeo's left hand: one coordinate for
    twelve joints) holds the object at the configuration built for it and cannot move it; a
    forward problem, a path or a settle would be an empty search.

    Raises:
        InvalidInput: ``what`` cannot be asked of such a hand.
    """
    if not hand.couplings:
        return
    mobility = deficient_mobility(hand)
    if mobility is not None and mobility.is_structure:
        raise InvalidInput(
            what,
            f"{hand.name} is a structure with the contacts held ({mobility.coordinates} "
            "coordinate(s), mobility 0): it holds its object at its home grasp and cannot move "
            "it (see info)",
        )
