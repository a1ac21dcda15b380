"""The report's sections: Sec. III's workspaces, figures, actuation, design search, soft fingers."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..design.grid import PAPER_DESIGNS
from ..model import HandModel
from ..statics import Load, hand_design
from ..workspace import WorkspaceResult, make_slice, map_workspace, reachable_grasps
from .common import (
    DEFINITION_TEXT,
    KINEMATIC_DEFINITIONS,
    LOAD_READINGS,
    LOAD_TEXT,
    PAPER,
    SLICE_DESIGN,
    Progress,
    _gain,
    _row,
    number_text,
)


def workspace_tables(
    hand: HandModel, resolution: dict[str, int], progress: Progress
) -> tuple[dict, list[dict], dict[str, WorkspaceResult]]:
    """Both slices under eq. (14) and under the paper's set for the slice (15 or 16).

    Every load reading and kinematic definition is evaluated, the grasps (IK and screws)
    computed once per slice and definition.

    Returns:
        The summaries (``[slice][definition][load][design]``), comparison rows, and the maps
        used for figures (model joint limits, load at the object centre), keyed
        ``"<slice>/<design>"``.
    """
    summaries: dict[str, dict] = {}
    rows: list[dict] = []
    figures: dict[str, WorkspaceResult] = {}
    for name in ("orientation", "position"):
        workspace_slice = make_slice(hand, name, resolution[name])
        chosen = SLICE_DESIGN[name]
        designs = {key: hand_design(hand, PAPER_DESIGNS[key]) for key in ("eq14", chosen)}
        summaries[name] = {}
        for definition, limits in KINEMATIC_DEFINITIONS.items():
            _, grasps = progress.step(
                f"{name} slice {'x'.join(map(str, workspace_slice.grid_shape))}: grasps and screws "
                f"({DEFINITION_TEXT[definition]})",
                lambda s=workspace_slice, j=limits: reachable_grasps(hand, s.poses, joint_limits=j),
            )
            summaries[name][definition] = {}
            for point in LOAD_READINGS:
                load = Load(np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), point)
                results = {
                    key: map_workspace(
                        hand, workspace_slice, design, load, grasps=grasps, joint_limits=limits
                    )
                    for key, design in designs.items()
                }
                summaries[name][definition][point] = {k: r.summary() for k, r in results.items()}
                where = (DEFINITION_TEXT[definition], LOAD_TEXT[point])
                rows += _comparison_rows(name, results, where)
                if definition == "limits" and point == "object":
                    for key, result in results.items():
                        figures[f"{name}/{key}"] = result
    rows.sort(key=lambda row: row["quantity"].startswith("gain"))
    return summaries, rows, figures


def _comparison_rows(
    name: str, results: dict[str, WorkspaceResult], where: tuple[str, str]
) -> list[dict]:
    """Eq. (14), the slice's paper set and its gain, beside the paper's, for one reading."""
    chosen = SLICE_DESIGN[name]
    base, better = results["eq14"].feasible_percent, results[chosen].feasible_percent
    return [
        _row(
            f"feasible {name} workspace, eq. (14) [%]", PAPER[f"{name}_percent_eq14"], base, *where
        ),
        _row(f"feasible {name} workspace, eq. ({chosen[2:]}) [%]", None, better, *where),
        _row(
            f"gain of eq. ({chosen[2:]}) over eq. (14), {name} [%]",
            PAPER[f"{name}_gain_{chosen}"],
            _gain(better, base),
            *where,
        ),
    ]


def write_figures(figures: dict[str, WorkspaceResult], folder: Path) -> list[str]:
    """Figs. 5-8 of the paper as PNG files in ``folder``; returns their names."""
    from .. import plots

    eq14 = [figures["orientation/eq14"], figures["position/eq14"]]
    chosen = [figures["orientation/eq15"], figures["position/eq16"]]
    drawn = {
        "fig5_kinematic_workspaces.png": plots.kinematic_figure(eq14),
        "fig6_feasible_eq14.png": plots.feasible_figure(eq14, "Fig. 6"),
        "fig7_feasible_eq15_eq16.png": plots.feasible_figure(chosen, "Fig. 7"),
        "fig8_torque_vs_determinant.png": plots.torque_determinant_figure(chosen),
    }
    for name, figure in drawn.items():
        plots.save_figure(figure, folder / name)
    return list(drawn)


def actuation_comparison(
    hand: HandModel, resolution: dict[str, int], progress: Progress
) -> dict[str, object]:
    """The paper's underactuated hand beside the same hand fully actuated, eq. (14) springs.

    "Same motors": every actuator limited to the largest |actuation torque| the underactuated
    hand uses over its feasible set of that slice.
    """
    design = hand_design(hand, PAPER_DESIGNS["eq14"])
    rows = []
    for name in ("orientation", "position"):
        workspace_slice = make_slice(hand, name, resolution[name])
        _, grasps = reachable_grasps(hand, workspace_slice.poses)

        def run(actuation: str, limit: float | None, s=workspace_slice, g=grasps):
            return map_workspace(hand, s, design, grasps=g, actuation=actuation, torque_limit=limit)

        cable = run("cable", None)
        motors = float(np.nanmax(cable.max_actuation_torque[cable.feasible]))
        grid = "x".join(map(str, workspace_slice.grid_shape))
        full = progress.step(f"{name} slice {grid}: fully actuated", lambda r=run: r("full", None))
        limited = progress.step(
            f"{name} slice {grid}: fully actuated, torque limit {motors:.3f}",
            lambda r=run, t=motors: r("full", t),
        )
        rows.append(
            {
                "slice": name,
                "grid_shape": list(workspace_slice.grid_shape),
                "kinematic_count": cable.kinematic_count,
                "underactuated_percent": cable.feasible_percent,
                "full_percent": full.feasible_percent,
                "full_same_motors_percent": limited.feasible_percent,
                "torque_limit": motors,
                "ratio_to_full": cable.feasible_count / max(full.feasible_count, 1),
                "ratio_to_full_same_motors": cable.feasible_count / max(limited.feasible_count, 1),
            }
        )
    return {
        "title": "Underactuated versus fully actuated",
        "rows": rows,
        "markdown": _actuation_markdown(rows),
    }


def _actuation_markdown(rows: list[dict]) -> str:
    lines = [
        "Feasible share of the kinematic workspace [%], springs and ratio of eq. (14), load "
        "(0, 0, -1) at the object centre, model joint limits. Full actuation: one motor a "
        "joint, the actuation that minimises the largest |torque| subject to equilibrium, the "
        "exact friction cones and the limit.",
        "",
        "| slice | grid | underactuated (cables) | fully actuated | fully actuated, same motors "
        "| torque limit | under / full | under / full, same motors |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for row in rows:
        lines.append(
            f"| {row['slice']} | {'x'.join(map(str, row['grid_shape']))} | "
            f"{row['underactuated_percent']:.2f} | {row['full_percent']:.2f} | "
            f"{row['full_same_motors_percent']:.2f} | {row['torque_limit']:.3f} | "
            f"{row['ratio_to_full']:.2f} | {row['ratio_to_full_same_motors']:.2f} |"
        )
    lines += [
        "",
        "The follow-up literature reports that a well-designed underactuated hand reaches up to "
        "about half of the fully actuated workspace; the last two columns are our ratios for "
        "the paper's hand with eq. (14).",
    ]
    return "\n".join(lines)


EXPLORATION_RUNS = (  # slice, load point, joint limits
    ("orientation", "object", True),
    ("position", "object", True),
    ("position", "palm", False),
)
QUICK_STEPS = {"K2": 4, "K3": 4, "delta2": 2, "delta3": 2, "r": 4}


def exploration_section(
    hand: HandModel, resolution: dict[str, int], quick: bool, progress: Progress
) -> dict[str, object]:
    """Sec. III.B: our grid winners beside the paper's sets (15) and (16), evaluated by us."""
    from ..design import design_grid, design_space, explore

    grid = design_grid(QUICK_STEPS if quick else None, space=design_space(hand))
    rows = []
    for name, point, limits in EXPLORATION_RUNS:
        load = Load(np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), point)
        workspace_slice = make_slice(hand, name, resolution[name])
        result = progress.step(
            f"design search, {name} slice ({grid.parameter_sets:,} sets, {LOAD_TEXT[point]}, "
            f"{DEFINITION_TEXT['limits' if limits else 'real']})",
            lambda n=name, s=workspace_slice, w=load, j=limits: explore(
                hand, n, workspace_slice=s, grid=grid, load=w, joint_limits=j
            ),
        )
        chosen = SLICE_DESIGN[name]
        paper_percent = result.paper_parameter_percents[chosen]
        rows.append(
            {
                "slice": name,
                "load": LOAD_TEXT[point],
                "kinematic_workspace": DEFINITION_TEXT["limits" if limits else "real"],
                "best": result.best,
                "best_percent": result.best_percent,
                "baseline_percent": result.baseline_percent,
                "gain_percent": result.gain_percent,
                "paper_set": chosen,
                "paper_set_parameters": PAPER_DESIGNS[chosen],
                "paper_set_percent": paper_percent,
                "paper_set_gain_percent": _gain(paper_percent, result.baseline_percent),
                "paper_reported_gain": PAPER[f"{name}_gain_{chosen}"],
                "parameter_sets": grid.parameter_sets,
                "sample_count": result.sample_count,
                "evaluations_per_second": result.evaluations_per_second,
            }
        )

    markdown = _exploration_markdown(rows, grid.names, grid.parameter_sets)
    return {"title": "Design exploration (Sec. III.B)", "rows": rows, "markdown": markdown}


