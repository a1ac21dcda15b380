"""Heat maps of a sweep: the feasible share over each pair of varied parameters.

With more than two varied parameters a pair's map shows, in each cell, the largest share over
the other parameters (the best any geometry with those two values reached). With one varied
parameter the share is drawn against it. Invalid geometries are left blank (grey).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from ..plots import new_figure, save_figure
from .store import DONE

ANNOTATE_CELLS = 144  # write the value into every cell of maps up to 12 x 12


def _shares(dataset, variable: str) -> np.ndarray:
    done = dataset["status"].values == DONE
    return np.where(done, dataset[variable].values, np.nan)


def _pair_map(values: np.ndarray, axes: tuple[int, int]) -> np.ndarray:
    """Max over every axis but ``axes`` (NaN where all are NaN), ``axes[0]`` as rows."""
    others = tuple(a for a in range(values.ndim) if a not in axes)
    reduced = values
    if others:
        filled = np.where(np.isnan(values), -np.inf, values).max(axis=others)
        reduced = np.where(np.isneginf(filled), np.nan, filled)
    return reduced if axes[0] < axes[1] else reduced.T


def _panel(ax, table: np.ndarray, rows: np.ndarray, columns: np.ndarray, labels, title) -> None:
    top = max(1.0, float(np.nanmax(table))) if np.isfinite(table).any() else 1.0
    image = ax.imshow(table, origin="lower", aspect="auto", cmap=_colormap(), vmin=0.0, vmax=top)
    ax.set_xticks(range(len(columns)), [f"{v:.3g}" for v in columns], rotation=45)
    ax.set_yticks(range(len(rows)), [f"{v:.3g}" for v in rows])
    ax.set_xlabel(labels[1])
    ax.set_ylabel(labels[0])
    ax.set_title(title, fontsize=10)
    if table.size <= ANNOTATE_CELLS:
        for (i, j), value in np.ndenumerate(table):
            if np.isfinite(value):  # dark text on the light end of viridis
                colour = "k" if value > 0.6 * top else "w"
                ax.text(j, i, f"{value:.1f}", ha="center", va="center", fontsize=7, color=colour)
    if np.isfinite(table).any():
        from matplotlib.patches import Rectangle

        i, j = np.unravel_index(int(np.nanargmax(table)), table.shape)
        box = Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="red", linewidth=2.5)
        ax.add_patch(box)
    ax.figure.colorbar(image, ax=ax, label="feasible share of the kinematic workspace [%]")


def _colormap():
    import matplotlib

    return matplotlib.colormaps["viridis"].with_extremes(bad=(0.8, 0.8, 0.8))


def _titles(searched: bool) -> list[tuple[str, str]]:
    panels = [("feasible_percent", "model's springs")]
    if searched:
        panels.append(("best_percent", "best springs and ratio per geometry"))
    return panels


def _caption(figure, text: str) -> None:
    figure.text(0.5, 0.01, text, ha="center", va="bottom", fontsize=8.5, wrap=True)
    figure.subplots_adjust(bottom=0.2, top=0.88, wspace=0.35)


def _line_figure(dataset, name: str, panels, slice_name: str):
    figure = new_figure(1)
    ax = figure.add_subplot(1, 1, 1)
    values = dataset[name].values
    for variable, label in panels:
        ax.plot(values, _shares(dataset, variable), marker="o", label=label)
    ax.set_xlabel(name)
    ax.set_ylabel("feasible share of the kinematic workspace [%]")
    ax.grid(alpha=0.3)
    ax.legend()
    figure.suptitle(f"{slice_name} slice: feasible share against {name}", fontsize=12)
    _caption(figure, "each point one geometry")
    return figure


def write_heat_maps(
    dataset, names: tuple[str, ...], searched: bool, slice_name: str, folder: Path
) -> list[Path]:
    """Write ``feasible_<a>_<b>.png`` for every pair of varied parameters (or one line plot).

    Returns:
        The files written (each atomically).
    """
    panels = _titles(searched)
    if len(names) == 1:
        figure = _line_figure(dataset, names[0], panels, slice_name)
        return [save_figure(figure, folder / f"feasible_{names[0]}.png")]
    written = []
    for a, b in itertools.combinations(range(len(names)), 2):
        figure = new_figure(len(panels))
        for column, (variable, label) in enumerate(panels):
            ax = figure.add_subplot(1, len(panels), column + 1)
            table = _pair_map(_shares(dataset, variable), (a, b))
            rows, columns = dataset[names[a]].values, dataset[names[b]].values
            _panel(ax, table, rows, columns, (names[a], names[b]), label)
        figure.suptitle(
            f"{slice_name} slice: feasible share\nover {names[a]} and {names[b]}", fontsize=11
        )
        others = [n for i, n in enumerate(names) if i not in (a, b)]
        _caption(
            figure,
            (f"each cell the best over {', '.join(others)}; " if others else "")
            + "red frame: the largest; grey: invalid geometry",
        )
        written.append(save_figure(figure, folder / f"feasible_{names[a]}_{names[b]}.png"))
    return written
