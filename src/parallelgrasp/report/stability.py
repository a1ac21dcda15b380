"""The paper's left-out question answered: which feasible grasps stay when nudged.

Both slices, eqs. (14)-(16) and the design search's winners, under the actuator models a
builder of the paper's hand would choose: every actuator a force source (the paper's statics);
the base motors position-held with the cables at constant tension; series-elastic actuators of
a stated stiffness. The stable feasible share is of the kinematic workspace, like the feasible
share.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..design.grid import PAPER_DESIGNS
from ..model import HandModel
from ..plots.output import new_figure, save_figure
from ..statics import hand_design
from ..workspace import WorkspaceResult, make_slice, map_workspace, reachable_grasps
from .common import Progress

if TYPE_CHECKING:
    from matplotlib.figure import Figure

SERIES_STIFFNESS = 10.0  # [torque per rad of the actuator's coordinate]: a stiff SEA
MODELS = {
    "force sources": "force",
    "bases held, cables at constant tension": "position,force,position,force,position,force",
    f"series elastic, K = {SERIES_STIFFNESS:g}": f"elastic:{SERIES_STIFFNESS:g}",
}
FIGURE_MODEL = "bases held, cables at constant tension"
FIGURE = "fig_stability.png"


def stability_section(
    hand: HandModel,
    resolution: dict[str, int],
    winners: list[dict],
    progress: Progress,
    folder: Path,
) -> dict[str, object]:
    """Stable feasible shares for every design and actuator model, a table and a figure.

    Args:
        hand: the paper's hand.
        resolution: samples per axis of each slice.
        winners: the design search's rows (``slice``, ``best``) of the exploration section.
        progress: the report's progress.
        folder: where the figure goes.
    """
    rows, shown = [], {}
    for name in ("orientation", "position"):
        workspace_slice = make_slice(hand, name, resolution[name])
        designs = _designs(name, winners)
        _, grasps = progress.step(
            f"stability, {name} slice: {len(designs)} designs x {len(MODELS)} actuator models",
            lambda s=workspace_slice: reachable_grasps(hand, s.poses),
        )
        for label, values in designs.items():
            design = hand_design(hand, values)
            row = {"slice": name, "design": label, "parameters": values}
            for model_label, model in MODELS.items():
                result = map_workspace(
                    hand, workspace_slice, design, grasps=grasps, actuator_model=model
                )
                row["feasible_percent"] = result.feasible_percent
                row[model_label] = result.stable_percent
                if label == "eq14" and model_label == FIGURE_MODEL:
                    shown[name] = result
            rows.append(row)
    progress.step("stability figure", lambda: save_figure(stability_figure(shown), folder / FIGURE))
    return {
        "title": "Will the grasp stay? Stability of the feasible grasps",
        "rows": rows,
        "markdown": _markdown(rows) + f"\n\n![where stability is lost]({FIGURE})",
    }


def _designs(name: str, winners: list[dict]) -> dict[str, dict]:
    """Eqs. (14)-(16) and the design search's winners on this slice."""
    designs = {key: dict(values) for key, values in PAPER_DESIGNS.items()}
    for count, row in enumerate(r for r in winners if r["slice"] == name):
        names = PAPER_DESIGNS["eq14"]  # the searched parameters (the rest are counts)
        designs[f"winner {count + 1} ({row['load']}, {row['kinematic_workspace']})"] = {
            key: value for key, value in row["best"].items() if key in names
        }
    return designs


def _markdown(rows: list[dict]) -> str:
    header = " | ".join(MODELS)
    lines = [
        "Stable and feasible share of the kinematic workspace [%] (load at the object centre, "
        "model joint limits; eigenvalues of the restricted stiffness in (dp / L, dphi), see "
        "docs/stiffness.md). Every number here was computed in this run.",
        "",
        f"| slice | design | feasible | {header} |",
        "|---|---|---:|" + "---:|" * len(MODELS),
    ]
    for row in rows:
        cells = " | ".join(f"{row[m]:.2f}" for m in MODELS)
        lines.append(
            f"| {row['slice']} | {row['design']} | {row['feasible_percent']:.2f} | {cells} |"
        )
    lines += ["", *_winner_lines(rows)]
    return "\n".join(lines)


def _winner_lines(rows: list[dict]) -> list[str]:
    """Whether the plain search's winners stay ahead of the paper's set once stable is asked."""
    out = []
    for name, chosen in (("orientation", "eq15"), ("position", "eq16")):
        paper = next(r for r in rows if r["slice"] == name and r["design"] == chosen)
        for row in (r for r in rows if r["slice"] == name and r["design"].startswith("winner")):
            verdicts = [
                f"{m}: {'ahead' if row[m] > paper[m] else 'not ahead'} ({row[m]:.2f} vs "
                f"{paper[m]:.2f})"
                for m in MODELS
            ]
            out.append(f"- {name}, {row['design']} against {chosen}: " + "; ".join(verdicts))
    return out


def stability_figure(shown: dict[str, WorkspaceResult]) -> Figure:
    """Feasible grasps of eq. (14), stable or not, and their stability margin, per slice."""
    figure = new_figure(len(shown))
    for column, (name, result) in enumerate(shown.items()):
        ax = figure.add_subplot(1, len(shown), column + 1)
        stability = result.stability
        poses = result.slice.poses[result.stable_indices]
        x, y, labels = _axes(name, poses)
        keep = np.ones(len(poses), dtype=bool) if name == "orientation" else _section(poses)
        margin = stability.margin
        finite = np.abs(margin[np.isfinite(margin)])
        bound = float(finite.max()) if finite.size else 1.0
        cloud = ax.scatter(
            x[keep], y[keep], c=margin[keep], cmap="coolwarm_r", s=6, vmin=-bound, vmax=bound
        )
        stable = result.stable[result.stable_indices]
        ax.scatter(x[keep & stable], y[keep & stable], facecolors="none", edgecolors="k", s=14)
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
        ax.set_title(
            f"{name} slice, eq. (14), {FIGURE_MODEL}:\nfeasible grasps by stability margin "
            f"(circled: stable, {result.stable_count} of {result.feasible_count})",
            fontsize=8,
        )
        figure.colorbar(cloud, ax=ax, label="smallest eigenvalue (scaled)")
    figure.tight_layout()
    return figure


def _axes(name: str, poses: np.ndarray):
    if name == "orientation":
        return np.degrees(poses[:, 4]), np.degrees(poses[:, 5]), ("pitch [deg]", "roll [deg]")
    return poses[:, 0], poses[:, 2], ("x (the section nearest y = 0)", "z")


def _section(poses: np.ndarray) -> np.ndarray:
    """The position slice's samples nearest y = 0 (a vertical section through the palm axis)."""
    y = poses[:, 1]
    return np.abs(y - y[np.argmin(np.abs(y))]) < 1e-12
