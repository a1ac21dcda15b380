"""The restricted stiffness of N grasps at one ratio, affine in the spring parameters.

At a fixed grasp and ratio ``K = P (K_theta + H) P^T - geo`` (:mod:`parallelgrasp.stiffness`)
with ``P`` fixed, ``K_theta = diag(K_j) + T k T^T`` linear in the searched stiffnesses, and
``H`` and ``geo`` linear in the fingertip forces, which the square solve gives affine in
``x = (1, K_a, K_a delta_a, K_b, K_b delta_b)`` (:class:`.affine.AffineSolution`). With
position-held actuators the free basis ``V`` (from ``P`` and ``T_held``) does not depend on
the springs, so the restricted stiffness ``V^T D K D V`` is affine in ``x`` too: its upper
triangle is tabulated per grasp as ``(N, f (f + 1) / 2, 5)`` coefficients, ``f`` the largest
free count (a grasp with fewer free motions is padded with the identity, which changes no
Cholesky pivot's sign).

The loads this covers are forces at the object centre, where K is symmetric at every
equilibrium (the fingers' moment about the centre vanishes): stability is then positive
definiteness, a Cholesky test per (grasp, parameter set).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from ..statics import Load, PointContact
from ..statics.problem import contact_directions
from ..stiffness import ActuatorModel, LoopState, joint_stiffness, stiffness_matrix
from ..stiffness.actuators import held_columns
from ..stiffness.matrix import screws_about_centre
from ..stiffness.stability import free_basis
from .affine import BASIS, AffineSolution

NO_LOAD = Load(np.zeros(6), "object")
REQUIREMENTS = ("feasible", "stable")


@dataclass(frozen=True)
class StabilityRequirement:
    """``explore --require stable``: count a grasp only if it is also stable.

    Attributes:
        models: one actuator model an actuator, in the model's actuator order.
    """

    models: tuple[ActuatorModel, ...]

    def describe(self) -> list[str]:
        """One word an actuator (the JSON's ``actuator_model``)."""
        return [m.describe() for m in self.models]


def check_stable_search(hand: HandModel, load: Load) -> None:
    """Refuse, in one line, a search whose stability this module does not model.

    Raises:
        InvalidInput: a soft contact, a finger of other than three joints, position
            couplings, or a load under which K is not symmetric.
    """
    if hand.contact_model != "point":
        raise InvalidInput(
            "--require",
            f"stable holds each contact as a point; {hand.name!r} has {hand.contact_model} "
            "contacts (a transmitted moment): not modelled",
        )
    joints = list(hand.finger_joint_counts)
    if any(count != 3 for count in joints):
        raise InvalidInput(
            "--require",
            f"stable needs three joints a finger (a square fingertip Jacobian); {hand.name!r} "
            f"has {joints}",
        )
    check_stable_load(load)


@dataclass(frozen=True)
class AffineStiffness:
    """The restricted stiffness of N grasps at one ratio, affine in :data:`.affine.BASIS`.

    Attributes:
        coefficients: ``(N, f (f + 1) / 2, 5)`` the upper triangle of ``V^T K_s V`` (scaled
            coordinates ``(dp / L, dphi)``), row-major (``(0, 0), (0, 1), ..., (f-1, f-1)``).
        free_dof: ``(N,)`` each grasp's free motions (``<= f``; padded with the identity).
        size: f.
    """

    coefficients: np.ndarray
    free_dof: np.ndarray
    size: int

    def matrices(self, parameter_sets: np.ndarray) -> np.ndarray:
        """``(N, P, f, f)`` the restricted stiffness under ``(P, 4)`` sets (K_a d_a K_b d_b)."""
        sets = np.atleast_2d(np.asarray(parameter_sets, dtype=float))
        k2, d2, k3, d3 = sets.T
        x = np.stack([np.ones_like(k2), k2, k2 * d2, k3, k3 * d3], axis=1)
        upper = np.einsum("neb,pb->npe", self.coefficients, x)
        f = self.size
        rows, cols = np.triu_indices(f)
        out = np.zeros((*upper.shape[:2], f, f))
        out[..., rows, cols] = upper
        out[..., cols, rows] = upper
        return out

    def stable(self, parameter_sets: np.ndarray) -> np.ndarray:
        """``(N, P)`` positive definite (the vectorised numpy reference of the kernel)."""
        matrices = self.matrices(parameter_sets)
        if not self.size:
            return np.ones(matrices.shape[:2], dtype=bool)
        finite = np.isfinite(matrices).all(axis=(2, 3))
        values = np.linalg.eigvalsh(np.where(finite[..., None, None], matrices, 0.0))
        return finite & (values[..., 0] > 0)


def check_stable_load(load: Load) -> None:
    """Refuse a load under which K is not symmetric (a couple, the palm-moment reading).

    Raises:
        InvalidInput: naming the load.
    """
    wrench = np.asarray(load.wrench, dtype=float)
    if load.point != "object" or np.any(wrench[3:] != 0):
        raise InvalidInput(
            "--require",
            "stable needs a force at the object centre (a symmetric stiffness: "
            f"--load-point object and no moment); got {load.describe()}",
        )


def affine_stiffness(
    affine: AffineSolution, models: Sequence[ActuatorModel], length_scale: float
) -> AffineStiffness:
    """The restricted stiffness of the grasps of ``affine`` under the actuator models.

    Args:
        affine: the grasp problem at one ratio and its square solve (spring columns), built
            with the fingertip Jacobians (their angular rows give ``H``).
        models: one actuator model an actuator (force, position, elastic).
        length_scale: L of the scaled coordinates.
    """
    problem = affine.problem
    check_stable_load(problem.load)
    if problem.batch and not np.any(problem.jacobians[:, :, 3:]):
        raise InvalidInput(
            "jacobians", "the stiffness needs the fingertip Jacobians' angular rows (joint axes)"
        )
    directions = contact_directions(problem.frames, PointContact())[0]  # (N, n, 3, 3)
    forces = np.einsum("nkqb,nkqi->nkib", affine.wrenches(), directions)  # (N, n, 3, 5)
    jacobians = problem.jacobians[:, :, :, :3]
    first = LoopState(jacobians, problem.contact_points, problem.positions, forces[..., 0])
    screws = screws_about_centre(first)[0]
    scale = np.r_[np.full(3, float(length_scale)), np.ones(3)]
    held = held_columns(models)
    basis, free = free_basis(screws if held.any() else None, problem.transmission[:, held],
                             scale, problem.batch)  # fmt: skip
    size = int(free.max(initial=0))
    v = np.nan_to_num(basis[:, :, :size])
    pad = np.arange(size)[None, :] >= free[:, None]
    rows, cols = np.triu_indices(size)
    coefficients = np.empty((problem.batch, len(rows), len(BASIS)))
    for b, joints in enumerate(_joint_columns(affine, models)):
        state = LoopState(jacobians, problem.contact_points, problem.positions, forces[..., b])
        stiffness = stiffness_matrix(state, joints, problem.load if b == 0 else NO_LOAD, screws)
        scaled = stiffness * scale[:, None] * scale[None, :]
        restricted = np.swapaxes(v, 1, 2) @ (0.5 * (scaled + np.swapaxes(scaled, 1, 2))) @ v
        restricted = np.where(pad[:, :, None] | pad[:, None, :], 0.0, restricted)
        if b == 0:  # the padding: the identity past each grasp's free count
            restricted[:, np.arange(size), np.arange(size)] += pad
        coefficients[:, :, b] = restricted[:, rows, cols]
    return AffineStiffness(np.ascontiguousarray(coefficients), free, size)


def _joint_columns(affine: AffineSolution, models: Sequence[ActuatorModel]) -> list[np.ndarray]:
    """``K_theta`` per :data:`.affine.BASIS` column: the constant, ``e_a``, 0, ``e_b``, 0."""
    problem = affine.problem
    constant = joint_stiffness(problem.spring_stiffness, problem.transmission, models)
    first, second = (np.diag(mask.astype(float)) for mask in affine.spring_masks)
    zero = np.zeros_like(constant)
    return [constant, first, zero, second, zero]
