"""Statics at a fixed ratio r as affine functions of the spring parameters (the fast path).

The search's fast path is the paper's square solve: point contacts, one actuator per object
DoF, a cable over two joints of each finger.

With ``c_tau = -K (theta - delta)`` the spring torques of the cable's joints a and b (for the
paper's hand 2 and 3) are linear in ``x = (1, K_a, K_a delta_a, K_b, K_b delta_b)``; the
efforts, joint torques and contact wrenches of the grasp problem are then linear in ``x`` too.
The grasp problem is built once per ratio (:func:`parallelgrasp.statics.build_problem`, the
other springs and the load in its constant column) and its square solve
(:func:`parallelgrasp.statics.square.square_solution`) takes the four spring columns as joint
torque columns: every row below is read from the problem's own solution and cone, and the
singular grasps are the problem's.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from ..statics import (
    Design,
    Load,
    LoadBox,
    PointContact,
    build_problem,
    cone_holds,
    finger_joint_positions,
    hand_actuation,
)
from ..statics.problem import GraspProblem
from ..statics.solve import screw_jacobians
from ..statics.square import SquareSolution, square_solution
from .space import design_space

BASIS = ("1", "K_a", "K_a*delta_a", "K_b", "K_b*delta_b")


@dataclass(frozen=True)
class AffineStatics:
    """Feasibility quantities of N grasps at one ratio, affine in :data:`BASIS`.

    Row layout of ``coefficients`` (``Q = c + a + 3 n`` rows):
    ``[0, c)`` the efforts of the ``c`` cable actuators (feasible: all > 0);
    ``[c, c + a)`` the ``a`` actuation torques (their |.| sum is the overall torque);
    ``[c + a, c + a + n)`` the head ``w_0`` of each contact's cone ``w = S lambda``
    (:meth:`parallelgrasp.statics.ContactModel.cone`: mu times the normal force);
    then per finger k its two tails ``w_1, w_2`` (the tangential force components): the
    contact is feasible where :func:`parallelgrasp.statics.cone_holds` holds on them.

    Attributes:
        coefficients: ``(N, Q, 5)``, columns in :data:`BASIS` order.
        valid: ``(N,)`` the grasp is not singular (:mod:`parallelgrasp.statics.singular`);
            invalid grasps are never feasible.
        cable_count, actuator_count, finger_count: ``c``, ``a``, ``n``.
        ratio: the transmission ratio r.
        friction: mu.
    """

    coefficients: np.ndarray
    valid: np.ndarray
    cable_count: int
    actuator_count: int
    finger_count: int
    ratio: float
    friction: float

    @property
    def normal_start(self) -> int:
        """First row of the cones' heads."""
        return self.cable_count + self.actuator_count

    def evaluate(
        self, parameter_sets: np.ndarray, torque_limit: float | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Feasibility and torques of every grasp under every parameter set.

        Args:
            parameter_sets: ``(P, 4)`` rows ``(K_a, delta_a, K_b, delta_b)``.
            torque_limit: feasible also needs every |actuation torque| <= this; None for none.

        Returns:
            ``feasible (N, P)``, ``actuation_torques (N, P, a)`` and ``overall_torque (N, P)``,
            the sum of |actuation torques|.
        """
        sets = np.atleast_2d(np.asarray(parameter_sets, dtype=float))
        k2, d2, k3, d3 = sets.T
        x = np.stack([np.ones_like(k2), k2, k2 * d2, k3, k3 * d3], axis=1)  # (P, 5)
        values = np.einsum("nqb,pb->npq", self.coefficients, x)
        c, a, n = self.cable_count, self.actuator_count, self.finger_count
        start = self.normal_start
        efforts = values[..., :c]
        actuation = values[..., c : c + a]
        heads = values[..., start : start + n]
        tails = values[..., start + n :].reshape(*values.shape[:2], n, 2)
        in_cone = cone_holds(heads, np.einsum("npkt,npkt->npk", tails, tails))
        feasible = self.valid[:, None] & (efforts > 0).all(axis=2) & in_cone.all(axis=2)
        if torque_limit is not None:
            feasible &= (np.abs(actuation) <= torque_limit).all(axis=2)
        return feasible, actuation, np.abs(actuation).sum(axis=2)


def check_fast_path(hand: HandModel, spring_joints: tuple[int, ...]) -> None:
    """Refuse a hand outside the compiled search: a cable over two joints, a square solve.

    Raises:
        InvalidInput: naming what the model has instead.
    """
    if len(spring_joints) != 2:
        joints = ", ".join(str(j + 1) for j in spring_joints)
        raise InvalidInput(
            "model",
            f"the compiled design search covers a cable over two joints; the cables of "
            f"{hand.name!r} drive joints {joints}",
        )
    if np.any(hand.pads):
        raise InvalidInput(
            "model",
            f"{hand.name!r} has fingertip pads: the compiled design search solves eq. (6) with "
            "the screws of the fingertip points, which a pad moves off the contact",
        )
    a, dof = len(hand.actuators), 6
    if a != dof:
        raise InvalidInput(
            "actuation",
            f"{a} actuators: the design search solves eq. (6) square, one actuator per object "
            f"DoF ({dof})",
        )


@dataclass(frozen=True)
class AffineSolution:
    """The grasp problem at one ratio and its square solve with the spring torque columns.

    Attributes:
        problem: the grasp problem (the searched springs zeroed in its constant column).
        solution: its square solve, ``efforts_per_torque`` and ``wrenches_per_torque`` one
            column per :data:`BASIS` entry past the constant.
        spring_masks: ``(2, m)`` the joints whose stiffness is ``K_a`` and ``K_b``.
        ratio: the cable ratio r.
    """

    problem: GraspProblem
    solution: SquareSolution
    spring_masks: np.ndarray
    ratio: float

    def wrenches(self) -> np.ndarray:
        """``(N, n, 3, 5)`` contact-frame force components, columns in :data:`BASIS` order."""
        s = self.solution
        return np.concatenate([s.wrenches[..., None], s.wrenches_per_torque], axis=3)

    def statics(self) -> AffineStatics:
        """The feasibility rows of :class:`AffineStatics`."""
        problem, solution = self.problem, self.solution
        actuation = problem.actuation
        efforts = np.concatenate([solution.efforts[..., None], solution.efforts_per_torque], axis=2)
        cone = np.einsum("pq,nkqb->nkpb", problem.cone()[0], self.wrenches())  # (N, n, 3, 5)
        batch, n = cone.shape[:2]
        coefficients = np.concatenate(
            [
                efforts[:, actuation.pull_only],
                efforts * actuation.first_reduction[None, :, None],
                cone[:, :, 0],
                cone[:, :, 1:].reshape(batch, 2 * n, len(BASIS)),
            ],
            axis=1,
        )
        return AffineStatics(
            np.ascontiguousarray(coefficients),
            ~solution.singular,
            int(actuation.pull_only.sum()),
            actuation.count,
            n,
            self.ratio,
            float(problem.friction),
        )


def affine_solution(
    hand: HandModel,
    joint_angles: np.ndarray,
    screws: np.ndarray,
    positions: np.ndarray,
    contact_points: np.ndarray,
    ratio: float,
    load: Load,
    fixed: Design,
    spring_joints: tuple[int, ...] | None = None,
    jacobians: np.ndarray | None = None,
) -> AffineSolution:
    """The grasp problem of N grasps at ratio r, solved square with the spring columns.

    Args: as :func:`affine_statics`.
    """
    if spring_joints is None:
        spring_joints = design_space(hand).spring_joints
    check_fast_path(hand, spring_joints)
    columns, masks = _spring_columns(hand, np.asarray(joint_angles, float), spring_joints)
    searched = masks.any(axis=0)
    base = dataclasses.replace(  # the searched springs live in the columns, not the constant
        fixed,
        stiffness=np.where(searched, 0.0, fixed.stiffness),
        rest_angles=np.where(searched, 0.0, fixed.rest_angles),
        ratio=float(ratio),
    )
    if jacobians is None:
        jacobians = screw_jacobians(np.asarray(screws, dtype=float), hand.finger_count)
    actuation = hand_actuation(hand, "cable", ratio)
    problem = build_problem(
        hand, joint_angles, jacobians, positions, contact_points, base, load, actuation,
        PointContact(), None, screws,
    )  # fmt: skip
    solution = square_solution(problem, torque_columns=columns)
    return AffineSolution(problem, solution, masks, float(ratio))


def affine_statics(
    hand: HandModel,
    joint_angles: np.ndarray,
    screws: np.ndarray,
    positions: np.ndarray,
    contact_points: np.ndarray,
    ratio: float,
    load: Load,
    fixed: Design,
    spring_joints: tuple[int, ...] | None = None,
    jacobians: np.ndarray | None = None,
) -> AffineStatics:
    """The affine statics of N grasps at ratio r.

    Args:
        hand: the hand (one actuator per object DoF, a cable over two joints a finger).
        joint_angles: ``(N, m)`` [rad].
        screws: ``(N, 6, m)`` J^T, moments about the palm origin.
        positions: ``(N, 3)`` object positions, palm frame.
        contact_points: ``(N, n, 3)`` palm frame.
        ratio: the cable ratio r.
        load: the external wrench.
        fixed: the springs of the joints the cables do not drive (usually the model's), and mu.
        spring_joints: the two joints (positions within a finger, 0-based) each cable drives
            (default: the model's, :func:`.space.design_space`).
        jacobians: ``(N, n, 6, s)`` fingertip Jacobians, as the maps have them (derived from
            the screws when omitted).
    """
    return affine_solution(
        hand, joint_angles, screws, positions, contact_points, ratio, load, fixed,
        spring_joints, jacobians,
    ).statics()  # fmt: skip


def _spring_columns(
    hand: HandModel, joint_angles: np.ndarray, spring_joints: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """The searched springs' torques ``(N, m, 4)`` and ``(2, m)`` the joints of K_a and K_b.

    A column per :data:`BASIS` entry past the constant.
    The cable's joints a and b of every finger take ``-K theta + K delta``: columns
    ``(K_a, K_a delta_a)`` and ``(K_b, K_b delta_b)``.
    """
    position = finger_joint_positions(hand)
    columns = np.zeros((*joint_angles.shape, len(BASIS) - 1))
    masks = np.zeros((2, hand.joint_count), dtype=bool)
    for index, (joint, first) in enumerate(zip(spring_joints, (0, 2), strict=True)):
        at = position == joint
        masks[index] = at
        columns[:, at, first] = -joint_angles[:, at]
        columns[:, at, first + 1] = 1.0
    return columns, masks


def box_affine_statics(
    hand: HandModel,
    joint_angles: np.ndarray,
    screws: np.ndarray,
    positions: np.ndarray,
    contact_points: np.ndarray,
    ratio: float,
    load: Load,
    fixed: Design,
    load_box: LoadBox | None = None,
    spring_joints: tuple[int, ...] | None = None,
) -> list[AffineStatics]:
    """The affine statics under the nominal load, then under each vertex of ``load_box``.

    The spring columns are the same for every load (the load enters the constant only).
    """
    loads = [load] + ([] if load_box is None or load_box.is_zero else load_box.vertices(load))
    args = (hand, joint_angles, screws, positions, contact_points, ratio)
    return [affine_statics(*args, each, fixed, spring_joints) for each in loads]


def evaluate_box(
    affines: list[AffineStatics], parameter_sets: np.ndarray, torque_limit: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`AffineStatics.evaluate` feasible under every load; torques of the nominal one."""
    feasible, actuation, overall = affines[0].evaluate(parameter_sets, torque_limit)
    for other in affines[1:]:
        feasible = feasible & other.evaluate(parameter_sets, torque_limit)[0]
    return feasible, actuation, overall
