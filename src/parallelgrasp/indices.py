"""Performance indices of grasps (Sec. III.C): the actuation Jacobian, torques, friction margin.

Beside the paper's indices: the disturbance margins (the largest force and moment balls of
loads held, :mod:`parallelgrasp.statics.margin`), the project's cone-Jacobian index (a
closed-form lower bound of the force margin joining J_a^T with the cone condition) and, on
request, the grasping literature's quality indices (:mod:`parallelgrasp.quality`).

Every index is computed per configuration over a batch. ``J_a^T = J^T T`` is the actuation
Jacobian of eq. (6), with ``T`` the transmission the statics were solved with; its rows mix
forces and moments (about the palm origin), so its condition number and singular values
depend on the length unit of the model, while the determinant's sign and zeros do not.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput
from .quality import DEFAULT_CONE_EDGES, GraspQuality, grasp_quality
from .statics import StaticsResult, disturbance_margin
from .workspace import WorkspaceResult

INDEX_NAMES = (
    "det_ja",
    "abs_det_ja",
    "condition_number",
    "min_singular_value",
    "mean_actuation_torque",
    "max_actuation_torque",
    "friction_margin",
    "force_margin",
    "moment_margin",
    "cone_jacobian",
)
QUALITY_NAMES = ("epsilon_l1", "volume_l1", "sigma_min_G", "isotropy_G")
INDEX_LABELS = {
    "det_ja": "det(J_a^T)",
    "abs_det_ja": "|det(J_a^T)|",
    "condition_number": "cond(J_a^T)",
    "min_singular_value": "sigma_min(J_a^T)",
    "mean_actuation_torque": "mean |actuation torque|",
    "max_actuation_torque": "max |actuation torque|",
    "friction_margin": "friction margin",
    "force_margin": "force disturbance margin",
    "moment_margin": "moment disturbance margin",
    "cone_jacobian": "cone-Jacobian index",
    "stability_margin": "stability margin",
    "epsilon_l1": "epsilon L1",
    "volume_l1": "L1 wrench-space volume",
    "sigma_min_G": "sigma_min(G)",
    "isotropy_G": "isotropy of G",
}
STABILITY_NAMES = ("stability_margin",)
REFERENCE_INDEX = "mean_actuation_torque"  # the Spearman correlations are taken against it


def actuation_jacobian(statics: StaticsResult) -> np.ndarray:
    """``(N, 6, a)`` J_a^T = J^T T (eq. 6): columns map actuator efforts to object wrenches.

    ``T`` is the transmission the statics were solved with (the cables at the design's ratio,
    or a motor a joint); rows of a singular finger hold NaN. A grasp problem without a screw
    Jacobian (a soft contact) has no J_a^T: NaN. One matrix per grasp, one column an actuator;
    the wrenches are in palm axes, moments about the palm origin (the paper's J^T).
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
        force_margin, moment_margin: ``(N,)`` disturbance margins about the nominal load (0
            where it is not held; NaN where singular, as every index).
        cone_jacobian: ``(N,)`` the cone-Jacobian index, a lower bound of ``force_margin``
            (square problems only, NaN otherwise).
        quality: the quality indices of the literature, when computed.
        margin_method, margin_tolerance: how the margins were computed, and their relative
            tolerance.
        stability_margin: ``(N,)`` with actuator models, the smallest eigenvalue of the
            restricted stiffness in the scaled coordinates (inf where rigid, NaN where not
            feasible); None without them.
        stable: ``(N,)`` feasible and stable, with actuator models; None without them.
    """

    det_ja: np.ndarray
    condition_number: np.ndarray
    min_singular_value: np.ndarray
    mean_actuation_torque: np.ndarray
    max_actuation_torque: np.ndarray
    friction_margin: np.ndarray
    feasible: np.ndarray
    positions: np.ndarray
    force_margin: np.ndarray | None = None
    moment_margin: np.ndarray | None = None
    cone_jacobian: np.ndarray | None = None
    quality: GraspQuality | None = None
    margin_method: str | None = None
    margin_tolerance: float | None = None
    stability_margin: np.ndarray | None = None
    stable: np.ndarray | None = None

    @property
    def names(self) -> tuple[str, ...]:
        """The indices computed: :data:`INDEX_NAMES` and the optional ones.

        With quality :data:`QUALITY_NAMES`; with actuator models :data:`STABILITY_NAMES`.
        """
        return (
            INDEX_NAMES
            + (QUALITY_NAMES if self.quality is not None else ())
            + (STABILITY_NAMES if self.stability_margin is not None else ())
        )

    @property
    def abs_det_ja(self) -> np.ndarray:
        """``(N,)`` |det(J_a^T)|, how far from a singularity the determinant says a grasp is.

        The sign of det(J_a^T) flips across a singularity and a feasible set may hold both.
        """
        return np.abs(self.det_ja)

    def __len__(self) -> int:
        return len(self.feasible)

    def values(self, name: str) -> np.ndarray:
        """``(N,)`` the index called ``name`` (one of :attr:`names`)."""
        if name not in self.names:
            raise InvalidInput("index", f"expected one of {', '.join(self.names)}, got {name!r}")
        if name in QUALITY_NAMES:
            return getattr(self.quality, name)
        values = getattr(self, name)
        return np.full(len(self), np.nan) if values is None else values

    def summary(self) -> dict[str, object]:
        """Per-index min, max, mean and median over the feasible set, and Spearman's rho.

        ``spearman`` holds, for every index but the reference, the rank correlation with the
        mean |actuation torque| over the feasible set (``rho`` and its two-sided ``p_value``;
        ``None`` when it is undefined: fewer than 3 feasible grasps or a constant index).
        With actuator models, ``stable_count`` counts the feasible grasps that are stable.
        """
        feasible = self.feasible & np.isfinite(self.mean_actuation_torque)
        reference = self.mean_actuation_torque[feasible]
        statistics, spearman = {}, {}
        for name in self.names:
            values = self.values(name)[feasible]
            statistics[name] = _statistics(values)
            if name != REFERENCE_INDEX:
                spearman[name] = _spearman(values, reference)
        out = {
            "feasible_count": int(feasible.sum()),
            "indices": statistics,
            "spearman_with": REFERENCE_INDEX,
            "spearman": spearman,
        }
        if self.margin_method is not None:
            out["disturbance_margin"] = {
                "method": self.margin_method,
                "relative_tolerance": self.margin_tolerance,
            }
        if self.stable is not None:
            out["stable_count"] = int((self.stable & feasible).sum())
        if self.quality is not None:
            out["quality_conventions"] = {
                "friction": self.quality.friction,
                "cone_edges": self.quality.cone_edges,
                "torque_scale_range": _statistics(self.quality.torque_scale),
                "normal_force": 1.0,
                "moments_about": "object centre",
            }
        return out


def _statistics(values: np.ndarray) -> dict[str, float | None]:
    values = values[np.isfinite(values)]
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
    finite = np.isfinite(values) & np.isfinite(reference)
    values, reference = values[finite], reference[finite]
    if values.size < 3 or np.ptp(values) == 0 or np.ptp(reference) == 0:
        return undefined
    from scipy.stats import spearmanr

    result = spearmanr(values, reference)
    rho, p_value = float(result.statistic), float(result.pvalue)
    if not math.isfinite(rho):
        return undefined
    return {"rho": rho, "p_value": p_value}


def grasp_indices(
    statics: StaticsResult,
    positions: np.ndarray,
    feasible: np.ndarray | None = None,
    quality: bool = False,
    cone_edges: int = DEFAULT_CONE_EDGES,
    torque_scale: float | None = None,
) -> GraspIndices:
    """Every index of N solved grasps.

    Args:
        statics: the statics of the grasps (their actuation, contact model and screws).
        positions: ``(N, 3)`` object positions, palm frame.
        feasible: ``(N,)`` the feasible set the summaries are taken over (a robust one);
            the statics' own when omitted.
        quality: also the literature's quality indices (a 6-D hull per grasp: ~10 ms each).
        cone_edges: edges of the linearised cones of the quality indices.
        torque_scale: their characteristic length; default per grasp the largest distance
            from the object centre to a contact.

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
    margin = disturbance_margin(statics)
    measured = None
    if quality:
        measured = grasp_quality(
            statics.contact_points, positions, statics.friction, cone_edges, torque_scale,
            linf=False, normals=statics.contact_normals,
        )  # fmt: skip
    return GraspIndices(
        det_ja=determinant,
        condition_number=condition,
        min_singular_value=sigma_min,
        mean_actuation_torque=torques.mean(axis=1),
        max_actuation_torque=torques.max(axis=1),
        friction_margin=statics.friction_margin,
        feasible=(statics.feasible if feasible is None else np.asarray(feasible)).copy(),
        positions=positions,
        force_margin=np.where(statics.singular, np.nan, margin.force),
        moment_margin=np.where(statics.singular, np.nan, margin.moment),
        cone_jacobian=np.where(statics.singular, np.nan, margin.cone_jacobian),
        quality=measured,
        margin_method=margin.method,
        margin_tolerance=margin.tolerance,
    )


def workspace_indices(result: WorkspaceResult, **quality_options) -> GraspIndices:
    """Indices of every reachable grasp of a mapped slice (rows follow ``result.grasps``).

    The summaries are over the map's feasible set (robust under its load box, if any);
    ``quality_options`` go to :func:`grasp_indices` (``quality``, ``cone_edges``,
    ``torque_scale``). A map made with actuator models adds the stability margin and the
    stable mask of its feasible grasps.
    """
    feasible = result.feasible[result.grasps.indices]
    indices = grasp_indices(result.statics, result.grasps.positions, feasible, **quality_options)
    if result.stability is None:
        return indices
    rows = np.searchsorted(result.grasps.indices, result.stable_indices)
    margin = np.full(len(indices), np.nan)
    margin[rows] = result.stability.margin
    return dataclasses.replace(
        indices, stability_margin=margin, stable=result.stable[result.grasps.indices]
    )


def roc_auc(scores: np.ndarray, labels: np.ndarray) -> float | None:
    """Area under the ROC curve of ``scores (N,)`` separating ``labels (N,)`` True from False.

    The probability that a random True grasp scores above a random False one (ties count a
    half; the Mann-Whitney statistic). 0.5 is chance, 1 a perfect threshold, 0 a perfect
    threshold the other way round. NaN scores are left out; None without both classes. The two
    arrays are indexed alike (one entry a sample), ``labels`` boolean.
    """
    from scipy.stats import rankdata

    finite = np.isfinite(scores)
    scores, labels = scores[finite], np.asarray(labels, dtype=bool)[finite]
    positives, negatives = int(labels.sum()), int((~labels).sum())
    if not positives or not negatives:
        return None
    ranks = rankdata(scores)
    u = ranks[labels].sum() - positives * (positives + 1) / 2.0
    return float(u / (positives * negatives))
