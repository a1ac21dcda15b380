"""The study's heat map: the kinematic workspace over each sweep, the claims drawn on it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...plots import new_figure, save_figure
from ..store import DONE
from .claims import RATIO_CLAIM
from .study import SLICES, StudySweep


def _reached(study: StudySweep) -> np.ndarray:
    """The kinematic workspace in % of the sweep's largest (NaN: no geometry)."""
    dataset = study.dataset
    done = dataset["status"].values == DONE
    counts = np.where(done, dataset["kinematic_count"].values.astype(float), np.nan)
    top = np.nanmax(counts) if np.isfinite(counts).any() else 0.0
    return 100.0 * counts / top if top > 0 else counts


def _position(values: np.ndarray, value: float) -> float:
    """Where ``value`` falls on an evenly spaced axis, in cell units."""
    if len(values) < 2:
        return 0.0
    return (value - values[0]) / (values[1] - values[0])


def _frame(ax, column: float, row: float) -> None:
    from matplotlib.patches import Rectangle

    ax.add_patch(
        Rectangle((column - 0.5, row - 0.5), 1, 1, fill=False, edgecolor="red", linewidth=2)
    )


def _axes(ax, study: StudySweep, table: np.ndarray):
    import matplotlib

    colours = matplotlib.colormaps["viridis"].with_extremes(bad=(0.8, 0.8, 0.8))
    rows_name, columns_name = study.sweep.names
    rows, columns = (study.dataset[n].values for n in (rows_name, columns_name))
    image = ax.imshow(table, origin="lower", aspect="auto", cmap=colours, vmin=0.0, vmax=100.0)
    ax.set_xticks(range(len(columns)), [f"{v:.3g}" for v in columns], rotation=45)
    ax.set_yticks(range(len(rows)), [f"{v:.3g}" for v in rows])
    ax.set_xlabel(columns_name)
    ax.set_ylabel(rows_name)
    return image, rows, columns


def _palm_panel(ax, study: StudySweep, rows_of: list[dict]):
    table = _reached(study)
    image, palms, objects = _axes(ax, study, table)
    for j, row in enumerate(r for r in rows_of if r["slice"] == study.slice_name):
        if row["kinematic_count_best_at"] is not None:
            _frame(ax, j, _position(palms, row["kinematic_count_best_at"]))
        ax.plot(j, _position(palms, row["predicted"]), "wx", markersize=10, markeredgewidth=2)
    ax.set_title(f"{study.slice_name}: palm x object (x: D_o + L)", fontsize=10)
    return image


def _links_panel(ax, study: StudySweep, rows_of: list[dict]):
    table = _reached(study)
    image, proximal, distal = _axes(ax, study, table)
    lengths = np.linspace(proximal[0], proximal[-1], 50)
    for ratio in RATIO_CLAIM:  # the claimed band d = ratio * l
        ax.plot(_position(distal, ratio * lengths), _position(proximal, lengths), "w--", lw=1)
    for row in (r for r in rows_of if r["slice"] == study.slice_name):
        ratio = row["kinematic_count_best_at"]
        if ratio is not None and not row["kinematic_count_all_tie"]:  # no optimum: no frame
            length = row["total_length"] / (1.0 + ratio)
            _frame(ax, _position(distal, ratio * length), _position(proximal, length))
    ax.set_xlim(-0.5, len(distal) - 0.5)
    ax.set_ylim(-0.5, len(proximal) - 0.5)
    ax.set_title(f"{study.slice_name}: proximal x distal (dashed: d/l = 1, 1.2)", fontsize=10)
    return image


def write_study_figure(studies: list[StudySweep], rows: list[dict], path: Path) -> Path:
    """Both sweeps on both slices: each geometry's kinematic workspace, best cells framed.

    Palm panels frame, per object, the smallest palm of the largest kinematic workspace and
    mark D_o + L; link panels frame, per total length, the best pair and dash the claimed band.
    """
    figure = new_figure(2, 2)
    by_key = {(s.slice_name, s.name): s for s in studies}
    palm_rows = [r for r in rows if r["claim"] == "palm"]
    link_rows = [r for r in rows if r["claim"] == "links"]
    for k, slice_name in enumerate(SLICES):
        ax = figure.add_subplot(2, 2, 2 * k + 1)
        image = _palm_panel(ax, by_key[(slice_name, "palm")], palm_rows)
        ax = figure.add_subplot(2, 2, 2 * k + 2)
        _links_panel(ax, by_key[(slice_name, "links")], link_rows)
    figure.subplots_adjust(hspace=0.45, wspace=0.3, right=0.84, bottom=0.1)
    bar = figure.add_axes((0.88, 0.15, 0.02, 0.7))
    figure.colorbar(image, cax=bar, label="kinematic workspace, % of the sweep's largest")
    figure.suptitle("Kinematic workspace over the synthesis sweeps", fontsize=12)
    figure.text(
        0.5,
        0.01,
        "red frames: the largest kinematic workspace (per object / per finger length, none "
        "where every geometry ties); grey: a geometry the model refuses",
        ha="center",
        fontsize=8.5,
    )
    return save_figure(figure, path)
