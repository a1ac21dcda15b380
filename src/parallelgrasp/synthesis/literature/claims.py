"""The claims, read off the study's datasets: one row per object size or finger length.

Each row gives, for each measure (kinematic workspace, feasible workspace, feasible share),
where the largest value lies, every grid value that reaches it (a plateau: ties are exact,
counts are integers), whether it lies at the sweep's edge, and for the kinematic workspace
whether the whole slice is reached (then the slice bounds the workspace, not the hand).
Verdicts are words computed from those fields.
"""

from __future__ import annotations

import numpy as np

from ..store import DONE
from .study import StudySweep

RATIO_CLAIM = (1.0, 1.2)
MEASURES = {
    "kinematic_count": "kinematic workspace",
    "feasible_count": "feasible workspace",
    "feasible_percent": "feasible share",
}
NO_OPTIMUM = "no optimum"
EDGE_TEXT = {
    "buildable": "at the smallest palm the object allows",
    "sweep": "at the sweep's edge",
}


# Grid values come from linspace and sums (1.7999999999999998 for 1.8): 12 significant digits
# keep every grid value a user types (and are far finer than any grid step), and drop the noise.
GRID_DIGITS = 12


def grid_value(value: float) -> float:
    """A grid value for output, rounded to :data:`GRID_DIGITS` significant digits."""
    return float(f"{float(value):.{GRID_DIGITS}g}")


def _values(dataset, measure: str) -> np.ndarray:
    done = dataset["status"].values == DONE
    return np.where(done, dataset[measure].values.astype(float), np.nan)


def best_of(values: np.ndarray, grid: np.ndarray) -> dict[str, object]:
    """Where ``values`` (NaN: no geometry) is largest over ``grid`` (same length, increasing).

    Returns:
        ``best`` (the grid value; the smallest of a plateau), ``ties`` ([first, last] grid
        value of the plateau), ``edge`` (None, ``"buildable"``: at the first valid value
        with invalid ones before it, ``"sweep"``: at an end of the grid), ``index`` and
        ``valid`` ([first, last] grid value with a geometry) and ``all_tie`` (every
        geometry reaches the largest value).
    """
    if not np.isfinite(values).any():
        return {"best": None, "ties": None, "edge": None, "index": None, "valid": None,
                "all_tie": False}  # fmt: skip
    top = np.nanmax(values)
    tied = np.flatnonzero(values == top)
    valid = np.flatnonzero(np.isfinite(values))
    edge = None
    if tied[-1] == len(values) - 1 or tied[0] == 0:
        edge = "sweep"
    elif tied[0] == valid[0]:
        edge = "buildable"
    return {
        "best": grid_value(grid[tied[0]]),
        "ties": [grid_value(grid[tied[0]]), grid_value(grid[tied[-1]])],
        "edge": edge,
        "index": int(tied[0]),
        "valid": [grid_value(grid[valid[0]]), grid_value(grid[valid[-1]])],
        "all_tie": bool(len(valid) > 1 and len(tied) == len(valid)),
    }


def _fill(row: dict, dataset, cells, grid: np.ndarray, samples: np.ndarray) -> dict:
    for measure in MEASURES:
        values = _values(dataset, measure)[cells]
        found = best_of(values, grid)
        # the grid value (palm diameter, ratio) where the measure is largest, and that value
        row[f"{measure}_best_at"] = found["best"]
        row[f"{measure}_largest"] = None if found["best"] is None else float(np.nanmax(values))
        row[f"{measure}_ties"] = found["ties"]
        row[f"{measure}_edge"] = found["edge"]
        row[f"{measure}_all_tie"] = found["all_tie"]
        if measure == "kinematic_count" and found["index"] is not None:
            top = float(np.nanmax(_values(dataset, measure)[cells]))
            row["whole_slice_reached"] = bool(top == samples[cells][found["index"]])
    return row


