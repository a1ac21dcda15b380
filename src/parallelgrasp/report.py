"""The ``reproduce`` job: Section III regenerated, our numbers beside the paper's.

Every number in the "ours" column is computed in the run; the paper's values are quoted from
the paper (Sec. III) and only ever appear beside ours with the difference.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .design.grid import PAPER_DESIGNS
from .errors import InvalidInput
from .files import make_temporary, release, remove_leftovers
from .model import HandModel
from .report_robust import robust_section
from .statics import Load, hand_design
from .workspace import WorkspaceResult, make_slice, map_workspace, reachable_grasps

# Quoted from the paper, Sec. III.A-B (percentages of the kinematic workspace, and gains).
PAPER = {
    "orientation_percent_eq14": 27.67,
    "position_percent_eq14": 21.38,
    "orientation_gain_eq15": 87.20,
    "position_gain_eq16": 47.75,
}
QUICK_RESOLUTION = {"orientation": 61, "position": 25}
# Full actuation solves a conic program per grasp (~1 ms): its comparison runs on these grids.
ACTUATION_RESOLUTION = {"orientation": 91, "position": 31}
QUICK_ACTUATION_RESOLUTION = {"orientation": 31, "position": 15}
LOAD_READINGS = ("object", "palm")
KINEMATIC_DEFINITIONS = {"limits": True, "real": False}  # name -> joint_limits
DEFINITION_TEXT = {
    "limits": "real IK within the joint limits",
    "real": "real IK (paper's definition)",
}
LOAD_TEXT = {"object": "force at the object centre", "palm": "moment about the palm origin"}


@dataclass
class Progress:
    """Step lines on stderr: ``[2/7] position workspace ... 1.2 s``."""

    total: int
    stream: object = field(default_factory=lambda: sys.stderr)
    done: int = 0

    def step(self, label: str, work: Callable[[], object]) -> object:
        """Run one step, announcing it and its duration."""
        self.done += 1
        print(f"[{self.done}/{self.total}] {label} ...", end="", file=self.stream, flush=True)
        started = time.perf_counter()
        value = work()
        print(f" {time.perf_counter() - started:.1f} s", file=self.stream, flush=True)
        return value


def number_text(value: float | None, spec: str, unit: str = "") -> str:
    """``value`` formatted, or ``n/a`` when it is undefined (None or NaN)."""
    if value is None or not np.isfinite(value):
        return "n/a"
    return f"{value:{spec}}{unit}"


def _same(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return a is b
    return abs(a - b) < 1e-9


def _gain(better: float, base: float) -> float | None:
    """``100 (better / base - 1)`` [%]; None (undefined) when ``base`` is 0."""
    return 100.0 * (better / base - 1.0) if base else None


def _row(
    quantity: str, paper: float | None, ours: float | None, kinematic: str, load: str
) -> dict[str, object]:
    return {
        "quantity": quantity,
        "paper": paper,
        "ours": ours,
        "difference": None if paper is None or ours is None else ours - paper,
        "kinematic_workspace": kinematic,
        "load": load,
    }


SLICE_DESIGN = {"orientation": "eq15", "position": "eq16"}  # the paper's set for each slice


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
                base, better = results["eq14"].feasible_percent, results[chosen].feasible_percent
                where = (DEFINITION_TEXT[definition], LOAD_TEXT[point])
                rows.append(
                    _row(
                        f"feasible {name} workspace, eq. (14) [%]",
                        PAPER[f"{name}_percent_eq14"],
                        base,
                        *where,
                    )
                )
                rows.append(
                    _row(f"feasible {name} workspace, eq. ({chosen[2:]}) [%]", None, better, *where)
                )
                gain_key = f"{name}_gain_{chosen}"
                rows.append(
                    _row(
                        f"gain of eq. ({chosen[2:]}) over eq. (14), {name} [%]",
                        PAPER[gain_key],
                        _gain(better, base),
                        *where,
                    )
                )
                if definition == "limits" and point == "object":
                    for key, result in results.items():
                        figures[f"{name}/{key}"] = result
    rows.sort(key=lambda row: row["quantity"].startswith("gain"))
    return summaries, rows, figures


def write_figures(figures: dict[str, WorkspaceResult], folder: Path) -> list[str]:
    """Figs. 5-8 of the paper as PNG files in ``folder``; returns their names."""
    from . import plots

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
    return {
        "title": "Underactuated versus fully actuated",
        "rows": rows,
        "markdown": "\n".join(lines),
    }


def collapse_rows(rows: list[dict]) -> list[dict]:
    """Merge rows of one quantity whose value does not depend on a reading ("either")."""
    merged: list[dict] = []
    for row in rows:
        for other in merged:
            if other["quantity"] == row["quantity"] and _same(other["ours"], row["ours"]):
                for key in ("kinematic_workspace", "load"):
                    if other[key] != row[key]:
                        other[key] = "either"
                break
        else:
            merged.append(dict(row))
    return merged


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
    from .design import design_grid, design_space, explore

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

    def params(values: dict) -> str:
        return ", ".join(f"{k}={values[k]:.3g}" for k in grid.names)

    lines = [
        f"Grid of {grid.parameter_sets:,} parameter sets over the paper's ranges, searched on a "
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
    return {"title": "Design exploration (Sec. III.B)", "rows": rows, "markdown": "\n".join(lines)}


def _markdown_table(rows: list[dict]) -> str:
    lines = [
        "| quantity | kinematic workspace | load (0, 0, -1, 0, 0, 0) | paper | ours | ours - paper"
        " |",
        "|---|---|---|---:|---:|---:|",
    ]
    for row in rows:
        paper = "" if row["paper"] is None else f"{row['paper']:.2f}"
        diff = "" if row["difference"] is None else f"{row['difference']:+.2f}"
        lines.append(
            f"| {row['quantity']} | {row['kinematic_workspace']} | {row['load']} | {paper} | "
            f"{number_text(row['ours'], '.2f')} | {diff} |"
        )
    return "\n".join(lines)


def soft_contact_section(
    hand: HandModel, resolution: dict[str, int], progress: Progress, folder: Path
) -> dict[str, object]:
    """The paper's last open question: soft fingers, the share of both slices against gamma."""
    from . import plots
    from .soft_contact import soft_contact_study, study_markdown

    study = soft_contact_study(
        hand, hand_design(hand, PAPER_DESIGNS["eq14"]), resolution, step=progress.step
    )
    name = "fig_soft_contact.png"
    progress.step(
        "soft-contact figure",
        lambda: plots.save_figure(plots.soft_contact_figure(study), folder / name),
    )
    return {
        "title": "Soft fingers: a different platform attachment",
        "rows": study.rows(),
        "markdown": study_markdown(study) + f"\n\n![feasible share against gamma]({name})",
    }


