"""The page's browser panel: per-configuration text, legend, and the stepping control.

The text of each configuration (pose, actuation torques, fingertip forces, feasibility) is
rendered here; ``browse.js`` shows it beside meshcat's scene and steps through the animation.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path

import numpy as np

from ..model import HandModel
from ..statics import Actuation, Design, Load, StaticsResult, hand_actuation, limit_text
from ..workspace import WorkspaceResult
from .meshes import (
    ARROW_COLOR,
    ARROW_OUT_COLOR,
    CONE_PULL_COLOR,
    CONE_PUSH_COLOR,
    INFEASIBLE_GREY,
    MARKER_COLOR,
    UNSTABLE_COLOR,
    colormap_css,
    hex_color,
)
from .sequence import GraspSequence
from .window import SetControl

CONTROL_NAME = "configuration"


def _number(value: float, digits: int = 4) -> str:
    if not math.isfinite(value):
        return "&ndash;"
    text = f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text  # no "-0.0000"


def _flag(good: bool, yes: str, no: str) -> str:
    return f'<td class="pg-ok">{yes}</td>' if good else f'<td class="pg-bad">{no}</td>'


def _degrees(value: float) -> str:
    return f"{math.degrees(value):+.1f}&deg;"


def actuator_columns(
    hand: HandModel, actuation: str | Actuation = "cable"
) -> tuple[list[list[int]], list[str]]:
    """Actuator indices per finger and a label for each column of the widest finger.

    Column j holds every finger's j-th actuator. Its label is that actuator's name without its
    finger's own prefix where every finger with a j-th actuator names it alike, else
    ``"actuator j torque"`` (fingers of different joints, as a thumb and the others).

    Args:
        hand: the hand.
        actuation: the statics result's actuation, or its name (``"full"``: a motor a joint).
    """
    actuators = actuation if isinstance(actuation, Actuation) else hand_actuation(hand, actuation)
    names, owner = actuators.names, actuators.owner
    per_finger = [list(np.flatnonzero(owner == k)) for k in range(hand.finger_count)]
    local = [
        [_local_name(names[i], finger.name) for i in indices]
        for finger, indices in zip(hand.fingers, per_finger, strict=True)
    ]
    labels = []
    for j in range(max(len(indices) for indices in per_finger)):
        found = {names_k[j] for names_k in local if j < len(names_k)}
        labels.append(f"{found.pop()} torque" if len(found) == 1 else f"actuator {j + 1} torque")
    return per_finger, labels


def _local_name(name: str, prefix: str) -> str:
    """An actuator's name without its finger's prefix and the ``_motor`` suffix."""
    short = name[len(prefix) :] if name.startswith(prefix) else name
    return short.strip("_").removesuffix("_motor") or name


def failure_reasons(hand: HandModel, statics: StaticsResult, row: int) -> list[str]:
    """Why configuration ``row`` is not feasible (empty when it is)."""
    if statics.singular[row]:
        return ["singular configuration: the equilibrium equations are singular"]
    if np.isnan(statics.efforts[row]).all():  # the conic solver found no admissible member
        if statics.limit_blocks[row]:
            limit = limit_text(statics.torque_limit)
            return [f"every admissible actuation needs a torque above {limit}"]
        return ["no actuation meets equilibrium, the cones and the pulling cables together"]
    reasons = []
    for k, finger in enumerate(hand.fingers):
        if not statics.cable_positive[row, k]:
            reasons.append(f"{finger.name}: the cable would have to push")
        if not statics.in_friction_cone[row, k]:
            reasons.append(f"{finger.name}: force outside its friction cone")
    if statics.limit_blocks[row]:
        reasons.append(f"an actuation torque above the limit {limit_text(statics.torque_limit)}")
    return reasons


def how_made(statics: StaticsResult) -> str:
    """One line: the actuation, contact model, load reading and torque limit."""
    limit = statics.torque_limit
    load = (
        "force at the object centre"
        if statics.load_point == "object"
        else ("moment about the palm origin")
    )
    return (
        f"{statics.actuation.name} actuation &middot; "
        f"{html.escape(statics.contact_model.describe())}"
        f" &middot; load: {load} &middot; "
        + ("no torque limit" if limit is None else f"torque limit {limit_text(limit)}")
    )


def slice_title(result: WorkspaceResult) -> str:
    """The panel's first line for a workspace slice."""
    grid = " &times; ".join(map(str, result.slice.grid_shape))
    return (
        f"{result.slice.name} slice, {grid}: {result.kinematic_count} reachable, "
        f"{result.feasible_count} feasible ({result.feasible_percent:.2f} %)"
    )


