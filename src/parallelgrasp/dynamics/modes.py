"""Natural frequencies and modes of a grasp: ``K v = omega^2 M v`` on its free motions.

``K`` is the restricted stiffness (:mod:`parallelgrasp.stiffness.stability`) and ``M`` the
inertia of the object and the fingers reflected through the loop (:mod:`.inertia`), both in
the scaled coordinates ``(dp / L, dphi)`` of the free basis ``V``: ``M_r = V^T D M D V``. A
positive ``omega^2`` is a natural frequency; a negative one an exponential departure at the
rate ``sqrt(-omega^2)`` (divergence).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..stiffness import GraspStability


@dataclass(frozen=True)
class GraspModes:
    """The free motions' modes of one grasp.

    Attributes:
        squared: ``(f,)`` omega^2 ascending [1 / time^2] (real parts where complex).
        frequencies: ``(f,)`` omega [rad / time] where omega^2 > 0, else NaN.
        rates: ``(f,)`` ``sqrt(-omega^2)`` where omega^2 < 0 (departure rate), else NaN.
        modes: ``(6, f)`` each mode as x = (dp, dphi), unscaled, palm frame, unit M-norm.
    """

    squared: np.ndarray
    frequencies: np.ndarray
    rates: np.ndarray
    modes: np.ndarray


def grasp_modes(stability: GraspStability, row: int, inertia: np.ndarray) -> GraspModes:
    """``K v = omega^2 M v`` of grasp ``row`` on its free motions.

    Args:
        stability: the grasps' stiffness and free motions.
        row: which grasp.
        inertia: ``(6, 6)`` M of that grasp in x = (dp, dphi), palm frame
            (:func:`.reflected_inertia`).
    """
    free = int(stability.free_dof[row])
    scale = np.r_[np.full(3, stability.length_scale), np.ones(3)]
    basis = stability.free_basis[row, :, :free]
    stiffness = stability.restricted[row, :free, :free]
    mass = basis.T @ (inertia * scale[:, None] * scale[None, :]) @ basis
    if not free:
        empty = np.zeros(0)
        return GraspModes(empty, empty, empty, np.zeros((6, 0)))
    if stability.symmetric[row]:
        squared, vectors = scipy.linalg.eigh(0.5 * (stiffness + stiffness.T), mass)
    else:
        values, vectors = scipy.linalg.eig(stiffness, mass)
        order = np.argsort(values.real)
        squared, vectors = values.real[order], vectors[:, order].real
    modes = scale[:, None] * (basis @ vectors)
    norms = np.sqrt(np.einsum("ij,ik,kj->j", modes, inertia, modes))
    with np.errstate(invalid="ignore"):
        frequencies = np.where(squared > 0, np.sqrt(np.abs(squared)), np.nan)
        rates = np.where(squared < 0, np.sqrt(np.abs(squared)), np.nan)
    return GraspModes(squared, frequencies, rates, modes / norms)
