"""The section's words and tables, from the claims' rows (nothing here computes a number)."""

from __future__ import annotations

from collections import Counter

from .claims import EDGE_TEXT, MEASURES, RATIO_CLAIM, palm_verdict, ratio_verdict
from .study import POSITION_BOX, SLICES

TITLE = "Dimensional synthesis against the literature"


def _fmt(value: float | None, digits: str = ".3g") -> str:
    return "-" if value is None else format(value, digits)


def _introduction(finger_length: float, quick: bool) -> list[str]:
    return [
        "Claims of the follow-up dimensional synthesis (Borràs and Dollar, IJRR 2015), tested "
        "with `parallelgrasp synthesize` sweeps of the paper's hand (its springs, the paper's "
        "load at the object centre, the model's joint limits). The IJRR criterion is the size "
        "of the workspace a hand reaches; we also give the feasible workspace (reached and "
        "statically feasible with the model's springs) and its share of the kinematic one. "
        "Orientation slice: the paper's (p = (0, 0, 1.15), pitch and roll); position slice: "
        f"one box {POSITION_BOX} for every geometry, so counts compare as volumes. A plateau "
        "lists every grid value reaching the largest value (ties are exact counts); the model "
        "refuses a palm no wider than the object, so the smallest palm that holds an object "
        "is the edge of what can be built."
        + (" Quick run: coarse grids, numbers indicative only." if quick else ""),
        "",
        f"**Palm.** Claim: best palm radius = object radius + half a finger length, i.e. "
        f"D_b = D_o + L with L = l + d = {finger_length:.3g}. 'agrees' means D_o + L lies "
        "within one grid step of the best palm (or of its plateau).",
        "",
    ]


def _palm_table(rows: list[dict]) -> list[str]:
    lines = [
        "| slice | D_o | D_o + L | best D_b: kinematic | best D_b: feasible | best D_b: share "
        "| verdict (kinematic) | verdict (feasible) |",
        "|---|---:|---:|---:|---:|---:|---|---|",
    ]
    for row in (r for r in rows if r["claim"] == "palm"):
        lines.append(
            f"| {row['slice']} | {row['object_diameter']:.3g} | {row['predicted']:.3g} | "
            f"{_fmt(row['kinematic_count_best_at'])} | {_fmt(row['feasible_count_best_at'])} | "
            f"{_fmt(row['feasible_percent_best_at'])} | {palm_verdict(row)} | "
            f"{palm_verdict(row, 'feasible_count')} |"
        )
    return lines


def _link_table(rows: list[dict]) -> list[str]:
    lines = [
        "",
        f"**Links.** Claim: distal / proximal = {RATIO_CLAIM[0]:g} to {RATIO_CLAIM[1]:g}. Per "
        "total finger length L (the grid's anti-diagonals), the ratio d / l with the largest "
        "workspace.",
        "",
        "| slice | L | ratios on the grid | best d/l: kinematic | best d/l: feasible | "
        "best d/l: share | verdict (kinematic) | verdict (feasible) |",
        "|---|---:|---|---:|---:|---:|---|---|",
    ]
    for row in (r for r in rows if r["claim"] == "links"):
        grid = f"{row['ratios'][0]:.2f} to {row['ratios'][-1]:.2f} ({len(row['ratios'])})"
        lines.append(
            f"| {row['slice']} | {row['total_length']:.3g} | {grid} | "
            f"{_fmt(row['kinematic_count_best_at'])} | {_fmt(row['feasible_count_best_at'])} | "
            f"{_fmt(row['feasible_percent_best_at'])} | "
            f"{ratio_verdict(row, 'kinematic_count')} | {ratio_verdict(row, 'feasible_count')} |"
        )
    return lines


def section_markdown(rows: list[dict], finger_length: float, quick: bool) -> str:
    """The section's text and tables from its rows."""
    lines = _introduction(finger_length, quick) + _palm_table(rows) + _link_table(rows)
    lines += ["", "**Where we agree and where not.** " + summary_sentences(rows)]
    return "\n".join(lines)


def _agreeing(verdicts: list[str]) -> int:
    return sum(v.startswith("agrees") for v in verdicts)


def _tally(verdicts: list[str]) -> str:
    """``agrees x2, smaller palm x1; 2 on a plateau, 1 at an edge`` (qualifiers counted apart)."""
    heads = Counter(v.split(" (")[0] for v in verdicts)
    text = ", ".join(f"{head} x{n}" for head, n in sorted(heads.items()))
    plateaus = sum("plateau" in v or "every geometry" in v for v in verdicts)
    whole = sum("whole slice" in v for v in verdicts)
    edges = sum(any(edge in v for edge in EDGE_TEXT.values()) for v in verdicts)
    notes = [
        f"{plateaus} with tied geometries" + (f" ({whole} reaching the whole slice)" * bool(whole))
    ]
    notes.append(f"{edges} at an edge of the sweep or of what can be built")
    return text + "; " + ", ".join(notes)


def summary_sentences(rows: list[dict]) -> str:
    """Per slice, claim and measure: how many rows agree, and the verdicts of the others."""
    sentences = []
    for slice_name in SLICES:
        palm = [r for r in rows if r["claim"] == "palm" and r["slice"] == slice_name]
        links = [r for r in rows if r["claim"] == "links" and r["slice"] == slice_name]
        for measure in ("kinematic_count", "feasible_count"):
            verdicts = [palm_verdict(r, measure) for r in palm]
            best = f"{measure}_best_at"
            offsets = [r[best] - r["object_diameter"] for r in palm if r[best] is not None]
            sentences.append(
                f"{slice_name.capitalize()} slice, palm ({MEASURES[measure]}): "
                f"{_agreeing(verdicts)} of {len(palm)} object sizes agree with D_o + L "
                f"(best D_b - D_o: {', '.join(f'{v:.2g}' for v in offsets) or '-'}; "
                f"verdicts: {_tally(verdicts)})."
            )
        for measure in ("kinematic_count", "feasible_count"):
            chosen = [r for r in links if r[f"{measure}_best_at"] is not None]
            found = [r[f"{measure}_best_at"] for r in chosen if not r[f"{measure}_all_tie"]]
            verdicts = [ratio_verdict(r, measure) for r in links]
            spread = f"from {min(found):.2f} to {max(found):.2f}" if found else "nowhere"
            sentences.append(
                f"{slice_name.capitalize()} slice, links ({MEASURES[measure]}): a best d/l "
                f"{spread} over the finger lengths where one is chosen; "
                f"{_agreeing(verdicts)} of {len(links)} agree (verdicts: {_tally(verdicts)})."
            )
    return " ".join(sentences)
