"""The paper's Figs. 5-8 from mapped workspace slices.

Every figure names its slice, design parameters and load reading in its titles and caption.
Functions ``*_figure`` return a :class:`matplotlib.figure.Figure`; ``draw_*`` fill one axes.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InvalidInput
from ..statics import limit_text
from ..statics.wording import actuation_text, shown_design
from ..workspace import WorkspaceResult
from .output import check_output_path, new_figure, save_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.collections import PathCollection
    from matplotlib.figure import Figure

TORQUE_COLORMAP = "viridis_r"  # light (yellow) = low torque, dark (purple) = high
HEIGHT_COLORMAP = "viridis"  # dark = low object z, as the paper's Fig. 8
CONTEXT_GREY = (0.55, 0.55, 0.55)
KINEMATIC_BLUE = (0.12, 0.33, 0.62)


# ---------------------------------------------------------------------------------------------
# data of a panel


def contact_plane_normals(contact_points: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """``(N, 3)`` unit normals of the plane through the contact points, palm frame.

    Args:
        contact_points: ``(N, n, 3)`` contact points, palm frame; n >= 3 (the plane of best
            fit when n > 3).
        reference: ``(N, 3)`` a direction on the side the normal must point to (the object's
            z axis R e_z).
    """
    points = np.asarray(contact_points, dtype=float)
    centred = points - points.mean(axis=1, keepdims=True)
    _, _, vt = np.linalg.svd(centred)  # the least-variance direction is the plane normal
    normals = vt[:, -1, :]
    flip = np.einsum("ni,ni->n", normals, reference) < 0
    return np.where(flip[:, None], -normals, normals)


def _points(result: WorkspaceResult) -> np.ndarray:
    """``(K, 3)`` what a dot shows for each reachable grasp (rows follow ``result.grasps``)."""
    grasps = result.grasps
    if result.slice.name == "orientation":
        return contact_plane_normals(grasps.contact_points, grasps.rotations[:, :, 2])
    return grasps.positions


def describe_slice(result: WorkspaceResult) -> str:
    """One line: where the slice is and its grid."""
    workspace_slice = result.slice
    grid = " x ".join(map(str, workspace_slice.grid_shape))
    axes = workspace_slice.axes
    if workspace_slice.name == "orientation":
        x, y, z, yaw = workspace_slice.poses[0, :4] + 0.0  # its own position and yaw (no -0)
        pitch, roll = np.degrees(axes["pitch"]), np.degrees(axes["roll"])
        return (
            f"p = ({x:.4g}, {y:.4g}, {z:.4g}), yaw {np.degrees(yaw):.4g} deg, "
            f"pitch [{pitch[0]:.0f}, {pitch[-1]:.0f}] deg, "
            f"roll [{roll[0]:.0f}, {roll[-1]:.0f}] deg, grid {grid}"
        )
    box = ", ".join(f"{n} [{axes[n][0]:.2f}, {axes[n][-1]:.2f}]" for n in "xyz")
    return f"R = I, {box}, grid {grid}"


def describe_design(result: WorkspaceResult) -> str:
    """Two lines: the design, the load reading, the kinematic definition."""
    values = shown_design(result.design.describe(), result.statics)
    design = ", ".join(f"{k} = {v:g}" for k, v in values.items())
    limits = "model joint limits" if result.joint_limits else "joint limits ignored"
    torque = (
        "no torque limit"
        if result.torque_limit is None
        else (f"torque limit {limit_text(result.torque_limit)}")
    )
    how = f"{actuation_text(result.statics)}, {result.statics.contact_model.describe()}, {torque}"
    return f"{design}\n{result.load.describe()}; {limits}; {result.method.replace('_', ' ')}; {how}"


def _finish(figure: Figure, heading: str, caption: Sequence[str], columns: int, **margins) -> None:
    """Wrapped heading and caption sized to the figure's width, and margins that keep clear."""
    import textwrap

    width = 92 * columns  # characters of 8.5 pt text across a panel (checked on the renders)
    heading = textwrap.fill(heading, int(0.8 * width))  # 12 pt
    figure.suptitle(heading, fontsize=12)
    lines = [textwrap.fill(line, width) for text in caption for line in text.splitlines()]
    figure.text(0.5, 0.01, "\n".join(lines), ha="center", va="bottom", fontsize=8.5)
    count = sum(line.count("\n") + 1 for line in lines)
    top = 0.84 if "\n" in heading else 0.88
    figure.subplots_adjust(top=top, bottom=0.06 + 0.03 * count, **margins)


