"""A manipulation path as a figure: actuator coordinates, efforts and margins along the steps."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .output import new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..manipulation import ManipulationPath


def _shade_failures(ax, path: ManipulationPath) -> None:
    """Grey bands over the steps that are not feasible."""
    bad = ~path.feasible
    for step in np.flatnonzero(bad):
        ax.axvspan(step - 0.5, step + 0.5, color="0.85", linewidth=0, zorder=0)


def path_figure(path: ManipulationPath) -> Figure:
    """Three panels over the steps: actuator coordinates, efforts, friction margin and torque.

    The coordinates s = T^T theta [rad] are drawn as their change from step 0, then the
    efforts e (a_tau = T e); the last panel has the friction margin and the largest
    |actuation torque|. Infeasible steps are shaded.
    """
    figure = new_figure(2, 1)
    steps = np.arange(path.count)
    axes = figure.subplots(3, 1, sharex=True)
    for a, name in enumerate(path.actuator_names):
        change = path.actuator_positions[:, a] - path.actuator_positions[0, a]
        (line,) = axes[0].plot(steps, change, label=name)
        axes[1].plot(steps, path.actuator_efforts[:, a], color=line.get_color(), label=name)
    axes[0].set_ylabel("s - s(step 0) [rad]")
    axes[1].set_ylabel("actuator effort e")
    axes[1].axhline(0.0, color="0.4", linewidth=0.8)
    axes[2].plot(steps, path.friction_margin, color="tab:green", label="friction margin")
    axes[2].set_ylabel("friction margin", color="tab:green")
    twin = axes[2].twinx()
    twin.plot(steps, path.max_torque, color="tab:red", label="max |actuation torque|")
    twin.set_ylabel("max |actuation torque|", color="tab:red")
    axes[2].set_xlabel("step")
    for ax in axes:
        _shade_failures(ax, path)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2, loc="best")
    conditions = path.conditions
    status = "reached" if path.reached else "not reached"
    axes[0].set_title(
        f"{path.planner} path, {path.count - 1} steps (bound {path.step_bound:.3g}), {status}; "
        f"{conditions.actuation} actuation, "
        + (conditions.contact.describe() if conditions.contact else "the model's contact")
        + ("" if path.feasible.all() else "; grey: steps not feasible"),
        fontsize=9,
    )
    figure.tight_layout()
    return figure