def frame_html(hand: HandModel, frames: GraspSequence, row: int, label: str | None = None) -> str:
    """The panel text of configuration ``row``: pose, feasibility, torques and forces.

    ``label`` names the configuration (``"step 3 of 100"``); by default its slice sample.
    """
    statics, p = frames.statics, frames.poses[row]
    index = int(frames.slice_indices[row])
    origin = label or (f"slice sample {index}" if index >= 0 else "pose")
    lines = [
        f"<div>{origin}: p = ({p[0]:+.3f}, {p[1]:+.3f}, {p[2]:+.3f}) &middot; "
        f"yaw {_degrees(p[3])} &middot; pitch {_degrees(p[4])} &middot; roll {_degrees(p[5])}</div>"
    ]
    lines.append(f'<div class="pg-how">{how_made(statics)}</div>')
    reasons = failure_reasons(hand, statics, row)
    if statics.feasible[row]:
        lines.append(
            f'<div><span class="pg-ok">feasible</span> &middot; max |actuation torque| '
            f"{_number(statics.max_actuation_torque[row])} &middot; friction margin "
            f"{_number(statics.friction_margin[row], 3)}</div>"
        )
    else:
        text = "; ".join(html.escape(r) for r in reasons)
        lines.append(f'<div><span class="pg-bad">not feasible</span>: {text}</div>')
    if frames.margins is not None:
        force, moment = frames.margins[row]
        lines.append(
            f'<div class="pg-margin">disturbance margin: force {_number(force)} &middot; '
            f"moment {_number(moment)}</div>"
        )
    if frames.stability_margin is not None and not np.isnan(frames.stability_margin[row]):
        lines.append(stability_html(bool(frames.stable[row]), frames.stability_margin[row]))
    if not statics.singular[row]:
        lines.append(_statics_table(hand, statics, row))
    return "".join(lines)


def stability_html(stable: bool, margin: float) -> str:
    """One line: stable or unstable, and the stability margin (inf: rigid, no free motion)."""
    word = '<span class="pg-ok">stable</span>' if stable else '<span class="pg-bad">unstable</span>'
    if math.isinf(margin):
        return f'<div class="pg-stability">{word}: rigid, the actuators leave no free motion</div>'
    return f'<div class="pg-stability">{word} &middot; stability margin {_number(margin)}</div>'


def _statics_table(hand: HandModel, statics: StaticsResult, row: int) -> str:
    """Per finger its own actuators' torques (padded to the widest finger), forces, cone."""
    per_finger, labels = actuator_columns(hand, statics.actuation)
    pull_only = statics.actuation.pull_only
    cables = [bool(pull_only[indices].any()) for indices in per_finger]
    header = "".join(f"<th>{html.escape(label)}</th>" for label in labels)
    rows = [
        f"<tr><th></th>{header}<th>F<sub>n</sub></th><th>|F<sub>t</sub>|/F<sub>n</sub></th>"
        + ("<th>cable</th>" if any(cables) else "")
        + "<th>cone</th></tr>"
    ]
    for k, finger in enumerate(hand.fingers):
        torques = "".join(
            f"<td>{_number(statics.actuation_torques[row, a])}</td>" for a in per_finger[k]
        )
        torques += "<td>&ndash;</td>" * (len(labels) - len(per_finger[k]))
        normal = statics.normal_forces[row, k]
        ratio = statics.tangential_forces[row, k] / normal if normal > 0 else math.inf
        cable = ""
        if cables[k]:
            cable = _flag(statics.cable_positive[row, k], "pulls", "pushes")
        elif any(cables):
            cable = "<td>&ndash;</td>"
        cone = _flag(statics.in_friction_cone[row, k], "inside", "outside")
        rows.append(
            f"<tr><td>{html.escape(finger.name)}</td>{torques}<td>{_number(normal)}</td>"
            f"<td>{_number(ratio, 3) if math.isfinite(ratio) else '&ndash;'}</td>"
            f"{cable}{cone}</tr>"
        )
    return "<table>" + "".join(rows) + "</table>"