def _results(results: WorkspaceResult | Sequence[WorkspaceResult]) -> list[WorkspaceResult]:
    listed = [results] if isinstance(results, WorkspaceResult) else list(results)
    if not listed:
        raise InvalidInput("results", "need at least one workspace result to draw")
    return listed


# ---------------------------------------------------------------------------------------------
# panels


def _setup_3d(ax: Axes, result: WorkspaceResult, points: np.ndarray) -> None:
    _tidy_3d(ax)
    if result.slice.name == "orientation":
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 37), np.linspace(0, np.pi, 19))
        ax.plot_wireframe(
            np.cos(u) * np.sin(v),
            np.sin(u) * np.sin(v),
            np.cos(v),
            color=(0.75, 0.75, 0.75),
            linewidth=0.4,
            alpha=0.5,
        )
        ring = np.linspace(0, 2 * np.pi, 181)
        ax.plot(np.cos(ring), np.sin(ring), 0 * ring, color=(0.35, 0.35, 0.35), linewidth=0.8)
        ax.plot([0, 0], [0, 0], [0, 1.15], color=(0.35, 0.35, 0.35), linewidth=0.8)
        ax.text(0, 0, 1.2, "palm normal", fontsize=7, ha="center")
        ax.set(xlim=(-1, 1), ylim=(-1, 1), zlim=(-1, 1), xlabel="x", ylabel="y", zlabel="z")
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=25, azim=-60)
        return
    lower, upper = result.slice.poses[:, :3].min(axis=0), result.slice.poses[:, :3].max(axis=0)
    if len(points):
        lower, upper = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (lower + upper), 0.5 * max(float(np.max(upper - lower)), 1e-6)
    ax.set(
        xlim=(centre[0] - half, centre[0] + half),
        ylim=(centre[1] - half, centre[1] + half),
        zlim=(centre[2] - half, centre[2] + half),
        xlabel="x",
        ylabel="y",
        zlabel="z",
    )
    ax.set_box_aspect((1, 1, 1))  # equal scales: the cloud keeps the hand's proportions
    ax.view_init(elev=20, azim=-60)


def _marker_size(count: int) -> float:
    """Dot area [pt^2]: dense clouds get fine dots, sparse ones (coarse grids) visible ones."""
    return float(np.clip(30000.0 / max(count, 1), 0.8, 12.0))


def _tidy_3d(ax: Axes) -> None:
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
        axis.pane.set_alpha(0.25)
    ax.tick_params(labelsize=7, pad=0)


def draw_kinematic(ax: Axes, result: WorkspaceResult) -> None:
    """Fig. 5 panel: contact-plane normals on the unit sphere, or object centres in 3-D."""
    points = _points(result)
    _setup_3d(ax, result, points)
    what = "contact-plane normals" if result.slice.name == "orientation" else "object centres"
    ax.set_title(
        f"Kinematic {result.slice.name} workspace: {what}\n"
        f"{result.kinematic_count} of {result.slice.sample_count} poses reachable",
        fontsize=10,
    )
    if not len(points):
        ax.text2D(0.5, 0.5, "no reachable pose", transform=ax.transAxes, ha="center")
        return
    size = _marker_size(len(points))
    if result.slice.name == "orientation":
        ax.scatter(*points.T, s=size, color=KINEMATIC_BLUE, alpha=0.9, linewidths=0)
        return
    # a solid cloud of centres hides its shape: shade the dots by height (darker = higher)
    low, high = float(points[:, 2].min()), float(points[:, 2].max())
    ax.scatter(
        *points.T,
        s=size,
        c=points[:, 2],
        cmap="Blues",
        vmin=low - 0.5 * (high - low),
        vmax=high,
        alpha=0.85,
        linewidths=0,
    )
    ax.text2D(0.02, 0.95, "shade: darker = higher z", transform=ax.transAxes, fontsize=8)


