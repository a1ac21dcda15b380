"""Robustness figure: the force disturbance margin map, and how well each index predicts."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .output import new_figure


def margin_figure(
    pitch: np.ndarray,
    roll: np.ndarray,
    margin: np.ndarray,
    predictions: Sequence[dict[str, object]],
    title: str,
):
    """The force margin map beside the indices' prediction scores.

    Left: the margin map (NaN outside the kinematic workspace, 0 where infeasible); right: per
    index the ROC AUC for nominal feasibility and for robust feasibility, and |Spearman rho|
    with the force margin.

    Args:
        pitch: ``(P,)`` the orientation slice's pitch values [rad].
        roll: ``(R,)`` its roll values [rad].
        margin: ``(P, R)`` the force disturbance margin over the slice's grid.
        predictions: per index, its name and scores.
        title: the figure's title.
    """
    figure = new_figure(2)
    ax = figure.add_subplot(1, 2, 1)
    shown = np.ma.masked_invalid(margin)
    image = ax.pcolormesh(np.degrees(roll), np.degrees(pitch), shown, shading="nearest",
                          cmap="viridis")  # fmt: skip
    figure.colorbar(image, ax=ax, label="force disturbance margin [force]")
    ax.set_xlabel("roll [deg]")
    ax.set_ylabel("pitch [deg]")
    ax.set_title(title, fontsize=9)
    ax = figure.add_subplot(1, 2, 2)
    names = [str(row["label"]) for row in predictions]
    keys = (("auc_feasible", "AUC, feasible"), ("auc_robust", "AUC, robust | feasible"),
            ("abs_rho_margin", "|rho| with force margin"))  # fmt: skip
    width = 0.27
    for offset, (key, label) in enumerate(keys):
        values = [np.nan if row[key] is None else row[key] for row in predictions]
        ax.barh(np.arange(len(names)) + (offset - 1) * width, values, width, label=label)
    ax.axvline(0.5, color="grey", linewidth=0.8, linestyle="--")
    ax.set_yticks(np.arange(len(names)), names, fontsize=8)
    ax.set_xlim(0, 1)
    ax.set_xlabel("pooled over both slices and eqs. (14)-(16)")
    ax.legend(fontsize=7, loc="lower right")
    figure.tight_layout()
    return figure
