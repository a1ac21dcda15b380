"""Figures of Sec. III as PNG (the paper's Figs. 5-8), rendered off-screen by matplotlib's Agg."""

from .figures import (
    contact_plane_normals,
    describe_design,
    describe_slice,
    draw_feasible,
    draw_kinematic,
    draw_torque_determinant,
    feasible_figure,
    kinematic_figure,
    plot_torque_determinant,
    plot_workspace,
    torque_determinant_figure,
    workspace_figure,
)
from .output import DPI, PANEL_SIZE, MissingDependency, check_output_path, new_figure, save_figure
from .path import path_figure
from .robust import margin_figure

__all__ = [
    "DPI",
    "PANEL_SIZE",
    "MissingDependency",
    "check_output_path",
    "contact_plane_normals",
    "describe_design",
    "describe_slice",
    "draw_feasible",
    "draw_kinematic",
    "draw_torque_determinant",
    "feasible_figure",
    "kinematic_figure",
    "margin_figure",
    "new_figure",
    "path_figure",
    "plot_torque_determinant",
    "plot_workspace",
    "save_figure",
    "torque_determinant_figure",
    "workspace_figure",
]
