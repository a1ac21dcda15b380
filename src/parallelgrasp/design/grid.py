"""The design grid of Sec. III.B: springs (K2, K3, delta2, delta3) and cable ratio r.

Every parameter takes ``steps`` values evenly spaced over ``[lo, hi]``, ends included; the
grid is their Cartesian product. Array axes follow :data:`PARAMETERS`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput, InvalidParameter, UnknownParameter

PARAMETERS = ("K2", "K3", "delta2", "delta3", "r")
DEFAULT_STEPS = {"K2": 13, "K3": 13, "delta2": 7, "delta3": 7, "r": 30}
DEFAULT_RANGES = {
    "K2": (0.0, 3.0),
    "K3": (0.0, 3.0),
    "delta2": (0.0, 0.5 * math.pi),
    "delta3": (0.0, 0.5 * math.pi),
    "r": (0.1, 3.0),
}
# The paper's published parameter sets, eqs. (14)-(16) (inputs, not results).
PAPER_DESIGNS = {
    "eq14": {"K2": 0.5, "K3": 2.0, "delta2": 0.0, "delta3": 0.0, "r": 1.0},
    "eq15": {"K2": 0.45, "K3": 2.38, "delta2": 0.11, "delta3": 0.0, "r": 0.63},
    "eq16": {"K2": 0.02, "K3": 2.56, "delta2": 1.33, "delta3": 0.0, "r": 2.57},
}


@dataclass(frozen=True)
class DesignGrid:
    """The values of each design parameter.

    Attributes:
        values: parameter name -> ``(steps,)`` values, for every name of :data:`PARAMETERS`.
    """

    values: dict[str, np.ndarray]

    @property
    def shape(self) -> tuple[int, ...]:
        """Steps per parameter, in :data:`PARAMETERS` order."""
        return tuple(len(self.values[name]) for name in PARAMETERS)

    @property
    def parameter_sets(self) -> int:
        """Number of parameter sets, the product of the steps."""
        return int(np.prod(self.shape))

    def point(self, index: tuple[int, ...]) -> dict[str, float]:
        """The parameter set at a grid index (one integer per parameter)."""
        return {
            name: float(self.values[name][i]) for name, i in zip(PARAMETERS, index, strict=True)
        }

    def bounds(self) -> dict[str, tuple[float, float]]:
        """``(lo, hi)`` per parameter."""
        return {name: (float(v[0]), float(v[-1])) for name, v in self.values.items()}

    def as_lists(self) -> dict[str, list[float]]:
        """The values as plain lists (for JSON)."""
        return {name: [float(x) for x in self.values[name]] for name in PARAMETERS}


def _check_names(mapping: Mapping[str, object]) -> None:
    for name in mapping:
        if name not in PARAMETERS:
            raise UnknownParameter(name, PARAMETERS)


def design_grid(
    steps: Mapping[str, int] | None = None,
    ranges: Mapping[str, tuple[float, float]] | None = None,
) -> DesignGrid:
    """The grid with the paper's ranges and steps, overridden per parameter.

    Args:
        steps: parameter -> number of values (>= 1); a single value is the range's low end.
        ranges: parameter -> ``(lo, hi)`` with ``lo <= hi`` (``lo == hi`` needs 1 step).

    Raises:
        UnknownParameter: a name outside :data:`PARAMETERS`.
        InvalidParameter: a step count below 1, an inverted or non-finite range.
    """
    steps, ranges = dict(steps or {}), dict(ranges or {})
    _check_names(steps)
    _check_names(ranges)
    values = {}
    for name in PARAMETERS:
        count = steps.get(name, DEFAULT_STEPS[name])
        if isinstance(count, float) and not count.is_integer():
            raise InvalidParameter(f"steps of {name}", count, "a step count is an integer")
        count = int(count)
        if count < 1:
            raise InvalidParameter(f"steps of {name}", count, "a step count must be >= 1")
        lo, hi = (float(v) for v in ranges.get(name, DEFAULT_RANGES[name]))
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise InvalidParameter(f"range of {name}", f"{lo}:{hi}", "not finite")
        if lo > hi:
            raise InvalidParameter(f"range of {name}", f"{lo:g}:{hi:g}", "inverted (lo > hi)")
        if lo == hi and count > 1:
            raise InvalidParameter(
                f"range of {name}", f"{lo:g}:{hi:g}", f"one value but {count} steps asked"
            )
        values[name] = np.linspace(lo, hi, count) if count > 1 else np.array([lo])
    return DesignGrid(values)


def _split_items(text: str, option: str) -> list[tuple[str, str]]:
    items: dict[str, str] = {}
    for item in text.split(","):
        name, sep, value = item.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name or not value:
            raise InvalidInput(option, f"expected NAME=VALUE[,NAME=VALUE...], got {item!r}")
        if name in items:
            raise InvalidInput(option, f"{name} given twice ({items[name]!r} and {value!r})")
        items[name] = value
    return list(items.items())


def parse_steps(text: str) -> dict[str, int]:
    """``"K2=13,r=30"`` -> ``{"K2": 13, "r": 30}``.

    Raises:
        UnknownParameter, InvalidInput, InvalidParameter: unknown name, bad syntax, count < 1.
    """
    out = {}
    for name, value in _split_items(text, "--steps"):
        if name not in PARAMETERS:
            raise UnknownParameter(name, PARAMETERS)
        try:
            count = int(value)
        except ValueError as e:
            raise InvalidInput("--steps", f"{name}: expected an integer, got {value!r}") from e
        if count < 1:
            raise InvalidParameter(f"steps of {name}", count, "a step count must be >= 1")
        out[name] = count
    return out


def parse_ranges(text: str) -> dict[str, tuple[float, float]]:
    """``"K2=0:3,r=0.1:3"`` -> ``{"K2": (0.0, 3.0), "r": (0.1, 3.0)}``.

    Raises:
        UnknownParameter, InvalidInput, InvalidParameter: unknown name, bad syntax, lo > hi.
    """
    out = {}
    for name, value in _split_items(text, "--ranges"):
        if name not in PARAMETERS:
            raise UnknownParameter(name, PARAMETERS)
        lo, sep, hi = value.partition(":")
        try:
            bounds = (float(lo), float(hi))
        except ValueError as e:
            raise InvalidInput("--ranges", f"{name}: expected LO:HI, got {value!r}") from e
        if not sep:
            raise InvalidInput("--ranges", f"{name}: expected LO:HI, got {value!r}")
        if bounds[0] > bounds[1]:
            raise InvalidParameter(f"range of {name}", value, "inverted (lo > hi)")
        out[name] = bounds
    return out