def render_markdown(results: dict) -> str:
    """report.md from results.json's content (the two never disagree)."""
    res = results["resolution"]
    parts = [
        "# Section III reproduced",
        "",
        f"Model: `{results['model']}`. Grids: orientation {res['orientation']}^2 (pitch, roll in "
        f"[-pi/2, pi/2], p = (0, 0, 1.15), yaw 0), position {res['position']}^3 (R = I). "
        f"{'Quick run (coarse grids).' if results['quick'] else ''}",
        "",
        "The paper's numbers are quoted from its Sec. III; every number under *ours* was computed "
        "in this run.",
        "",
        _markdown_table(collapse_rows(results["comparison"])),
        "",
    ]
    for extra in results.get("sections", []):
        parts += [f"## {extra['title']}", "", extra["markdown"], ""]
    if results.get("figures"):
        parts += ["## Figures", ""]
        parts += [f"![{name}]({name})" for name in results["figures"]]
        parts.append("")
    parts.append(f"Computed in {results['seconds']:.1f} s.")
    return "\n".join(parts) + "\n"


STAGING_PREFIX = ".reproduce-"


def _existing_folder(out_dir: Path) -> Path:
    """The nearest folder of ``out_dir`` and its parents that exists (created folders wait)."""
    folder = out_dir
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise InvalidInput("--out", f"cannot write to {out_dir}: {folder} is a file, not a folder")
    return folder


def check_output_folder(out_dir: str | os.PathLike[str]) -> Path:
    """The output folder, checked before any work: a name, not a file, in a writable place."""
    if not str(out_dir).strip():
        raise InvalidInput("--out", "an empty folder name; give the folder for the report")
    out = Path(out_dir)
    folder = _existing_folder(out)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InvalidInput("--out", f"cannot write to {out}: {folder} is not writable")
    return out


