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

import numpy as np

from ..errors import InvalidInput
from ..statics import StaticsResult
from .actuators import ActuatorModel, actuator_springs


def skew(vectors: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` the cross-product matrices ``[v]x`` of vectors ``(..., 3)``."""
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


def screws_about_centre(statics: StaticsResult) -> tuple[np.ndarray, np.ndarray]:
    """``P (N, 6, m)`` (moments about the object centre) and ``J_k^-T (N, n, 3, 3)``.

    NaN where a finger's Jacobian is singular.
    """
    problem = statics.problem
    linear = problem.jacobians[:, :, :3, :3]
    batch, n = linear.shape[:2]
    finite = np.isfinite(linear).all(axis=(2, 3))
    safe = np.where(finite[..., None, None], linear, np.eye(3))
    with np.errstate(all="ignore"):
        inverse_t = np.swapaxes(np.linalg.inv(safe), 2, 3)
    inverse_t = np.where(finite[..., None, None], inverse_t, np.nan)
    arms = problem.contact_points - problem.positions[:, None, :]
    blocks = np.concatenate([inverse_t, skew(arms) @ inverse_t], axis=2)  # (N, n, 6, 3)
    return blocks.transpose(0, 2, 1, 3).reshape(batch, 6, 3 * n), inverse_t


def screw_change(statics: StaticsResult) -> np.ndarray:
    """``(N, n, 3, 3)`` H_k: ``(H_k)_ij = f_k . z_min(i,j) x J_max(i,j)``, revolute joints."""
    jacobians = statics.problem.jacobians
    linear, axes = jacobians[:, :, :3, :3], jacobians[:, :, 3:, :3]
    forces = statics.fingertip_forces  # (N, n, 3), on the object
    # X[a, b] = f . (z_a x J_b) = (J_b x f) . z_a
    moments = np.cross(np.swapaxes(linear, 2, 3), forces[:, :, None, :])  # (N, n, b, 3)
    table = np.einsum("nkia,nkbi->nkab", axes, moments)  # (N, n, a, b)
    upper = np.triu(np.ones((3, 3), dtype=bool))
    return np.where(upper, table, np.swapaxes(table, 2, 3))  # X[min, max]


def joint_stiffness(statics: StaticsResult, models: Sequence[ActuatorModel]) -> np.ndarray:
    """``(m, m)`` K_theta: the springs' ``diag(K_j)`` and the series-elastic ``T k T^T``."""
    problem = statics.problem
    coupling = problem.transmission
    springs = actuator_springs(models)
    return np.diag(problem.spring_stiffness) + (coupling * springs) @ coupling.T


def load_stiffness(statics: StaticsResult) -> np.ndarray:
    """``(N, 6, 6)`` ``-dW_load/dx``: zero for a force at the object centre."""
    problem = statics.problem
    out = np.zeros((problem.batch, 6, 6))
    if problem.load.point == "palm":  # moment about the palm held: m - p x f about the centre
        out[:, 3:, :3] = -skew(np.asarray(problem.load.wrench[:3], dtype=float))
    return out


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
        NaN rows where the grasp is singular or unsolved.
    """
    check_stiffness_problem(statics)
    problem = statics.problem
    models = models if models is not None else ()
    screws, _ = screws_about_centre(statics)
    batch, n = problem.batch, problem.finger_count
    joints = np.broadcast_to(
        joint_stiffness(statics, models) if models else np.diag(problem.spring_stiffness),
        (batch, 3 * n, 3 * n),
    ).copy()
    change = screw_change(statics)
    for k in range(n):
        joints[:, 3 * k : 3 * k + 3, 3 * k : 3 * k + 3] += change[:, k]
    stiffness = screws @ joints @ screws.transpose(0, 2, 1)
    arms = problem.contact_points - problem.positions[:, None, :]
    forces = statics.fingertip_forces
    stiffness[:, 3:, 3:] -= np.einsum("nkij,nkjl->nil", skew(forces), skew(arms))
    stiffness += load_stiffness(statics)
    unsolved = ~np.isfinite(forces).all(axis=(1, 2))
    stiffness[unsolved] = np.nan
    return stiffness
