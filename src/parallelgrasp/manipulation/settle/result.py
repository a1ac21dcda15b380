"""What a settle answers: the equilibrium reached, its statics and its stability."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ...kinematics import contact_points, fingertip_jacobians
from ...model import HandModel
from ...statics import Actuation, Design, Load, PointContact, build_problem
from ...statics.result import StaticsResult, assemble
from .general import LoopStability


class SettlePath(Protocol):
    """The equations a settle was solved on (the fast path's or the general loop's)."""

    hand: HandModel
    actuation: Actuation
    design: Design
    load: Load
    held: np.ndarray

    def stability(self, settled: Settled) -> LoopStability:
        """The restricted stiffness and stability where it settled."""


@dataclass(frozen=True)
class Settled:
    """The equilibrium the object settles at.

    Attributes:
        position: ``(3,)``; rotation ``(3, 3)``; pose ``(6,)`` PX PY PZ YAW PITCH ROLL, palm
            frame.
        joint_angles: ``(m,)`` [rad]; a coupled joint on its leader, ``theta = E u + c``.
        efforts: ``(a,)`` every actuator's effort there (the held ones' reactions).
        coordinates: ``(a,)`` every actuator's coordinate ``s = T^T theta``.
        gradient_norm: max |gradient of the potential on the manifold| there (the net wrench
            on the object, force and moment, on the fast path; the balance of every
            coordinate and the object on the general one).
        input_residual: max |s_held - u_held|.
        iterations: Newton steps.
        path: ``"fast"`` (the fingers follow the contacts uniquely: Newton on the object pose)
            or ``"loop"`` (the KKT system on the closed loop's coordinates).
    """

    position: np.ndarray
    rotation: np.ndarray
    pose: np.ndarray
    joint_angles: np.ndarray
    efforts: np.ndarray
    coordinates: np.ndarray
    gradient_norm: float
    input_residual: float
    iterations: int
    path: str
    _equations: SettlePath
    _point: object

    def statics(self) -> StaticsResult:
        """The grasp there with these efforts: its contact forces, cones and cables."""
        equations = self._equations
        return settled_statics(
            equations.hand, self.joint_angles, self.position, self.rotation, self.efforts,
            equations.design, equations.load, equations.actuation,
        )  # fmt: skip

    def stability(self) -> LoopStability:
        """The stiffness on the free motions there and whether the grasp stays."""
        return self._equations.stability(self)


def settled_statics(
    hand: HandModel,
    joint_angles: np.ndarray,
    position: np.ndarray,
    rotation: np.ndarray,
    efforts: np.ndarray,
    design: Design,
    load: Load,
    actuation: Actuation,
) -> StaticsResult:
    """The grasp problem at a settled configuration, its contact forces for these efforts.

    The forces solve the problem's own equilibrium rows ``A [lambda; e] = b`` with the
    efforts known (least squares: the rows are consistent at an equilibrium, and with position
    couplings there are more rows than forces).

    Args:
        hand: the hand.
        joint_angles: ``(m,)`` [rad].
        position: ``(3,)`` the object's centre, palm frame.
        rotation: ``(3, 3)`` the object's orientation, palm frame.
        efforts: ``(a,)`` every actuator's effort.
        design: springs and ratio.
        load: the external load.
        actuation: the actuators (T).
    """
    contacts = contact_points(hand, position[None], rotation[None])
    jacobians = fingertip_jacobians(hand, joint_angles[None], angular=True, with_tips=False)[0]
    problem = build_problem(
        hand, joint_angles[None], jacobians, position[None], contacts, design, load, actuation,
        PointContact(),
    )  # fmt: skip
    matrix, rhs = problem.equality_system()
    wrench_count = matrix.shape[2] - actuation.count
    forces = np.linalg.lstsq(
        matrix[0, :, :wrench_count], rhs[0] - matrix[0, :, wrench_count:] @ efforts, rcond=None
    )[0]
    solved = np.ones(1, dtype=bool)
    wrenches = forces.reshape(1, problem.finger_count, problem.components)
    return assemble(problem, efforts[None], wrenches, ~solved, solved, "settle")