def _prepare_output(out_dir: Path) -> Path:
    """A staging folder where the outputs will go, without creating ``out_dir`` yet.

    Staging folders of earlier runs that were killed are removed first.
    """
    folder = _existing_folder(check_output_folder(out_dir))
    remove_leftovers(folder, STAGING_PREFIX)
    try:  # removed by the watcher should this process be killed
        return make_temporary(folder, STAGING_PREFIX, directory=True, guard=True)[1]
    except OSError as e:
        raise InvalidInput("--out", f"cannot write to {out_dir}: {e.strerror}") from e


def check_hand(hand: HandModel, resolutions: Sequence[dict[str, int]]) -> None:
    """Refuse, before the long work, a hand for which Section III cannot be computed.

    The paper's sets and the design grid's corners must be designs of the hand, and under
    eq. (14) every slice must hold a feasible grasp at every grid the run uses (the gains and
    the motors of the actuation comparison are relative to it).

    Raises:
        ParallelGraspError subclasses: naming what the hand cannot do.
    """
    from .design import design_grid, design_space

    for values in PAPER_DESIGNS.values():
        hand_design(hand, values)
    grid = design_grid(space=design_space(hand))
    for corner in (0, -1):
        hand_design(hand, {k: v[corner] for k, v in grid.values.items()})
    eq14 = hand_design(hand, PAPER_DESIGNS["eq14"])
    for name in ("orientation", "position"):
        for resolution in sorted({r[name] for r in resolutions}):
            result = map_workspace(hand, make_slice(hand, name, resolution), eq14)
            if not result.feasible_count:
                grid = "x".join(map(str, result.slice.grid_shape))
                raise InvalidInput(
                    "--model",
                    f"the hand holds no grasp of the {name} slice {grid} under eq. (14) "
                    f"({result.kinematic_count} of {result.slice.sample_count} poses "
                    "reachable, none feasible): Section III cannot be reproduced with it",
                )


def reproduce(
    hand: HandModel,
    out_dir: str | os.PathLike[str] = "out",
    quick: bool = False,
    stream: object = None,
) -> dict:
    """Run the whole job and write DIR/report.md, DIR/results.json and the figures.

    Files are written to a staging folder and moved into place only when all are complete, so
    an interrupted run leaves the previous report intact.

    Args:
        hand: the hand (the paper's for the comparison to mean anything).
        out_dir: output folder.
        quick: coarse grids (for tests).
        stream: where progress goes (stderr by default).

    Returns:
        The content of results.json.
    """
    started = time.perf_counter()
    out = check_output_folder(out_dir)
    resolution = (
        QUICK_RESOLUTION
        if quick
        else {name: make_slice(hand, name).grid_shape[0] for name in ("orientation", "position")}
    )
    check_hand(hand, [resolution, QUICK_ACTUATION_RESOLUTION if quick else ACTUATION_RESOLUTION])
    staging = _prepare_output(out)
    try:
        progress = Progress(total=11 + len(EXPLORATION_RUNS), stream=stream or sys.stderr)
        summaries, rows, maps = workspace_tables(hand, resolution, progress)
        exploration = exploration_section(hand, resolution, quick, progress)
        comparison = actuation_comparison(
            hand, QUICK_ACTUATION_RESOLUTION if quick else ACTUATION_RESOLUTION, progress
        )
        soft = soft_contact_section(
            hand, QUICK_ACTUATION_RESOLUTION if quick else ACTUATION_RESOLUTION, progress, staging
        )
        robust = robust_section(hand, quick, progress, staging)
        results = {
            "model": hand.source,
            "quick": quick,
            "resolution": resolution,
            "paper": PAPER,
            "paper_designs": PAPER_DESIGNS,
            "workspace": summaries,
            "comparison": rows,
            "actuation_comparison": comparison["rows"],
            "figures": progress.step("Figs. 5-8", lambda: write_figures(maps, staging)),
            "exploration": exploration["rows"],
            "soft_contact": soft["rows"],
            "robustness": robust["rows"],
            "sections": [exploration, comparison, soft, robust],
        }
        results["seconds"] = time.perf_counter() - started
        text = json.dumps(_clean(results), indent=2, allow_nan=False)  # strict JSON
        (staging / "results.json").write_text(text)
        (staging / "report.md").write_text(render_markdown(results))
        out.mkdir(parents=True, exist_ok=True)
        for item in sorted(staging.iterdir(), key=lambda p: p.name == "report.md"):
            os.replace(item, out / item.name)
    except OSError as e:
        raise InvalidInput("--out", f"cannot write to {out}: {e.strerror}") from e
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        release(staging)
    return results


def _clean(value: object) -> object:
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, np.generic):
        return _clean(value.item())
    return value
