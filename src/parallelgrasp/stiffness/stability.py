"""Stability of grasps: the stiffness restricted to the motions the actuators leave free.

Eigenvalues depend on the length unit, so they are taken in the scaled coordinates
``(dp / L, dphi)``, ``L`` a characteristic length (by default the largest distance from the
object centre to a contact, as ``quality``'s torque scale): ``K_s = D K D`` with
``D = diag(L, L, L, 1, 1, 1)``. A position-held actuator keeps ``s_a = T_a^T theta``, so the
free motions are the null space of ``T_held^T P^T D`` (``P^T`` maps dx to dtheta), an
orthonormal basis ``V`` in the scaled coordinates, and the restricted stiffness is
``V^T K_s V``. Its reactions do no work along free motions, so the force-source stiffness
serves every model once the series-elastic springs are in it.

Where K is symmetric (every force derives from a potential) a grasp is stable when the
restricted stiffness is positive definite; otherwise when every eigenvalue has a positive real
part (divergence only: flutter is not assessed). With every motion held (``free_dof`` 0) the
grasp is rigid: stable, with no eigenvalue.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..statics import StaticsResult
from .actuators import ActuatorModel, describe_models, held_columns
from .matrix import LoopState, grasp_stiffness, screws_about_centre

SYMMETRY_TOLERANCE = 1e-8  # |K - K^T| / |K| below this: symmetric (rounding is ~1e-15)
RANK_TOLERANCE = 1e-10  # a held coordinate's singular value below this share of the largest


@dataclass(frozen=True)
class GraspStability:
    """Stiffness and stability of N grasps under one set of actuator models.

    Attributes:
        stiffness_matrix: ``(N, 6, 6)`` K with every actuator a force source (the springs of
            series-elastic actuators included only in ``restricted``), unscaled.
        actuator_model: one word an actuator.
        length_scale: L of the scaled coordinates.
        symmetric: ``(N,)`` |K - K^T| <= 1e-8 |K|.
        free_dof: ``(N,)`` motions the held actuators leave.
        free_basis: ``(N, 6, 6)`` orthonormal free motions in the scaled coordinates, the
            first ``free_dof`` columns (the rest NaN).
        restricted: ``(N, 6, 6)`` V^T K_s V in its top-left ``free_dof`` block (rest NaN).
        eigenvalues: ``(N, 6)`` of the restricted stiffness, ascending (real parts where
            complex), NaN past ``free_dof``.
        eigenvectors: ``(N, 6, 6)`` their directions in the scaled coordinates (columns).
        stable: ``(N,)``; False where unsolved.
    """

    stiffness_matrix: np.ndarray
    actuator_model: tuple[str, ...]
    length_scale: float
    symmetric: np.ndarray
    free_dof: np.ndarray
    free_basis: np.ndarray
    restricted: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    stable: np.ndarray

    @property
    def margin(self) -> np.ndarray:
        """``(N,)`` the smallest eigenvalue (the stability margin); inf where rigid."""
        with np.errstate(invalid="ignore"):
            smallest = np.nanmin(np.where(np.isnan(self.eigenvalues), np.inf, self.eigenvalues), 1)
        return np.where(np.isfinite(self.stiffness_matrix).all(axis=(1, 2)), smallest, np.nan)


def default_length_scale(statics: StaticsResult) -> float:
    """The largest distance from the object centre to a contact (pose-independent)."""
    problem = statics.problem
    if not problem.batch:
        return 1.0
    arms = problem.contact_points[0] - problem.positions[0]
    return float(np.linalg.norm(arms, axis=1).max())


def free_motions(
    statics: StaticsResult, held: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``(N, 6, 6)`` orthonormal free motions (scaled coordinates, first columns) and counts.

    Args:
        statics: the grasps.
        held: ``(a,)`` the actuators that hold their coordinate.
        scale: ``(6,)`` D's diagonal.
    """
    if not held.any():
        return free_basis(None, np.zeros((0, 0)), scale, statics.problem.batch)
    screws, _ = screws_about_centre(LoopState.of(statics))
    return free_basis(screws, statics.problem.transmission[:, held], scale)