def draw_feasible(ax: Axes, result: WorkspaceResult, figure: Figure) -> PathCollection | None:
    """Fig. 6/7 panel: feasible grasps coloured by max |actuation torque|, the rest grey.

    Returns:
        The scatter of the feasible grasps (its colour limits are the torque's min and max),
        or ``None`` when no grasp is feasible.
    """
    points = _points(result)
    _setup_3d(ax, result, points)
    feasible = result.statics.feasible
    ax.set_title(
        f"Feasible {result.slice.name} workspace: {result.feasible_count} of "
        f"{result.kinematic_count} reachable = {result.feasible_percent:.2f} %",
        fontsize=10,
    )
    if len(points) and (~feasible).any():
        ax.scatter(
            *points[~feasible].T,
            s=_marker_size(len(points)),
            color=CONTEXT_GREY,
            alpha=0.12,
            linewidths=0,
            depthshade=False,
        )
    if not feasible.any():
        ax.text2D(0.5, 0.5, "no feasible grasp", transform=ax.transAxes, ha="center")
        return None
    torque = result.statics.max_actuation_torque[feasible]
    low, high = float(torque.min()), float(torque.max())
    scatter = ax.scatter(
        *points[feasible].T,
        c=torque,
        cmap=TORQUE_COLORMAP,
        vmin=low,
        vmax=high,
        s=2.0 * _marker_size(len(points)),
        linewidths=0,
        depthshade=False,
    )
    bar = figure.colorbar(scatter, ax=ax, orientation="horizontal", fraction=0.04, pad=0.06)
    bar.set_ticks(np.linspace(low, high, 5))
    bar.ax.tick_params(labelsize=8)
    bar.set_label(f"max |actuation torque|:  min {low:.4g},  max {high:.4g}", fontsize=9)
    return scatter


def _symlog_ticks(values: np.ndarray, linear: float) -> list[float]:
    """0 and the powers of ten beyond the linear part, on the sides that hold data."""
    ticks = {0.0}
    for sign in (-1.0, 1.0):
        side = sign * values[sign * values > 0]
        if not side.size:
            continue
        power = int(np.ceil(np.log10(2.0 * linear)))  # clear of the 0 label
        while 10.0**power <= 1.5 * side.max():
            ticks.add(sign * 10.0**power)
            power += 1
    return sorted(ticks)


def draw_torque_determinant(
    ax: Axes, result: WorkspaceResult, figure: Figure
) -> PathCollection | None:
    """Fig. 8 panel: mean |actuation torque| against det(J_a^T), coloured by the object's z.

    Returns:
        The scatter (``None`` when no grasp is feasible).
    """
    statics = result.statics
    feasible = statics.feasible
    ax.set_title(
        f"{result.slice.name.capitalize()} workspace: {int(feasible.sum())} feasible grasps",
        fontsize=10,
    )
    ax.set_xlabel("det(J_a^T)")
    ax.set_ylabel("mean |actuation torque|")
    ax.grid(True, linewidth=0.3, alpha=0.6)
    if not feasible.any():
        ax.text(0.5, 0.5, "no feasible grasp", transform=ax.transAxes, ha="center")
        return None
    determinant = statics.det_ja[feasible]
    mean_torque = np.abs(statics.actuation_torques[feasible]).mean(axis=1)
    z = result.grasps.positions[feasible, 2]
    order = np.argsort(-z)  # low z (dark) drawn last, on top
    low, high = float(z.min()), float(z.max())
    scatter = ax.scatter(
        determinant[order],
        mean_torque[order],
        c=z[order],
        cmap=HEIGHT_COLORMAP,
        vmin=low,
        vmax=high if high > low else low + 1e-9,
        s=_marker_size(len(z)) * 1.5,
        alpha=0.8,
        linewidths=0,
    )
    spread = np.abs(determinant)
    linear = float(f"{max(np.percentile(spread, 25), 1e-6):.2g}")  # a round bound to read
    if spread.max() > 100.0 * linear:
        # heavy tails (a few grasps far from any singularity): linear near det = 0, where the
        # torques grow, and logarithmic beyond, so that every feasible grasp stays in view
        ax.set_xscale("symlog", linthresh=linear, linscale=1.0)
        ax.axvspan(-linear, linear, color=(0.85, 0.85, 0.85), alpha=0.35, linewidth=0, zorder=0)
        ax.set_xlabel(f"det(J_a^T)   (symmetric log axis: linear in the shaded ±{linear:.3g})")
        from matplotlib.ticker import NullLocator

        ticks = _symlog_ticks(determinant, linear)
        ax.set_xticks(ticks, [f"{t:.6g}" for t in ticks])
        ax.xaxis.set_minor_locator(NullLocator())
    bar = figure.colorbar(scatter, ax=ax, orientation="horizontal", fraction=0.05, pad=0.12)
    bar.ax.tick_params(labelsize=8)
    if high > low:
        bar.set_ticks(np.linspace(low, high, 5))
        bar.set_label(f"object z (darker = lower):  min {low:.3g},  max {high:.3g}", fontsize=9)
    else:
        bar.set_ticks([low])
        bar.set_label(f"object z = {low:.3g} for every pose of this slice", fontsize=9)
    return scatter


