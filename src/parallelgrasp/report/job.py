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
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..design.grid import PAPER_DESIGNS
from ..errors import InvalidInput
from ..files import make_temporary, release, remove_leftovers
from ..model import HandModel
from ..statics import hand_design
from ..synthesis.literature import literature_section
from ..synthesis.literature.study import SLICES, SWEEPS
from ..workspace import make_slice, map_workspace
from .common import (
    ACTUATION_RESOLUTION,
    PAPER,
    QUICK_ACTUATION_RESOLUTION,
    QUICK_RESOLUTION,
    Progress,
    _markdown_table,
    collapse_rows,
)
from .pads import pads_section
from .physics import physics_section
from .robust import robust_section
from .sections import (
    EXPLORATION_RUNS,
    actuation_comparison,
    exploration_section,
    soft_contact_section,
    workspace_tables,
    write_figures,
)
from .stability import stability_section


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
    from ..design import design_grid, design_space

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
        progress = Progress(total=STEPS, stream=stream or sys.stderr)
        results = _compute(hand, resolution, quick, progress, staging)
        results["seconds"] = time.perf_counter() - started
        _publish(results, staging, out)
    except OSError as e:
        raise InvalidInput("--out", f"cannot write to {out}: {e.strerror}") from e
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        release(staging)
    return results


# grasps 4, exploration runs, actuation 4, stability 2 + figure, soft contact 2 + figure, pads 1,
# Figs. 5-8, the synthesis sweeps and their heat map (the robustness section adds its own)
STEPS = 19 + len(EXPLORATION_RUNS) + len(SLICES) * len(SWEEPS) + 1
SYNTHESIS_DATA = ".synthesis"  # the sweeps' stores, in the staging folder: not published


def _compute(
    hand: HandModel, resolution: dict[str, int], quick: bool, progress: Progress, staging: Path
) -> dict:
    """Every section's numbers and figures (the figures into ``staging``): results.json."""
    actuation_grid = QUICK_ACTUATION_RESOLUTION if quick else ACTUATION_RESOLUTION
    summaries, rows, maps = workspace_tables(hand, resolution, progress)
    exploration = exploration_section(hand, resolution, quick, progress)
    comparison = actuation_comparison(hand, actuation_grid, progress)
    stability = stability_section(hand, actuation_grid, exploration["rows"], progress, staging)
    soft = soft_contact_section(hand, actuation_grid, progress, staging)
    robust = robust_section(hand, quick, progress, staging)
    physics = physics_section(hand, actuation_grid, progress, staging)
    pads = pads_section(progress)
    literature = literature_section(
        staging / SYNTHESIS_DATA,
        staging,
        quick=quick,
        workers=0 if quick else None,  # quick: in this process, no cluster to start
        step=progress.step,
    )
    return {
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
        "stability": stability["rows"],
        "robustness": robust["rows"],
        "physics": physics["rows"],
        "pads": pads["rows"],
        "synthesis_literature": {
            "rows": literature["rows"],
            "plan": literature["plan"],
            "finger_length": literature["finger_length"],
            "figure": literature["figure"],
        },
        "sections": [
            exploration, comparison, stability, soft, robust, physics, pads,
            _section(literature),
        ],
    }


def _section(section: dict) -> dict:
    return {key: section[key] for key in ("title", "rows", "markdown")}


def _publish(results: dict, staging: Path, out: Path) -> None:
    """results.json and report.md into ``staging``, then every output into ``out``."""
    shutil.rmtree(staging / SYNTHESIS_DATA, ignore_errors=True)
    text = json.dumps(_clean(results), indent=2, allow_nan=False)  # strict JSON
    (staging / "results.json").write_text(text)
    (staging / "report.md").write_text(render_markdown(results))
    out.mkdir(parents=True, exist_ok=True)
    for item in sorted(staging.iterdir(), key=lambda p: p.name == "report.md"):
        os.replace(item, out / item.name)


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
