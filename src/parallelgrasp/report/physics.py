"""Does a physics engine hold what the maps call feasible? The first step, sampled.

Both slices, eqs. (14)-(16): a few feasible grasps and a few infeasible by friction alone are
simulated for one step with Pinocchio's frictional point contacts and NCP solver
(:mod:`parallelgrasp.physics`); the table counts the agreement (feasible that stick,
infeasible that slide) among those whose friction margin is farther than the threshold from 0,
and lists every disagreement with its margin.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..design.grid import PAPER_DESIGNS
from ..model import HandModel
from ..physics import AGREEMENT_THRESHOLD, FirstStepCheck, confirm_sampled
from ..plots.output import new_figure, save_figure
from ..statics import hand_design
from ..workspace import make_slice, map_workspace
from .common import Progress

if TYPE_CHECKING:
    from matplotlib.figure import Figure

CONFIRM_COUNT = 20  # grasps of each class a slice and design: a small N, the report's budget
FIGURE = "fig_physics.png"


def physics_section(
    hand: HandModel, resolution: dict[str, int], progress: Progress, folder: Path
) -> dict[str, object]:
    """The first-step agreement of both slices and eqs. (14)-(16), a table and a figure."""
    rows, checks = [], {}
    for name in ("orientation", "position"):
        workspace_slice = make_slice(hand, name, resolution[name])

        def work(s=workspace_slice, slice_name=name):
            for label, values in PAPER_DESIGNS.items():
                design = hand_design(hand, values)
                result = map_workspace(hand, s, design)
                check = confirm_sampled(hand, result.statics, design, result.grasps.joint_angles,
                                        result.grasps.rotations, CONFIRM_COUNT)  # fmt: skip
                checks[(slice_name, label)] = check
                row = _row(slice_name, label, check, result.grasps.indices, s.poses)
                rows.append({**row, "torque_limit": result.statics.torque_limit})

        progress.step(f"physics engine, {name} slice: first steps of eqs. (14)-(16)", work)
    progress.step("physics figure", lambda: save_figure(physics_figure(checks), folder / FIGURE))
    return {
        "title": "Does a physics engine hold what the maps call feasible?",
        "rows": rows,
        "markdown": _markdown(rows) + f"\n\n![first step against friction margin]({FIGURE})",
    }


def _row(name: str, label: str, check: FirstStepCheck, indices, poses) -> dict:
    feasible, infeasible = check.agreement(True), check.agreement(False)
    wrong = np.flatnonzero(check.disagrees)
    return {
        "slice": name,
        "design": label,
        "dt": check.dt,
        "feasible": feasible,
        "friction_infeasible": infeasible,
        "max_force_difference": check.max_force_difference(),
        "disagreements": [
            {"pose": poses[indices[check.rows[i]]], "friction_margin": float(check.margins[i]),
             "expected": "stick" if check.expected_stick[i] else "slip"}  # fmt: skip
            for i in wrong
        ],
    }


def _share(counts: dict) -> str:
    far = counts["far_from_edge"]
    return f"{counts['far_agree']} / {far}" if far else "none"


def _values(rows: list[dict], key: str) -> str:
    """The distinct values of ``key`` over the rows, as text ("none" for None)."""

    def text(value: object) -> str:
        if value is None:
            return "none"
        return f"{value:g}" if isinstance(value, float) else str(value)

    return ", ".join(dict.fromkeys(text(row[key]) for row in rows))


def _markdown(rows: list[dict]) -> str:
    limits = _values(rows, "torque_limit")
    within = "no torque limit" if limits == "none" else f"within the torque limit {limits}"
    lines = [
        f"First step (dt = {_values(rows, 'dt')}) of up to {CONFIRM_COUNT} feasible grasps and "
        f"{CONFIRM_COUNT} infeasible by friction alone (cables pulling, {within}) a slice and "
        "design, drawn with a fixed seed; agreement among those with |friction margin| > "
        f"{AGREEMENT_THRESHOLD:g}. Load at the object centre, model joint limits, gravity off. "
        "Every number here was computed in this run.",
        "",
        "| slice | design | feasible that stick | infeasible that slide | max rel. force diff. "
        "| unconverged | disagreements |",
        "|---|---|---:|---:|---:|---:|---|",
    ]
    for row in rows:
        diff = row["max_force_difference"]
        disagreements = "; ".join(
            f"{d['expected']} expected, margin {d['friction_margin']:.2g}"
            for d in row["disagreements"]
        ) or "none"
        lines.append(
            f"| {row['slice']} | {row['design']} | {_share(row['feasible'])} | "
            f"{_share(row['friction_infeasible'])} | "
            f"{'n/a' if diff is None else f'{diff:.1e}'} | "
            f"{row['feasible']['unconverged'] + row['friction_infeasible']['unconverged']} | "
            f"{disagreements} |"
        )
    return "\n".join(lines)


def physics_figure(checks: dict[tuple[str, str], FirstStepCheck]) -> Figure:
    """First-step slip speed against the statics' friction margin, per slice (eqs. 14-16)."""
    names = sorted({name for name, _ in checks})
    figure = new_figure(len(names))
    for column, name in enumerate(names):
        ax = figure.add_subplot(1, len(names), column + 1)
        own = [(label, check) for (key, label), check in checks.items() if key == name]
        for label, check in own:
            speeds = np.maximum(check.slip_speeds, 1e-18)  # a stuck contact's 0 on the log axis
            ax.scatter(check.margins, speeds, s=10, label=label)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_yscale("log")
        ax.set_xlabel("statics' friction margin (min over contacts)")
        ax.set_ylabel("largest slip speed after the first step")
        ax.set_title(f"{name} slice: {_outcome([check for _, check in own])}", fontsize=8)
        ax.legend(fontsize=7)
    figure.tight_layout()
    return figure


def _outcome(checks: list[FirstStepCheck]) -> str:
    """"a / b feasible stick, c / d infeasible slide" summed over the checks."""

    def counts(expected: bool) -> tuple[int, int]:
        both = [check.agreement(expected) for check in checks]
        return sum(c["agree"] for c in both), sum(c["sampled"] for c in both)

    stick, slide = counts(True), counts(False)
    return f"{stick[0]} / {stick[1]} feasible stick, {slide[0]} / {slide[1]} infeasible slide"