def _exploration_markdown(rows: list[dict], names, parameter_sets: int) -> str:
    def params(values: dict) -> str:
        return ", ".join(f"{k}={values[k]:.3g}" for k in names)

    lines = [
        f"Grid of {parameter_sets:,} parameter sets over the paper's ranges, searched on a "
        "sample of each slice; the winner and the paper's set are then mapped on the whole "
        "slice. Percentages of the kinematic workspace.",
        "",
        "| slice | load | kinematic workspace | our winner | ours [%] | gain over (14) | paper's "
        "set | paper's set, by us [%] | its gain, by us | its gain, paper |",
        "|---|---|---|---|---:|---:|---|---:|---:|---:|",
    ]
    for row in rows:
        lines.append(
            f"| {row['slice']} | {row['load']} | {row['kinematic_workspace']} | "
            f"{params(row['best'])} | {row['best_percent']:.2f} | "
            f"{number_text(row['gain_percent'], '+.2f', ' %')} | "
            f"eq. ({row['paper_set'][2:]}) | {row['paper_set_percent']:.2f} | "
            f"{number_text(row['paper_set_gain_percent'], '+.2f', ' %')} | "
            f"{row['paper_reported_gain']:+.2f} % |"
        )
    return "\n".join(lines)


def soft_contact_section(
    hand: HandModel, resolution: dict[str, int], progress: Progress, folder: Path
) -> dict[str, object]:
    """The paper's last open question: soft fingers, the share of both slices against gamma."""
    from .. import plots
    from .soft_contact import soft_contact_figure, soft_contact_study, study_markdown

    study = soft_contact_study(
        hand, hand_design(hand, PAPER_DESIGNS["eq14"]), resolution, step=progress.step
    )
    name = "fig_soft_contact.png"
    progress.step(
        "soft-contact figure",
        lambda: plots.save_figure(soft_contact_figure(study), folder / name),
    )
    return {
        "title": "Soft fingers: a different platform attachment",
        "rows": study.rows(),
        "markdown": study_markdown(study) + f"\n\n![feasible share against gamma]({name})",
    }
