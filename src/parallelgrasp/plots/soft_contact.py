"""The soft-finger figure: feasible share of each slice against the torsional friction."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .output import new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..soft_contact import SoftContactStudy


def soft_contact_figure(study: SoftContactStudy) -> Figure:
    """Share [%] against gamma, a line per slice, the point contact's share dashed."""
    figure = new_figure(1)
    ax = figure.add_subplot(1, 1, 1)
    for name, values in study.percents.items():
        grid = "x".join(map(str, study.grid_shapes[name]))
        (line,) = ax.plot(study.gammas, values, marker="o", label=f"{name} slice ({grid})")
        ax.axhline(
            study.point_percents[name], color=line.get_color(), linestyle="--", linewidth=0.8
        )
    ax.set_xlabel("torsional friction gamma [model length unit]")
    ax.set_ylabel("feasible share of the kinematic workspace [%]")
    ax.set_title("Soft fingers, elliptic cone; dashed: point contact (eq. 14 design)")
    ax.grid(alpha=0.3)
    ax.legend()
    return figure