def palm_rows(study: StudySweep, finger_length: float) -> list[dict[str, object]]:
    """Per object diameter: the palm diameter of the largest workspace against D_o + L."""
    dataset = study.dataset
    palms = dataset["palm_diameter"].values
    samples = dataset["sample_count"].values
    step = float(palms[1] - palms[0]) if len(palms) > 1 else 0.0
    rows = []
    for j, obj in enumerate(dataset["object_diameter"].values):
        row = {
            "slice": study.slice_name,
            "claim": "palm",
            "object_diameter": grid_value(obj),
            "predicted": grid_value(float(obj) + finger_length),
            "tolerance": grid_value(step),
            "palms": [grid_value(p) for p in palms],
        }
        row = _fill(row, dataset, (slice(None), j), palms, samples)
        for measure in MEASURES:  # a palm one step smaller would not hold the object
            if row[f"{measure}_best_at"] == grid_value(palms[0]) and palms[0] - step <= obj:
                row[f"{measure}_edge"] = "buildable"
        rows.append(row)
    return rows


def link_rows(study: StudySweep) -> list[dict[str, object]]:
    """Per total finger length: the ratio d / l of the largest workspace against 1 to 1.2.

    Only totals with at least three (l, d) pairs on the grid are compared; along a total the
    pairs run from the longest distal (largest ratio) to the shortest.
    """
    dataset = study.dataset
    proximal = dataset["proximal_length"].values
    distal = dataset["distal_length"].values
    samples = dataset["sample_count"].values
    totals = np.round(proximal[:, None] + distal[None, :], 9)
    rows = []
    for total in np.unique(totals):
        cells = np.argwhere(totals == total)
        if len(cells) < 3:
            continue
        ratios = distal[cells[:, 1]] / proximal[cells[:, 0]]
        order = np.argsort(ratios)  # increasing ratio, for plateaus and edges
        where = (cells[order, 0], cells[order, 1])
        row = {
            "slice": study.slice_name,
            "claim": "links",
            "total_length": grid_value(total),
            "ratios": [grid_value(r) for r in ratios[order]],
        }
        rows.append(_fill(row, dataset, where, ratios[order], samples))
    return rows


def palm_verdict(row: dict, measure: str = "kinematic_count") -> str:
    """``agrees`` (D_o + L within one step of the best palm or of its plateau) or why not."""
    found, ties = row[f"{measure}_best_at"], row[f"{measure}_ties"]
    if found is None:
        return "no reachable geometry"
    tolerance = row["tolerance"] + 1e-9
    if _every_value_ties(row, measure):
        text = NO_OPTIMUM
    elif ties[0] - tolerance <= row["predicted"] <= ties[1] + tolerance:
        text = "agrees"
    else:
        text = "larger palm" if found > row["predicted"] else "smaller palm"
    return text + _qualifiers(row, measure, "D_b")


def ratio_verdict(row: dict, measure: str) -> str:
    """``agrees`` (the best ratio, or its plateau, meets 1 to 1.2) or why not.

    When no ratio of the grid lies in 1 to 1.2, the grid's ratios nearest the band count.
    """
    found, ties, ratios = row[f"{measure}_best_at"], row[f"{measure}_ties"], row["ratios"]
    if found is None:
        return "no reachable geometry"
    lo, hi = RATIO_CLAIM
    inside = [r for r in ratios if lo <= r <= hi]
    gap = {r: min(abs(r - lo), abs(r - hi)) for r in ratios}
    near = inside or [r for r in ratios if gap[r] <= min(gap.values()) + 1e-9]
    if _every_value_ties(row, measure):
        text = NO_OPTIMUM
    elif any(ties[0] - 1e-9 <= r <= ties[1] + 1e-9 for r in near):
        text = "agrees"
    else:
        text = "longer distal" if found > hi else "shorter distal"
    return text + _qualifiers(row, measure, "d/l")


def _every_value_ties(row: dict, measure: str) -> bool:
    """Every geometry of the row reaches the largest value: the measure does not choose."""
    return bool(row.get(f"{measure}_all_tie"))


def _qualifiers(row: dict, measure: str, symbol: str) -> str:
    notes = []
    ties = row[f"{measure}_ties"]
    whole = bool(measure == "kinematic_count" and row.get("whole_slice_reached"))
    if _every_value_ties(row, measure):
        notes.append("every geometry of the row ties" + (": the whole slice is reached" * whole))
    else:
        if ties[1] > ties[0]:
            reached = ": the whole slice is reached" if whole else ""
            notes.append(f"plateau {symbol} {ties[0]:.3g} to {ties[1]:.3g}{reached}")
        if row[f"{measure}_edge"] is not None:
            notes.append(EDGE_TEXT[row[f"{measure}_edge"]])
    return f" ({'; '.join(notes)})" if notes else ""
