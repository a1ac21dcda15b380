"""The stiffness of a grasp: K = -dW/dx at an equilibrium the grasp problem solved.

Convention: ``x = (dp, dphi)`` displaces the object, ``dp`` its centre and ``dphi`` a rotation
vector, both in the palm frame, ``R = exp([dphi]) R0``; the fingers follow through the closed
loop with the contacts held where they are (points fixed on the fingertip and on the object:
the paper's spherical joints); ``W`` is the net wrench on the object from the joints, springs,
actuators and the load, its force and its moment about the object centre, in the palm frame.

With point contacts and three revolute joints a finger (``J_k`` the 3 x 3 fingertip linear
Jacobian, ``r_k = c_k - p``, ``C_k = [I; [r_k]x]``) the loop gives
``dtheta_k = J_k^-1 C_k^T dx`` and the finger's equilibrium ``J_k^T f_k = tau_k`` gives the
force on the object ``f_k``. Differentiating ``W = sum_k C_k f_k + W_load``:

    K = P (K_theta + H) P^T  -  sum_k [[0, 0], [0, [f_k]x [r_k]x]]  -  dW_load/dx

- ``P = [C_1 J_1^-T ... C_n J_n^-T]`` (6 x m): the screws with moments about the object
  centre; ``P^T`` maps dx to dtheta;
- ``K_theta = diag(K_j) + T diag(k_a) T^T``: the joint springs and the series-elastic
  actuators (force sources add nothing: their efforts stay);
- ``H = blockdiag(H_k)``, ``(H_k)_ij = f_k . dJ_i/dtheta_j`` with, for revolute joints of axes
  ``z_i`` (the angular columns of the fingertip Jacobian), ``dJ_i/dtheta_j = z_min(i,j) x
  J_max(i,j)``: the change of the screws under the joint torques (the load-dependent term:
  squeezing with constant forces destabilises);
- the second term: the contacts' moment arms turning with the object;
- the load: a constant force at the object centre adds nothing; the palm-moment reading
  (``F_ext`` moment about the palm origin held constant) adds ``[[0, 0], [-[f]x, 0]]``.

Every force here derives from a potential except a constant couple and the palm-moment
reading: then K is symmetric at equilibrium; otherwise its antisymmetric part is
``[[0, 0], [0, -[M]x / 2]]`` from the couple ``M`` the fingers balance (about the centre),
plus the palm reading's load term. ``docs/stiffness.md`` derives it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..kinematics import cross
from ..statics import Load, StaticsResult
from .actuators import ActuatorModel, actuator_springs


def skew(vectors: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` the cross-product matrices ``[v]x`` of ``vectors (..., 3)``, any frame."""
    out = np.zeros((*vectors.shape[:-1], 3, 3))
    x, y, z = vectors[..., 0], vectors[..., 1], vectors[..., 2]
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -z, y, -x
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = z, -y, x
    return out


def check_stiffness_problem(statics: StaticsResult) -> None:
    """Refuse, in one line, what the stiffness here does not model.

    Raises:
        InvalidInput: a contact that transmits a moment, a finger of other than three
            joints, position couplings, or a problem without the fingertip Jacobians'
            angular rows.
    """
    problem = statics.problem
    if problem.contact.transmits_moment:
        raise InvalidInput(
            "contact",
            f"the stiffness holds each contact as a point fixed on both bodies; a "
            f"{problem.contact.name} contact transmits a moment (use --contact point)",
        )
    joints = problem.finger_joints or ()
    if any(s != 3 for s in joints):
        raise InvalidInput(
            "model",
            "the stiffness needs three joints a finger (a square fingertip Jacobian: the "
            f"fingers follow the contacts uniquely); this hand has {list(joints)}",
        )
    if problem.coordinates is not None:
        raise InvalidInput(
            "model",
            "the stiffness takes every finger joint as its own coordinate; this hand couples "
            "joints' positions (mimic joints, gears): not modelled here",
        )
    jacobians = problem.jacobians
    if jacobians is None or (len(jacobians) and not np.any(jacobians[:, :, 3:])):
        raise InvalidInput(
            "jacobians", "the stiffness needs the fingertip Jacobians' angular rows (joint axes)"
        )


@dataclass(frozen=True)
class LoopState:
    """What the closed loop knows of N grasps: where the contacts are and what they carry.

    Attributes:
        jacobians: ``(N, n, 6, 3)`` fingertip Jacobians, linear then angular rows, palm axes.
        contact_points: ``(N, n, 3)``; positions ``(N, 3)`` the object centres; palm frame.
        forces: ``(N, n, 3)`` the force each finger applies to the object, palm frame.
    """

    jacobians: np.ndarray
    contact_points: np.ndarray
    positions: np.ndarray
    forces: np.ndarray

    @classmethod
    def of(cls, statics: StaticsResult) -> LoopState:
        """The state of solved grasps."""
        problem = statics.problem
        return cls(
            problem.jacobians[:, :, :, :3],
            problem.contact_points,
            problem.positions,
            statics.fingertip_forces,
        )

    @property
    def arms(self) -> np.ndarray:
        """``(N, n, 3)`` r_k = c_k - p."""
        return self.contact_points - self.positions[:, None, :]