def legend_html(
    design: Design,
    load: Load,
    slice_name: str | None,
    torque_range: tuple[float, float] | None,
    force_per_length: float,
    max_length: float,
    colour_label: str = "max |actuation torque|",
    cables: bool = True,
    unstable: bool = False,
) -> str:
    """The legend: the cloud's colours, cones, the arrow scale, the design and the load.

    Args:
        design: the design of the grasps.
        load: their load.
        slice_name: the shown slice, ``None`` without one.
        torque_range: the colour map's range, ``None`` without feasible poses.
        force_per_length: force drawn by an arrow of unit length.
        max_length: arrows are clipped at this length.
        colour_label: what colours the feasible poses.
        cables: the hand has pulling cables (a direct-drive hand has no cable to push, no
            cable ratio r).
        unstable: the cloud shows the unstable feasible poses in their own colour.
    """
    swatch = '<span class="pg-swatch" style="background: {}"></span>'
    parts = []
    if slice_name is not None:
        where = (
            "contact-plane normal R e<sub>z</sub> of each reachable pose, on the sphere"
            if slice_name == "orientation"
            else "object centre of each reachable pose"
        )
        parts.append(f"points: {where}")
        parts.append(swatch.format(hex_color(MARKER_COLOR)) + "this configuration<br>")
        if torque_range is not None:
            bar = f'<span class="pg-bar" style="background: {colormap_css()}"></span>'
            parts.append(
                f"{'stable' if unstable else 'feasible'}, by {html.escape(colour_label)}: "
                f"{torque_range[0]:.3g}{bar}{torque_range[1]:.3g}"
            )
        if unstable:
            parts.append(swatch.format(hex_color(UNSTABLE_COLOR)) + "feasible, unstable")
        grey = hex_color(int(round(255 * INFEASIBLE_GREY)) * 0x010101)
        parts.append(swatch.format(grey) + "reachable, not feasible<br>")
    parts.append(
        swatch.format(hex_color(CONE_PULL_COLOR))
        + f"friction cone (atan &mu; = {math.degrees(math.atan(design.friction)):.1f}&deg;)"
        + (swatch.format(hex_color(CONE_PUSH_COLOR)) + "cable would push" if cables else "")
        + swatch.format(hex_color(ARROW_COLOR))
        + f"fingertip force (length 1 = |F| {force_per_length:.3g}, clipped at {max_length:.2g})"
        + swatch.format(hex_color(ARROW_OUT_COLOR))
        + "outside its cone"
    )
    described = {k: v for k, v in design.describe().items() if cables or k != "r"}
    values = ", ".join(f"{k} = {v:g}" for k, v in described.items())
    parts.append(
        f'<br><span class="pg-dim">{html.escape(values)}; {html.escape(load.describe())}</span>'
    )
    return " ".join(parts)


def browse_control(
    title: str, frames: list[str], legend: str, fps: float, start: int, target_x: float
) -> SetControl:
    """The page control: a slider over the configurations, with its panel script.

    Args:
        title: the panel's first line.
        frames: the panel text of each configuration.
        legend: the legend below it.
        fps: keyframes per second of the animation.
        start: configuration shown first.
        target_x: the camera orbits the point ``(target_x, 0, 0)`` of the palm frame.
    """
    data = {
        "target": target_x,
        "title": title,
        "frames": [{"html": text} for text in frames],
        "legend": legend,
        "fps": fps,
        "start": int(start),
        "control": CONTROL_NAME,
    }
    script = (Path(__file__).with_name("browse.js")).read_text(encoding="utf-8")
    # "</" must not appear inside the page's <script> element
    payload = json.dumps(data, allow_nan=False).replace("</", "<\\/")
    callback = script.replace("__DATA__", payload)
    return SetControl(CONTROL_NAME, callback, int(start), 0, max(len(frames) - 1, 0), 1)
