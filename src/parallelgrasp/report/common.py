"""What the report's sections share: the paper's quoted values, grids, texts, rows, progress."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

# Quoted from the paper, Sec. III.A-B (percentages of the kinematic workspace, and gains).
PAPER = {
    "orientation_percent_eq14": 27.67,
    "position_percent_eq14": 21.38,
    "orientation_gain_eq15": 87.20,
    "position_gain_eq16": 47.75,
}
QUICK_RESOLUTION = {"orientation": 61, "position": 25}
# The actuation and soft-finger comparisons solve cone programs (six gammas, two actuations):
# they run on these grids.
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