# ---------------------------------------------------------------------------------------------
# figures


def _slice_figure(results, draw, heading: str, three_d: bool = True) -> Figure:
    listed = _results(results)
    figure = new_figure(len(listed))
    lines = []
    for column, result in enumerate(listed):
        kwargs = {"projection": "3d"} if three_d else {}
        ax = figure.add_subplot(1, len(listed), column + 1, **kwargs)
        draw(ax, result, figure)
        lines.append(f"{result.slice.name}: {describe_slice(result)}; {describe_design(result)}")
    left, space = (0.04, 0.1) if three_d else (0.1, 0.25)
    _finish(figure, heading, lines, len(listed), left=left, right=0.96, wspace=space)
    return figure


def kinematic_figure(results: WorkspaceResult | Sequence[WorkspaceResult]) -> Figure:
    """Fig. 5: the kinematic workspace of each slice, one panel per result."""
    return _slice_figure(
        results,
        lambda ax, result, _: draw_kinematic(ax, result),
        "Fig. 5: kinematic workspaces (orientation: normal of the contact plane; "
        "position: object centre)",
    )


def feasible_figure(
    results: WorkspaceResult | Sequence[WorkspaceResult], label: str = "Fig. 6"
) -> Figure:
    """Figs. 6 and 7: the feasible workspace of each slice coloured by max |actuation torque|."""
    return _slice_figure(
        results,
        draw_feasible,
        f"{label}: feasible workspaces, colour = max |actuation torque| "
        "(light = low, dark = high); grey: reachable, not feasible",
    )


def torque_determinant_figure(
    results: WorkspaceResult | Sequence[WorkspaceResult],
) -> Figure:
    """Fig. 8: mean |actuation torque| against det(J_a^T) over each slice's feasible grasps."""
    return _slice_figure(
        results,
        draw_torque_determinant,
        "Fig. 8: mean |actuation torque| against det(J_a^T), feasible grasps",
        three_d=False,
    )


def workspace_figure(result: WorkspaceResult) -> Figure:
    """One slice: its kinematic workspace (Fig. 5) beside its feasible one (Fig. 6)."""
    figure = new_figure(2)
    draw_kinematic(figure.add_subplot(1, 2, 1, projection="3d"), result)
    draw_feasible(figure.add_subplot(1, 2, 2, projection="3d"), result, figure)
    heading = f"{result.slice.name.capitalize()} slice: {describe_slice(result)}"
    _finish(figure, heading, [describe_design(result)], 2, left=0.03, right=0.97)
    return figure


def plot_workspace(result: WorkspaceResult, path: str | os.PathLike) -> Path:
    """Draw :func:`workspace_figure` and write it as PNG (``parallelgrasp workspace --plot``)."""
    check_output_path(path)
    return save_figure(workspace_figure(result), path)


def plot_torque_determinant(
    results: WorkspaceResult | Sequence[WorkspaceResult], path: str | os.PathLike
) -> Path:
    """Draw :func:`torque_determinant_figure` and write it as PNG (``indices --plot``)."""
    check_output_path(path)
    return save_figure(torque_determinant_figure(results), path)
