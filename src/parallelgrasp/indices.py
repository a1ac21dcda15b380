"""Performance indices of grasps (Sec. III.C): the actuation Jacobian, torques, friction margin.

Every index is computed per configuration over a batch. ``J_a^T = J^T T`` is the actuation
Jacobian of eq. (6), with ``T`` the transmission the statics were solved with; its rows mix
forces and moments (about the palm origin), so its condition number and singular values
depend on the length unit of the model, while the determinant's sign and zeros do not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput
from .statics import StaticsResult
from .workspace import WorkspaceResult

INDEX_NAMES = (
    "det_ja",
    "abs_det_ja",
    "condition_number",
    "min_singular_value",
    "mean_actuation_torque",
    "max_actuation_torque",
    "friction_margin",
)
INDEX_LABELS = {
    "det_ja": "det(J_a^T)",
    "abs_det_ja": "|det(J_a^T)|",
    "condition_number": "cond(J_a^T)",
    "min_singular_value": "sigma_min(J_a^T)",
    "mean_actuation_torque": "mean |actuation torque|",
    "max_actuation_torque": "max |actuation torque|",
    "friction_margin": "friction margin",
}
REFERENCE_INDEX = "mean_actuation_torque"  # the Spearman correlations are taken against it


def actuation_jacobian(statics: StaticsResult) -> np.ndarray:
    """``(N, 6, a)`` J_a^T = J^T T (eq. 6): columns map actuator efforts to object wrenches.

    ``T`` is the transmission the statics were solved with (the cables at the design's ratio,
    or a motor a joint); rows of a singular finger hold NaN. A grasp problem without a screw
    Jacobian (a soft contact) has no J_a^T: NaN.
    """
    transmission = statics.problem.transmission
    if statics.screws is None:
        return np.full((len(statics.feasible), 6, transmission.shape[1]), np.nan)
    return statics.screws @ transmission


@dataclass(frozen=True)
class GraspIndices:
    """Indices of N grasps; NaN where a configuration is singular.

    Attributes:
        det_ja: ``(N,)`` det(J_a^T), the paper's index.
        condition_number: ``(N,)`` sigma_max / sigma_min of J_a^T.
        min_singular_value: ``(N,)`` sigma_min of J_a^T.
        mean_actuation_torque: ``(N,)`` mean over actuators of |actuation torque|.
        max_actuation_torque: ``(N,)`` max over actuators of |actuation torque|.
        friction_margin: ``(N,)`` min over fingers of (mu F_n - |F_perp|) / |F_k|; positive
            when every fingertip force is strictly inside its friction cone.
        feasible: ``(N,)`` the grasp is in the feasible workspace.
        positions: ``(N, 3)`` object positions p, palm frame.
    """

    det_ja: np.ndarray
    condition_number: np.ndarray
    min_singular_value: np.ndarray
    mean_actuation_torque: np.ndarray
    max_actuation_torque: np.ndarray
    friction_margin: np.ndarray
    feasible: np.ndarray
    positions: np.ndarray

    @property
    def abs_det_ja(self) -> np.ndarray:
        """``(N,)`` |det(J_a^T)|, how far from a singularity the determinant says a grasp is.

        The sign of det(J_a^T) flips across a singularity and a feasible set may hold both.
        """
        return np.abs(self.det_ja)

    def __len__(self) -> int:
        return len(self.feasible)

    def values(self, name: str) -> np.ndarray:
        """``(N,)`` the index called ``name`` (one of :data:`INDEX_NAMES`)."""
        if name not in INDEX_NAMES:
            raise InvalidInput("index", f"expected one of {', '.join(INDEX_NAMES)}, got {name!r}")
        return getattr(self, name)

    def summary(self) -> dict[str, object]:
        """Per-index min, max, mean and median over the feasible set, and Spearman's rho.

        ``spearman`` holds, for every index but the reference, the rank correlation with the
        mean |actuation torque| over the feasible set (``rho`` and its two-sided ``p_value``;
        ``None`` when it is undefined: fewer than 3 feasible grasps or a constant index).
        """
        feasible = self.feasible & np.isfinite(self.mean_actuation_torque)
        reference = self.mean_actuation_torque[feasible]
        statistics, spearman = {}, {}
        for name in INDEX_NAMES:
            values = self.values(name)[feasible]
            statistics[name] = _statistics(values)
            if name != REFERENCE_INDEX:
                spearman[name] = _spearman(values, reference)
        return {
            "feasible_count": int(feasible.sum()),
            "indices": statistics,
            "spearman_with": REFERENCE_INDEX,
            "spearman": spearman,
        }


def _statistics(values: np.ndarray) -> dict[str, float | None]:
    if not values.size:
        return {"min": None, "max": None, "mean": None, "median": None}
    return {
        "min": float(values.min()),
        "max": float(values.max()),
        "mean": float(values.mean()),
        "median": float(np.median(values)),
    }


def _spearman(values: np.ndarray, reference: np.ndarray) -> dict[str, float | None]:
    undefined = {"rho": None, "p_value": None}
    if values.size < 3 or np.ptp(values) == 0 or np.ptp(reference) == 0:
        return undefined
    from scipy.stats import spearmanr

    result = spearmanr(values, reference)
    rho, p_value = float(result.statistic), float(result.pvalue)
    if not math.isfinite(rho):
        return undefined
    return {"rho": rho, "p_value": p_value}


def grasp_indices(statics: StaticsResult, positions: np.ndarray) -> GraspIndices:
    """Every index of N solved grasps.

    Args:
        statics: the statics of the grasps (their actuation, contact model and screws).
        positions: ``(N, 3)`` object positions, palm frame.

    det(J_a^T), its condition number and smallest singular value are defined where J_a^T is
    a square matrix (one actuator per object DoF and a screw Jacobian); NaN elsewhere.
    """
    positions = np.asarray(positions, dtype=float)
    if positions.shape != (len(statics.feasible), 3):
        raise InvalidInput(
            "positions", f"expected shape ({len(statics.feasible)}, 3), got {positions.shape}"
        )
    ja = actuation_jacobian(statics)
    count = len(ja)
    determinant = np.full(count, np.nan)
    sigma_min = np.full(count, np.nan)
    condition = np.full(count, np.nan)
    usable = ~statics.singular & np.all(np.isfinite(ja), axis=(1, 2))
    if usable.any() and ja.shape[1] == ja.shape[2]:
        singular_values = np.linalg.svd(ja[usable], compute_uv=False)  # descending
        determinant[usable] = np.linalg.det(ja[usable])
        sigma_min[usable] = singular_values[:, -1]
        condition[usable] = singular_values[:, 0] / singular_values[:, -1]
    torques = np.abs(statics.actuation_torques)
    return GraspIndices(
        det_ja=determinant,
        condition_number=condition,
        min_singular_value=sigma_min,
        mean_actuation_torque=torques.mean(axis=1),
        max_actuation_torque=torques.max(axis=1),
        friction_margin=statics.friction_margin,
        feasible=statics.feasible.copy(),
        positions=positions,
    )


def workspace_indices(result: WorkspaceResult) -> GraspIndices:
    """Indices of every reachable grasp of a mapped slice (rows follow ``result.grasps``)."""
    return grasp_indices(result.statics, result.grasps.positions)
