"""The follow-up literature's synthesis claims, tested with our sweeps on both slices.

Borràs and Dollar's dimensional synthesis of three-fingered hands (IJRR 2015) reports that the
best palm radius is about the object radius plus half a finger length, R_b ~ R_o + L / 2 with
L = l + d (in diameters: D_b ~ D_o + L), and that the distal link should be 1 to 1.2 times the
proximal one. Two sweeps of the paper's hand test them:

- palm: ``palm_diameter`` x ``object_diameter``; per object, the palm with the largest
  workspace against D_o + L;
- links: ``proximal_length`` x ``distal_length`` on grids of equal step, so each
  anti-diagonal holds fingers of one total length L; per L, the ratio d / l with the largest
  workspace against 1 to 1.2.

"Largest workspace" is read three ways: the kinematic workspace (the IJRR criterion, a
reachable set), the feasible one with the model's springs and its share. The position slice
uses one box for every geometry, so counts compare as volumes; the orientation slice is the
paper's, at the fixed height p_z = 1.15, which favours fingers that reach that height.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .evaluate import Settings
from .figures import write_heat_maps
from .run import synthesize
from .store import DONE
from .sweep import make_sweep, parse_vary

POSITION_BOX = (-1.6, 1.6, -1.6, 1.6, 0.0, 3.2)  # holds every reachable position of the sweeps
FULL = {
    "resolution": {"orientation": 41, "position": 21},
    "palm": "palm_diameter=1.2:3.6:13",
    "object": "object_diameter=0.5:1:3",
    "proximal": "proximal_length=0.6:1.4:9",
    "distal": "distal_length=0.4:1.2:9",
}
QUICK = {
    "resolution": {"orientation": 9, "position": 7},
    "palm": "palm_diameter=1.6:2.8:4",
    "object": "object_diameter=0.75:0.75:1",
    "proximal": "proximal_length=0.8:1.2:3",
    "distal": "distal_length=0.6:1:3",
}
RATIO_CLAIM = (1.0, 1.2)
MEASURES = {
    "kinematic_count": "kinematic workspace",
    "feasible_count": "feasible workspace",
    "feasible_percent": "feasible share",
}


@dataclass(frozen=True)
class StudySweep:
    """One stored sweep of the study: its slice, name, Dataset and figures."""

    slice_name: str
    name: str
    dataset: object
    figures: tuple[Path, ...]


def _settings(slice_name: str, resolution: int) -> Settings:
    options = (("box", POSITION_BOX),) if slice_name == "position" else ()
    return Settings(slice_name=slice_name, resolution=resolution, slice_options=options)


def run_study(
    folder: Path,
    quick: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    step: Callable[[str, Callable[[], object]], object] | None = None,
) -> list[StudySweep]:
    """Run (or resume) the two sweeps on both slices into ``folder``.

    Args:
        folder: output folder; each sweep goes to ``folder/<slice>_<name>/``.
        quick: tiny grids (tests).
        workers: LocalCluster workers, as :func:`.run.synthesize` (0: in this process).
        scheduler: an existing Dask cluster's address, as :func:`.run.synthesize`.
        step: ``step(label, work)`` runs and reports a piece of work (the report's progress).
    """
    plan = QUICK if quick else FULL
    step = step or (lambda label, work: work())
    out = []
    for slice_name in ("orientation", "position"):
        settings = _settings(slice_name, plan["resolution"][slice_name])
        for name, axes in (("palm", ("palm", "object")), ("links", ("proximal", "distal"))):
            sweep = make_sweep(None, {}, [parse_vary(plan[a]) for a in axes])
            target = folder / f"{slice_name}_{name}"
            resume = (target / "synthesis.zarr").exists()

            def work(sweep=sweep, settings=settings, target=target, resume=resume):
                return synthesize(
                    sweep, settings, target, resume=resume, workers=workers, scheduler=scheduler
                )

            run = step(f"synthesis: {slice_name} slice, {name} sweep ({sweep.size})", work)
            dataset = run.store.dataset()
            figures = write_heat_maps(dataset, sweep.names, False, slice_name, target)
            out.append(StudySweep(slice_name, name, dataset, tuple(figures)))
    return out


def _values(dataset, measure: str) -> np.ndarray:
    done = dataset["status"].values == DONE
    return np.where(done, dataset[measure].values.astype(float), np.nan)


def _argmax(values: np.ndarray) -> int | None:
    return None if not np.isfinite(values).any() else int(np.nanargmax(values))


def palm_rows(study: StudySweep, finger_length: float) -> list[dict[str, object]]:
    """Per object diameter: the palm diameter of the largest workspace against D_o + L."""
    palms = study.dataset["palm_diameter"].values
    step = float(palms[1] - palms[0]) if len(palms) > 1 else 0.0
    rows = []
    for j, obj in enumerate(study.dataset["object_diameter"].values):
        predicted = float(obj) + finger_length
        row = {
            "slice": study.slice_name,
            "claim": "palm",
            "object_diameter": float(obj),
            "predicted": predicted,
            "tolerance": step,
        }
        for measure in MEASURES:
            best = _argmax(_values(study.dataset, measure)[:, j])
            row[measure] = None if best is None else float(palms[best])
            row[f"{measure}_at_edge"] = best in (0, len(palms) - 1)
        rows.append(row)
    return rows


def link_rows(study: StudySweep) -> list[dict[str, object]]:
    """Per total finger length: the ratio d / l of the largest workspace against 1 to 1.2.

    Only totals with at least three (l, d) pairs on the grid are compared.
    """
    proximal = study.dataset["proximal_length"].values
    distal = study.dataset["distal_length"].values
    totals = np.round(proximal[:, None] + distal[None, :], 9)
    rows = []
    for total in np.unique(totals):
        cells = np.argwhere(totals == total)
        if len(cells) < 3:
            continue
        ratios = distal[cells[:, 1]] / proximal[cells[:, 0]]
        row = {
            "slice": study.slice_name,
            "claim": "links",
            "total_length": float(total),
            "ratios": [float(r) for r in ratios],
        }
        for measure in MEASURES:
            values = _values(study.dataset, measure)[cells[:, 0], cells[:, 1]]
            best = _argmax(values)
            row[measure] = None if best is None else float(ratios[best])
            row[f"{measure}_at_edge"] = best is not None and ratios[best] in (
                ratios.min(),
                ratios.max(),
            )
        rows.append(row)
    return rows


EDGE = " (at the sweep's edge)"


def _palm_verdict(row: dict, measure: str = "kinematic_count") -> str:
    found = row[measure]
    if found is None:
        return "no reachable geometry"
    if abs(found - row["predicted"]) <= row["tolerance"] + 1e-9:
        return "agrees"
    text = "larger palm" if found > row["predicted"] else "smaller palm"
    return text + (EDGE if row[f"{measure}_at_edge"] else "")


def _ratio_verdict(row: dict, measure: str) -> str:
    found, ratios = row[measure], row["ratios"]
    if found is None:
        return "no reachable geometry"
    lo, hi = RATIO_CLAIM
    # the grid's nearest ratios around the claimed band count as inside it
    inside = [r for r in ratios if lo <= r <= hi]
    near = inside or [min(ratios, key=lambda r: min(abs(r - lo), abs(r - hi)))]
    if lo <= found <= hi or found in near:
        return "agrees"
    text = "longer distal" if found > hi else "shorter distal"
    return text + (EDGE if row[f"{measure}_at_edge"] else "")


def _fmt(value: float | None, digits: str = ".3g") -> str:
    return "-" if value is None else format(value, digits)


def section_markdown(rows: list[dict], finger_length: float, quick: bool) -> str:
    """The section's text and tables from its rows."""
    lines = [
        "Claims of the follow-up dimensional synthesis (Borràs and Dollar, IJRR 2015), tested "
        "with `parallelgrasp synthesize` sweeps of the paper's hand (its springs, the paper's "
        "load at the object centre, the model's joint limits). The IJRR criterion is the size "
        "of the workspace a hand reaches; we also give the feasible workspace (reached and "
        "statically feasible with the model's springs) and its share of the kinematic one. "
        "Orientation slice: the paper's (p = (0, 0, 1.15), pitch and roll); position slice: "
        f"one box {POSITION_BOX} for every geometry, so counts compare as volumes."
        + (" Quick run: coarse grids, numbers indicative only." if quick else ""),
        "",
        f"**Palm.** Claim: best palm radius = object radius + half a finger length, i.e. "
        f"D_b = D_o + L with L = l + d = {finger_length:.3g}. 'agrees' means the largest "
        "kinematic workspace lies within one grid step of D_o + L.",
        "",
        "| slice | D_o | D_o + L | best D_b: kinematic | best D_b: feasible | best D_b: share "
        "| verdict (kinematic) | verdict (feasible) |",
        "|---|---:|---:|---:|---:|---:|---|---|",
    ]
    for row in (r for r in rows if r["claim"] == "palm"):
        lines.append(
            f"| {row['slice']} | {row['object_diameter']:.3g} | {row['predicted']:.3g} | "
            f"{_fmt(row['kinematic_count'])} | {_fmt(row['feasible_count'])} | "
            f"{_fmt(row['feasible_percent'])} | {_palm_verdict(row)} | "
            f"{_palm_verdict(row, 'feasible_count')} |"
        )
    lines += [
        "",
        "**Links.** Claim: distal / proximal = 1 to 1.2. Per total finger length L (the grid's "
        "anti-diagonals), the ratio d / l with the largest workspace.",
        "",
        "| slice | L | ratios on the grid | best d/l: kinematic | best d/l: feasible | "
        "best d/l: share | verdict (kinematic) | verdict (feasible) |",
        "|---|---:|---|---:|---:|---:|---|---|",
    ]
    for row in (r for r in rows if r["claim"] == "links"):
        grid = ", ".join(f"{r:.2f}" for r in row["ratios"])
        lines.append(
            f"| {row['slice']} | {row['total_length']:.3g} | {grid} | "
            f"{_fmt(row['kinematic_count'])} | {_fmt(row['feasible_count'])} | "
            f"{_fmt(row['feasible_percent'])} | "
            f"{_ratio_verdict(row, 'kinematic_count')} | {_ratio_verdict(row, 'feasible_count')} |"
        )
    lines += ["", summary_sentences(rows)]
    return "\n".join(lines)


def summary_sentences(rows: list[dict]) -> str:
    """Where we agree and where not, in words, per claim and slice."""
    sentences = []
    for slice_name in ("orientation", "position"):
        palm = [r for r in rows if r["claim"] == "palm" and r["slice"] == slice_name]
        links = [r for r in rows if r["claim"] == "links" and r["slice"] == slice_name]
        for measure in ("kinematic_count", "feasible_count"):
            agree = sum(_palm_verdict(r, measure) == "agrees" for r in palm)
            verdicts = {_palm_verdict(r, measure) for r in palm} - {"agrees"}
            found = [r[measure] - r["object_diameter"] for r in palm if r[measure] is not None]
            offsets = f" (best D_b - D_o: {', '.join(f'{v:.2g}' for v in found)})"
            sentences.append(
                f"{slice_name.capitalize()} slice, palm ({MEASURES[measure]}): {agree} of "
                f"{len(palm)} object sizes agree with D_o + L{offsets}"
                + (f"; otherwise {', '.join(sorted(verdicts))}." if verdicts else ".")
            )
        for measure in ("kinematic_count", "feasible_count"):
            found = [r[measure] for r in links if r[measure] is not None]
            if not found:
                continue
            inside = sum(_ratio_verdict(r, measure) == "agrees" for r in links)
            sentences.append(
                f"{slice_name.capitalize()} slice, links ({MEASURES[measure]}): best d/l from "
                f"{min(found):.2f} to {max(found):.2f} over the finger lengths; {inside} of "
                f"{len(links)} agree (inside 1 to 1.2, or the grid's ratio nearest it)."
            )
    return " ".join(sentences)


def literature_section(
    folder: Path,
    quick: bool = False,
    workers: int | None = None,
    step: Callable[[str, Callable[[], object]], object] | None = None,
) -> dict[str, object]:
    """The report section: ``{"title", "markdown", "rows"}``, figures under ``folder``.

    Args:
        folder: where the sweeps' stores and figures go (the figures are linked relative to
            it: ``<slice>_<sweep>/feasible_*.png``).
        quick: tiny grids.
        workers: LocalCluster workers (0: in this process, no Dask).
        step: the report's ``progress.step(label, work)``.
    """
    study = run_study(folder, quick=quick, workers=workers, step=step)
    declared = dict(make_sweep(None, {}, [parse_vary(QUICK["palm"])]).declared)
    finger_length = float(declared["proximal_length"]) + float(declared["distal_length"])
    rows = []
    for sweep in study:
        rows += palm_rows(sweep, finger_length) if sweep.name == "palm" else link_rows(sweep)
    markdown = section_markdown(rows, finger_length, quick)
    figures = [p.relative_to(folder) for s in study for p in s.figures]
    markdown += "\n\n" + "\n".join(f"![{p.parent.name}]({p.as_posix()})" for p in figures)
    title = "Dimensional synthesis against the literature"
    return {"title": title, "markdown": markdown, "rows": rows}