def free_basis(
    screws: np.ndarray | None, held_transmission: np.ndarray, scale: np.ndarray, batch: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """``(N, 6, 6)`` the null space of ``T_held^T P^T D`` (first columns, rest NaN) and counts.

    Args:
        screws: ``(N, 6, m)`` P, moments about the object centre (None with nothing held).
        held_transmission: ``(m, h)`` T's columns of the held actuators.
        scale: ``(6,)`` D's diagonal.
        batch: N where ``screws`` is None.
    """
    if screws is None or not held_transmission.shape[1]:
        batch = batch if screws is None else len(screws)
        return np.broadcast_to(np.eye(6), (batch, 6, 6)).copy(), np.full(batch, 6)
    batch = len(screws)
    basis = np.full((batch, 6, 6), np.nan)
    rows = held_transmission.T @ screws.transpose(0, 2, 1) * scale
    finite = np.isfinite(rows).all(axis=(1, 2))
    safe = np.where(finite[:, None, None], rows, 0.0)
    _, values, vh = np.linalg.svd(safe, full_matrices=True)
    largest = values.max(axis=1, initial=0.0)
    rank = (values > RANK_TOLERANCE * largest[:, None]).sum(axis=1)
    counts = 6 - rank
    for free in np.unique(counts[finite]):
        rows_with = finite & (counts == free)
        basis[rows_with, :, :free] = np.swapaxes(vh[rows_with, 6 - free :, :], 1, 2)
    return basis, np.where(finite, counts, 0)


def is_stable(eigenvalues: np.ndarray) -> np.ndarray:
    """``(N,)`` the one stability rule: every one of ``eigenvalues (N, f)`` positive (real part).

    One row per grasp (:attr:`GraspStability.eigenvalues`: in the scaled coordinates
    ``(dp / L, dphi)``). NaN entries (past a grasp's free motions) are not eigenvalues; a grasp
    with none (every motion held: rigid) is stable.
    """
    return (np.nan_to_num(np.asarray(eigenvalues, dtype=float), nan=np.inf) > 0).all(axis=1)


def restricted_eigen(restricted: np.ndarray, symmetric: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(N, f)`` ascending eigenvalues (real parts) and ``(N, f, f)`` eigenvectors.

    Args:
        restricted: ``(N, f, f)`` restricted stiffnesses of one size (in the coordinates of
            each grasp's free motions).
        symmetric: every force derives from a potential: the symmetric part is taken (its
            antisymmetric part is rounding) and the eigenvalues are real.
    """
    if symmetric:
        return np.linalg.eigh(0.5 * (restricted + np.swapaxes(restricted, 1, 2)))
    values, vectors = np.linalg.eig(restricted)
    order = np.argsort(values.real, axis=1)
    values = np.take_along_axis(values.real, order, axis=1)
    vectors = np.take_along_axis(vectors.real, order[:, None, :], axis=2)
    return values, vectors


def grasp_stability(
    statics: StaticsResult,
    models: Sequence[ActuatorModel],
    length_scale: float | None = None,
) -> GraspStability:
    """Stiffness, free motions, eigenvalues and stability of every grasp.

    Args:
        statics: solved grasps (see :func:`.matrix.grasp_stiffness`).
        models: one actuator model an actuator (:func:`.actuators.actuator_models`).
        length_scale: L (default :func:`default_length_scale`).
    """
    force = grasp_stiffness(statics)
    # the series-elastic springs change K; force sources and held actuators do not
    elastic = any(m.stiffness > 0 for m in models)
    with_springs = grasp_stiffness(statics, models) if elastic else force
    scale_length = default_length_scale(statics) if length_scale is None else float(length_scale)
    scale = np.r_[np.full(3, scale_length), np.ones(3)]
    scaled = with_springs * scale[:, None] * scale[None, :]
    size = np.abs(force).max(axis=(1, 2))
    symmetric = np.abs(force - np.swapaxes(force, 1, 2)).max(axis=(1, 2)) <= (
        SYMMETRY_TOLERANCE * np.maximum(size, np.finfo(float).tiny)
    )
    basis, free = free_motions(statics, held_columns(models), scale)
    batch = len(force)
    restricted = np.full((batch, 6, 6), np.nan)
    values = np.full((batch, 6), np.nan)
    vectors = np.full((batch, 6, 6), np.nan)
    solved = np.isfinite(force).all(axis=(1, 2))
    for count in np.unique(free[solved]):
        for sym in (True, False):
            rows = np.flatnonzero(solved & (free == count) & (symmetric == sym))
            if not rows.size or count == 0:
                continue
            v = basis[rows, :, :count]
            block = np.swapaxes(v, 1, 2) @ scaled[rows] @ v
            restricted[rows, :count, :count] = block
            w, u = restricted_eigen(block, sym)
            values[rows, :count] = w
            vectors[rows, :, :count] = v @ u
    stable = solved & ((free == 0) | is_stable(values))
    return GraspStability(
        force,
        tuple(describe_models(models)),
        scale_length,
        symmetric & solved,
        free,
        basis,
        restricted,
        values,
        vectors,
        stable,
    )
