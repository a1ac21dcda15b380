"""Statics at a fixed ratio r as affine functions of the spring parameters (the fast path).

The search's fast path is the paper's square solve: point contacts, one actuator per object
DoF, a cable over two joints of each finger.

With ``c_tau = -K (theta - delta)`` the spring torques of the cable's joints a and b (for the
paper's hand 2 and 3) are linear in ``x = (1, K_a, K_a delta_a, K_b, K_b delta_b)``; the
actuation ``e = J_a^-T (-F_ext - J^T c_tau)`` (eq. 6, with eq. 13's ``J_a^T``), the joint
torques ``tau = C e + c_tau`` and the fingertip forces are then linear in ``x`` too. One
square solve with five right-hand sides per configuration and r gives every quantity the
feasibility test needs, for any springs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from ..statics import Design, Load, LoadBox, hand_actuation, tangent_frames
from ..statics.square import solve_nonsingular
from .space import design_space

BASIS = ("1", "K_a", "K_a*delta_a", "K_b", "K_b*delta_b")


@dataclass(frozen=True)
class AffineStatics:
    """Feasibility quantities of N grasps at one ratio, affine in :data:`BASIS`.

    Row layout of ``coefficients`` (``Q = c + a + 3 n`` rows):
    ``[0, c)`` the efforts of the ``c`` cable actuators (feasible: all > 0);
    ``[c, c + a)`` the ``a`` actuation torques (their |.| sum is the overall torque);
    ``[c + a, c + a + n)`` the normal forces n_k . F_k (> 0);
    then per finger k two tangential components (t1_k . F_k, t2_k . F_k) of F_k, with
    ``(t1_k, t2_k, n_k)`` orthonormal (feasible: their norm <= mu times the normal force).

    Attributes:
        coefficients: ``(N, Q, 5)``, columns in :data:`BASIS` order.
        valid: ``(N,)`` the grasp is not singular (finite screws, cond(J_a^T) below
            ``statics.square.SINGULAR_CONDITION``); invalid grasps are never feasible.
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
        """First row of the normal forces."""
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
        normal = values[..., start : start + n]
        tangential = values[..., start + n :].reshape(*values.shape[:2], n, 2)
        in_cone = (normal > 0) & (
            np.einsum("npkt,npkt->npk", tangential, tangential) <= self.friction**2 * normal**2
        )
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
    a, dof = len(hand.actuators), 6
    if a != dof:
        raise InvalidInput(
            "actuation",
            f"{a} actuators: the design search solves eq. (6) square, one actuator per object "
            f"DoF ({dof})",
        )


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
    """
    n, s = hand.finger_count, hand.joints_per_finger
    if spring_joints is None:
        spring_joints = design_space(hand).spring_joints
    check_fast_path(hand, spring_joints)
    coupling = hand.coupling_matrix(ratio)
    a = coupling.shape[1]
    finite = np.all(np.isfinite(screws), axis=(1, 2))
    screws = np.where(np.isfinite(screws), screws, 0.0)
    ja = np.where(finite[:, None, None], screws @ coupling, np.eye(a))
    spring = _spring_torques(joint_angles, spring_joints, fixed, n, s)
    rhs = -np.einsum("nij,bnj->nib", screws, spring)  # (N, 6, 5)
    rhs[:, :, 0] -= load.about_palm(positions)
    effort, valid = solve_nonsingular(ja, rhs)
    valid &= finite
    joint_torques = np.einsum("ja,nab->njb", coupling, effort) + spring.transpose(1, 2, 0)
    first_reduction = np.array([act.reductions[0] for act in hand.actuators])
    actuation = effort * first_reduction[None, :, None]
    normal_force, tangential = _contact_forces(
        screws, joint_torques, positions, contact_points, n, s
    )
    cables = hand_actuation(hand, "cable").pull_only
    coefficients = np.concatenate([effort[:, cables], actuation, normal_force, tangential], axis=1)
    return AffineStatics(
        np.ascontiguousarray(coefficients),
        valid,
        int(cables.sum()),
        a,
        n,
        float(ratio),
        float(fixed.friction),
    )


def _spring_torques(
    joint_angles: np.ndarray, spring_joints: tuple[int, ...], fixed: Design, n: int, s: int
) -> np.ndarray:
    """``(5, N, m)`` the joint spring torques ``c_tau`` per :data:`BASIS` column.

    Of ``n`` fingers of ``s`` joints: the cable's joints a and b of every finger take
    ``-K theta + K delta`` (columns 1-2 and 3-4); every other joint keeps the ``fixed`` spring,
    in the constant column 0.
    """
    batch, m = joint_angles.shape
    spring = np.zeros((len(BASIS), batch, m))
    free = np.ones(m, dtype=bool)
    for joint, (k_col, kd_col) in zip(spring_joints, ((1, 2), (3, 4)), strict=True):
        columns = np.arange(n) * s + joint
        free[columns] = False
        spring[k_col][:, columns] = -joint_angles[:, columns]
        spring[kd_col][:, columns] = 1.0
    spring[0][:, free] = (-fixed.stiffness * (joint_angles - fixed.rest_angles))[:, free]
    return spring


def _contact_forces(
    screws: np.ndarray,
    joint_torques: np.ndarray,
    positions: np.ndarray,
    contact_points: np.ndarray,
    n: int,
    s: int,
) -> tuple[np.ndarray, np.ndarray]:
    """The fingertip forces of the joint torques, along each contact's normal and tangents.

    Args:
        screws: ``(N, 6, m)`` J^T, moments about the palm origin (finite).
        joint_torques: ``(N, m, B)`` per basis column.
        positions: ``(N, 3)`` object positions, palm frame.
        contact_points: ``(N, n, 3)`` palm frame; the normal points to the object's centre.
        n: fingers.
        s: joints a finger.

    Returns:
        ``(N, n, B)`` the normal forces and ``(N, 2 n, B)`` the two tangential components per
        finger.
    """
    batch, columns = len(screws), joint_torques.shape[-1]
    force_columns = screws[:, :3, :].reshape(batch, 3, n, s)
    forces = np.einsum(
        "nikj,nkjb->nkib", force_columns, joint_torques.reshape(batch, n, s, columns)
    )
    inward = positions[:, None, :] - contact_points
    normals = inward / np.linalg.norm(inward, axis=2, keepdims=True)
    first, second = tangent_frames(normals)
    normal_force = np.einsum("nki,nkib->nkb", normals, forces)
    tangential = np.stack(
        [np.einsum("nki,nkib->nkb", t, forces) for t in (first, second)], axis=2
    ).reshape(batch, 2 * n, columns)
    return normal_force, tangential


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
