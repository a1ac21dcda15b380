"""The object's path as the motors sweep: where it settles, feasible and stable or not."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .output import new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..manipulation.motors import MotorSweep


def motor_sweep_figure(result: MotorSweep) -> Figure:
    """Position and orientation of the settled object against the first swept input."""
    figure = new_figure(2)
    column = result.columns[0]
    inputs = result.inputs[:, column]
    order = np.argsort(inputs, kind="stable")
    labels = ("px", "py", "pz"), ("yaw", "pitch", "roll")
    for panel, (start, names) in enumerate(((0, labels[0]), (3, labels[1]))):
        ax = figure.add_subplot(1, 2, panel + 1)
        for offset, name in enumerate(names):
            ax.plot(inputs[order], result.poses[order, start + offset], label=name)
        unstable = result.feasible & ~result.stable
        ax.scatter(inputs[unstable], result.poses[unstable, start], s=8, c="r",
                   label="feasible, unstable")  # fmt: skip
        ax.set_xlabel(f"{result.names[0]} input")
        ax.set_ylabel("position [model length]" if panel == 0 else "angle [rad]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    figure.suptitle(
        f"settled object against {result.names[0]} ({int(result.settled.sum())} of "
        f"{len(result.settled)} inputs settle; gaps: no equilibrium)",
        fontsize=9,
    )
    figure.tight_layout()
    return figure
