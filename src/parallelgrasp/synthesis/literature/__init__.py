"""The follow-up literature's synthesis claims, tested with our sweeps on both slices.

Borràs and Dollar's dimensional synthesis of three-fingered hands (IJRR 2015) reports that the
best palm radius is about the object radius plus half a finger length, R_b ~ R_o + L / 2 with
L = l + d (in diameters: D_b ~ D_o + L), and that the distal link should be 1 to 1.2 times the
proximal one. :mod:`.study` runs the sweeps, :mod:`.claims` reads the claims off them,
:mod:`.text` words them and :mod:`.figure` draws them.

"Largest workspace" is read three ways: the kinematic workspace (the IJRR criterion, a
reachable set), the feasible one with the model's springs and its share.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .claims import link_rows, palm_rows
from .figure import write_study_figure
from .study import FULL, QUICK, run_study
from .text import TITLE, section_markdown

FIGURE_NAME = "fig_synthesis_literature.png"


def literature_section(
    data: Path,
    figures: Path,
    quick: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    step: Callable[[str, Callable[[], object]], object] | None = None,
) -> dict[str, object]:
    """The report section: ``{"title", "markdown", "rows", "plan", "finger_length", "figure"}``.

    Args:
        data: where the sweeps' stores go (a sweep found there is resumed).
        figures: where the heat map goes (linked from the markdown by its name).
        quick: tiny grids.
        workers: LocalCluster workers for all sweeps (0: in this process, no Dask).
        scheduler: an existing Dask cluster's address.
        step: the report's ``progress.step(label, work)``.
    """
    study = run_study(data, quick=quick, workers=workers, scheduler=scheduler, step=step)
    declared = dict(study[0].sweep.declared)
    finger_length = float(declared["proximal_length"]) + float(declared["distal_length"])
    rows = []
    for sweep in study:
        rows += palm_rows(sweep, finger_length) if sweep.name == "palm" else link_rows(sweep)
    figure = figures / FIGURE_NAME
    if step is None:
        write_study_figure(study, rows, figure)
    else:
        step("synthesis heat map", lambda: write_study_figure(study, rows, figure))
    markdown = section_markdown(rows, finger_length, quick)
    markdown += f"\n\n![kinematic workspace over the synthesis sweeps]({FIGURE_NAME})"
    return {
        "title": TITLE,
        "markdown": markdown,
        "rows": rows,
        "plan": QUICK if quick else FULL,
        "finger_length": finger_length,
        "figure": FIGURE_NAME,
    }


__all__ = ["FIGURE_NAME", "literature_section", "run_study"]
