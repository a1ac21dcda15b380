"""How a result's actuation and design are named in text: a direct drive is not a cable hand."""

from __future__ import annotations

from .result import StaticsResult


def has_cables(result: StaticsResult) -> bool:
    """Some actuator of the result pulls only (a cable)."""
    return bool(result.problem.actuation.pull_only.any())


def actuation_text(result: StaticsResult) -> str:
    """The actuation in words that fit the hand (:meth:`.transmission.Actuation.describe`)."""
    return result.actuation.describe()


def shown_design(values: dict[str, float], result: StaticsResult) -> dict[str, float]:
    """A design's values to print: the cable ratio ``r`` only where the hand has cables."""
    return {k: v for k, v in values.items() if k != "r" or has_cables(result)}
