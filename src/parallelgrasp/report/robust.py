"""The reproduce report's robustness section: the paper's two open tasks answered with numbers.

1. A workspace for "any possible applied external force": both slices under eqs. (14)-(16)
   mapped for every load of a box around the weight, and a robust design search whose
   winners are compared with the paper's sets.
2. Which index predicts feasibility and the disturbance margin: det(J_a^T), its condition
   number and smallest singular value, Ferrari-Canny epsilon L1, the friction margin and the
   project's cone-Jacobian index (the distance of each contact force to its cone over the
   largest gain from the load to that force, a lower bound of the force margin), pooled over
   both slices and the three designs: ROC AUC (how well a threshold separates feasible from
   infeasible grasps) and Spearman's rho with the force margin.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..design import PAPER_DESIGNS, design_grid, design_space, explore
from ..indices import grasp_indices, roc_auc
from ..kinematics import surface_contacts
from ..model import HandModel
from ..quality import grasp_quality
from ..statics import PAPER_LOAD, LoadBox, hand_design
from ..workspace import make_slice, map_workspace, reachable_grasps

BOX = LoadBox(np.array([0.2, 0.2, 0.2, 0.0, 0.0, 0.0]))  # 20 % of the weight on every axis
RESOLUTION = {"orientation": 91, "position": 31}
QUICK_RESOLUTION = {"orientation": 21, "position": 11}
SEARCH_STEPS = {"K2": 5, "K3": 5, "delta2": 3, "delta3": 3, "r": 6}
QUICK_SEARCH_STEPS = {"K2": 2, "K3": 2, "delta2": 2, "delta3": 1, "r": 2}
PREDICTORS = (
    ("abs_det_ja", "|det(J_a^T)|"),
    ("condition_number", "cond(J_a^T)"),
    ("min_singular_value", "sigma_min(J_a^T)"),
    ("epsilon_l1", "epsilon L1"),
    ("friction_margin", "friction margin"),
    ("cone_jacobian", "cone-Jacobian index"),
)
STEPS = 2 * (2 + len(PAPER_DESIGNS) + 1) + 1  # per slice: grasps, quality, designs, search; figure


def _spearman(values: np.ndarray, reference: np.ndarray) -> float | None:
    from scipy.stats import spearmanr

    finite = np.isfinite(values) & np.isfinite(reference)
    if finite.sum() < 3 or np.ptp(values[finite]) == 0 or np.ptp(reference[finite]) == 0:
        return None
    return float(spearmanr(values[finite], reference[finite]).statistic)


def _surface_quality(hand: HandModel, grasps):
    """Epsilon and volume of grasps, at their contacts on the surface, with its normals."""
    points, normals = surface_contacts(hand, grasps.positions, grasps.contact_points)
    return grasp_quality(points, grasps.positions, hand.friction, linf=False, normals=normals)


def _slice_study(hand: HandModel, name: str, resolution: int, step: Callable) -> dict:
    """Maps, margins and indices of one slice under every paper design."""
    workspace_slice = make_slice(hand, name, resolution)
    grid = "x".join(map(str, workspace_slice.grid_shape))
    _, grasps = step(f"robustness, {name} slice {grid}: grasps",
                     lambda: reachable_grasps(hand, workspace_slice.poses))  # fmt: skip
    quality = step(
        f"robustness, {name} slice {grid}: epsilon of {len(grasps.indices)} grasps",
        lambda: _surface_quality(hand, grasps),
    )
    out = {"slice": workspace_slice, "designs": {}}
    for key, values in PAPER_DESIGNS.items():
        mapped = step(
            f"robustness, {name} slice {grid}: eq. ({key[2:]}) under the load box",
            lambda v=values: map_workspace(
                hand, workspace_slice, hand_design(hand, v), grasps=grasps, load_box=BOX
            ),  # fmt: skip
        )
        indices = dataclasses.replace(
            grasp_indices(mapped.statics, grasps.positions), quality=quality
        )
        out["designs"][key] = {"map": mapped, "indices": indices}
    return out


def _prediction_rows(studies: dict) -> list[dict[str, object]]:
    """Per index: AUC for nominal and robust feasibility, Spearman with the force margin."""
    pooled: dict[str, list[np.ndarray]] = {key: [] for key, _ in PREDICTORS}
    nominal, robust, margin = [], [], []
    for study in studies.values():
        for design in study["designs"].values():
            indices, mapped = design["indices"], design["map"]
            for key, _ in PREDICTORS:
                pooled[key].append(indices.values(key))
            nominal.append(mapped.statics.feasible)
            robust.append(mapped.robust.feasible)
            margin.append(indices.force_margin)
    nominal, robust, margin = (np.concatenate(v) for v in (nominal, robust, margin))
    rows = []
    for key, label in PREDICTORS:
        values = np.concatenate(pooled[key])
        rho = _spearman(values[nominal], margin[nominal])
        rows.append(
            {
                "index": key,
                "label": label,
                "auc_feasible": roc_auc(values, nominal),
                "auc_robust": roc_auc(values[nominal], robust[nominal]),
                "rho_margin": rho,
                "abs_rho_margin": None if rho is None else abs(rho),
                "grasps": int(np.isfinite(values).sum()),
                "feasible_grasps": int(nominal.sum()),
            }
        )
    return rows


def _search_rows(hand: HandModel, studies: dict, quick: bool, step: Callable) -> list[dict]:
    grid = design_grid(QUICK_SEARCH_STEPS if quick else SEARCH_STEPS, space=design_space(hand))
    rows = []
    for name, study in studies.items():
        result = step(
            f"robust design search, {name} slice ({grid.parameter_sets:,} sets)",
            lambda n=name, s=study["slice"]: explore(
                hand, n, workspace_slice=s, grid=grid, load=PAPER_LOAD, load_box=BOX
            ),
        )
        rows.append(
            {
                "slice": name,
                "parameter_sets": grid.parameter_sets,
                "best": result.best,
                "best_percent": result.best_percent,
                "paper_percents": dict(result.paper_parameter_percents),
            }
        )
    return rows


def _cell(value, digits=3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _maps_table(map_rows) -> list[str]:
    box = ", ".join(f"{v:g}" for v in BOX.half_widths)
    lines = [
        f"Load box +-({box}) around the weight (0, 0, -1) at the object centre, "
        f"{len(BOX.signs)} vertices: a grasp is *robust* when it holds every load of the box, "
        "the cable tensions adapting to each. The loads a grasp holds form a convex set, so "
        "the vertices decide the whole box. Force margin: the radius of the largest ball of "
        "force offsets about the weight that the grasp holds (exact, square problem).",
        "",
        "| slice | design | grid | nominal [%] | robust [%] | median force margin | median "
        "moment margin |",
        "|---|---|---|---:|---:|---:|---:|",
    ]
    for row in map_rows:
        lines.append(
            f"| {row['slice']} | eq. ({row['design'][2:]}) | {row['grid']} | "
            f"{row['nominal_percent']:.2f} | {row['robust_percent']:.2f} | "
            f"{_cell(row['median_force_margin'])} | {_cell(row['median_moment_margin'])} |"
        )
    return lines


def _search_table(search) -> list[str]:
    lines = [
        "",
        "Robust design search (grid over the paper's ranges, sampled slice; percentages of the "
        "whole slice's kinematic workspace holding every load of the box):",
        "",
        "| slice | sets | robust winner | winner [%] | eq. (14) [%] | eq. (15) [%] | "
        "eq. (16) [%] |",
        "|---|---:|---|---:|---:|---:|---:|",
    ]
    for row in search:
        best = ", ".join(f"{k}={row['best'][k]:.3g}" for k in ("K2", "K3", "delta2", "delta3", "r"))
        paper = row["paper_percents"]
        lines.append(
            f"| {row['slice']} | {row['parameter_sets']:,} | {best} | {row['best_percent']:.2f} | "
            f"{paper['eq14']:.2f} | {paper['eq15']:.2f} | {paper['eq16']:.2f} |"
        )
    return lines


def _prediction_table(prediction) -> list[str]:
    lines = [
        "",
        "Which index predicts? Pooled over both slices and eqs. (14)-(16). AUC: probability "
        "that a feasible grasp scores above an infeasible one (0.5 chance; below 0.5 the index "
        "predicts the other way round). *robust | feasible*: among the nominally feasible "
        "grasps, separating those that hold the whole box. rho: Spearman with the force margin "
        "over the feasible grasps. Epsilon: 8 edges a cone, unit normal force, moments about "
        "the object centre over the largest centre-to-contact distance.",
        "",
        "| index | AUC feasible | AUC robust given feasible | rho with force margin |",
        "|---|---:|---:|---:|",
    ]
    for row in prediction:
        lines.append(
            f"| {row['label']} | {_cell(row['auc_feasible'])} | {_cell(row['auc_robust'])} | "
            f"{_cell(row['rho_margin'])} |"
        )
    return lines


def _markdown(map_rows, prediction, search) -> str:
    lines = _maps_table(map_rows) + _search_table(search) + _prediction_table(prediction)
    lines += [
        "",
        "The cone-Jacobian index and the friction margin are computed from the nominal "
        "solution, so they know the springs and the load: the cone-Jacobian index is positive "
        "exactly on the feasible set (its AUC for feasibility is 1 by construction); its "
        "information is in the robust column and the margin's rank. det(J_a^T), cond and "
        "sigma_min see the kinematics and the ratio only; epsilon and G see only where the "
        "contacts are on the object, and on this hand the contacts are fixed on the object, "
        "so epsilon varies only through the linearisation of the cones.",
    ]
    return "\n".join(lines)


def robust_section(hand: HandModel, quick: bool, progress, folder: Path) -> dict[str, object]:
    """The section: maps under the load box, robust search, index prediction, one figure."""
    from .. import plots

    progress.total += STEPS
    resolution = QUICK_RESOLUTION if quick else RESOLUTION
    studies = {name: _slice_study(hand, name, resolution[name], progress.step)
               for name in ("orientation", "position")}  # fmt: skip
    map_rows = []
    for name, study in studies.items():
        for key, design in study["designs"].items():
            mapped, indices = design["map"], design["indices"]
            feasible = mapped.statics.feasible
            map_rows.append(
                {
                    "slice": name,
                    "design": key,
                    "grid": "x".join(map(str, mapped.slice.grid_shape)),
                    "kinematic_count": mapped.kinematic_count,
                    "nominal_percent": 100.0 * feasible.sum() / max(mapped.kinematic_count, 1),
                    "robust_percent": mapped.feasible_percent,
                    "median_force_margin": _median(indices.force_margin[feasible]),
                    "median_moment_margin": _median(indices.moment_margin[feasible]),
                }
            )
    prediction = _prediction_rows(studies)
    search = _search_rows(hand, studies, quick, progress.step)
    orientation = studies["orientation"]
    chosen = orientation["designs"]["eq14"]
    name = "fig_robust_margin.png"

    def draw():
        workspace_slice = orientation["slice"]
        margin = np.full(workspace_slice.sample_count, np.nan)
        margin[chosen["map"].grasps.indices] = chosen["indices"].force_margin
        axes = workspace_slice.axes
        figure = plots.margin_figure(
            axes["pitch"], axes["roll"], margin.reshape(workspace_slice.grid_shape), prediction,
            "force disturbance margin, orientation slice, eq. (14)",
        )  # fmt: skip
        plots.save_figure(figure, folder / name)

    progress.step("robustness figure", draw)
    markdown = _markdown(map_rows, prediction, search) + f"\n\n![force margin and indices]({name})"
    return {
        "title": "Any possible external force: robust workspaces and which index predicts",
        "rows": {"maps": map_rows, "prediction": prediction, "search": search},
        "markdown": markdown,
        "figure": name,
    }


def _median(values: np.ndarray) -> float | None:
    values = values[np.isfinite(values)]
    return float(np.median(values)) if values.size else None