def screws_about_centre(state: LoopState) -> tuple[np.ndarray, np.ndarray]:
    """``P (N, 6, m)`` (moments about the object centre) and ``J_k^-T (N, n, 3, 3)``.

    Both in palm axes; NaN where a finger's Jacobian is singular.
    """
    linear = state.jacobians[:, :, :3, :3]
    batch, n = linear.shape[:2]
    finite = np.isfinite(linear).all(axis=(2, 3))
    safe = np.where(finite[..., None, None], linear, np.eye(3))
    with np.errstate(all="ignore"):
        inverse_t = np.swapaxes(np.linalg.inv(safe), 2, 3)
    inverse_t = np.where(finite[..., None, None], inverse_t, np.nan)
    blocks = np.concatenate([inverse_t, skew(state.arms) @ inverse_t], axis=2)  # (N, n, 6, 3)
    return blocks.transpose(0, 2, 1, 3).reshape(batch, 6, 3 * n), inverse_t


def screw_change(state: LoopState) -> np.ndarray:
    """``(N, n, 3, 3)`` H_k: ``(H_k)_ij = f_k . z_min(i,j) x J_max(i,j)``, revolute joints.

    A finger's joints are in chain order (its first joint nearest the palm).
    """
    linear, axes = state.jacobians[:, :, :3, :3], state.jacobians[:, :, 3:, :3]
    # X[a, b] = f . (z_a x J_b) = (J_b x f) . z_a
    moments = cross(np.swapaxes(linear, 2, 3), state.forces[:, :, None, :])  # (N, n, b, 3)
    table = np.einsum("nkia,nkbi->nkab", axes, moments)  # (N, n, a, b)
    upper = np.triu(np.ones((3, 3), dtype=bool))
    return np.where(upper, table, np.swapaxes(table, 2, 3))  # X[min, max]


def joint_stiffness(
    spring_stiffness: np.ndarray, coupling: np.ndarray, models: Sequence[ActuatorModel]
) -> np.ndarray:
    """``(m, m)`` K_theta: the springs' ``diag(K_j)`` and the series-elastic ``T k T^T``.

    Args:
        spring_stiffness: ``(m,)`` K_j of each joint [torque / rad].
        coupling: ``(m, a)`` T, joint torques from actuator efforts (joint space).
        models: one actuator model an actuator.
    """
    springs = actuator_springs(models) if len(models) else np.zeros(coupling.shape[1])
    return np.diag(spring_stiffness) + (coupling * springs) @ coupling.T


def load_stiffness(load: Load, batch: int) -> np.ndarray:
    """``(N, 6, 6)`` ``-dW_load/dx``: zero for a force at the object centre."""
    out = np.zeros((batch, 6, 6))
    if load.point == "palm":  # moment about the palm held: m - p x f about the centre
        out[:, 3:, :3] = -skew(np.asarray(load.wrench[:3], dtype=float))
    return out


def stiffness_matrix(
    state: LoopState, joints: np.ndarray, load: Load, screws: np.ndarray | None = None
) -> np.ndarray:
    """``(N, 6, 6)`` K = P (K_theta + H) P^T - sum_k [[0, 0], [0, [f_k]x [r_k]x]] - dW_load/dx.

    Args:
        state: the grasps' loop state.
        joints: ``(m, m)`` K_theta in joint space [torque / rad] (:func:`joint_stiffness`).
        load: the load, in its reading.
        screws: ``(N, 6, m)`` P (palm axes, moments about the object centre) where the caller
            has it (:func:`screws_about_centre`).

    Returns:
        ``(N, 6, 6)`` K, palm frame, x = (dp, dphi) (the module's convention).
    """
    if screws is None:
        screws = screws_about_centre(state)[0]
    batch, n = state.forces.shape[:2]
    full = np.broadcast_to(joints, (batch, 3 * n, 3 * n)).copy()
    change = screw_change(state)
    for k in range(n):
        full[:, 3 * k : 3 * k + 3, 3 * k : 3 * k + 3] += change[:, k]
    stiffness = screws @ full @ screws.transpose(0, 2, 1)
    stiffness[:, 3:, 3:] -= np.einsum("nkij,nkjl->nil", skew(state.forces), skew(state.arms))
    stiffness += load_stiffness(load, batch)
    stiffness[~np.isfinite(state.forces).all(axis=(1, 2))] = np.nan
    return stiffness


def grasp_stiffness(
    statics: StaticsResult, models: Sequence[ActuatorModel] | None = None
) -> np.ndarray:
    """``(N, 6, 6)`` K = -dW/dx of every grasp (the convention of :mod:`.matrix`).

    Args:
        statics: solved grasps (point contacts, three joints a finger, the fingertip
            Jacobians in the problem); where the problem had freedom (full actuation, four
            fingers) the solver's chosen member.
        models: one actuator model an actuator; None: every actuator a force source. A
            position-held actuator adds nothing here: it restricts the motion
            (:func:`.stability.grasp_stability`).

    Raises:
        InvalidInput: what :func:`check_stiffness_problem` refuses.

    Returns:
        ``(N, 6, 6)`` K, palm frame, x = (dp, dphi); NaN rows where the grasp is singular or
        unsolved.
    """
    check_stiffness_problem(statics)
    problem = statics.problem
    joints = joint_stiffness(problem.spring_stiffness, problem.transmission, models or ())
    return stiffness_matrix(LoopState.of(statics), joints, problem.load)
