"""The design grid of Sec. III.B: the cable springs and the cable ratio r of a model.

The parameters are those of the model's design space (:mod:`.space`): for the paper's hand
``K2, K3, delta2, delta3, r``. Every parameter takes ``steps`` values evenly spaced over
``[lo, hi]``, ends included; the grid is their Cartesian product. Array axes follow the
grid's ``names``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput, InvalidParameter, UnknownParameter
from .space import DesignSpace

# The paper's grid (Sec. III.B), by the role a parameter plays: 13 stiffnesses in [0, 3],
# 7 rest angles in [0, pi/2], 30 ratios in [0.1, 3].
DEFAULT_STEPS = {"stiffness": 13, "rest": 7, "ratio": 30}
DEFAULT_RANGES = {
    "stiffness": (0.0, 3.0),
    "rest": (0.0, 0.5 * math.pi),
    "ratio": (0.1, 3.0),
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
        values: parameter name -> ``(steps,)`` values, for every name of the space.
        space: the model's design space the names come from.
    """

    values: dict[str, np.ndarray]
    space: DesignSpace

    @property
    def names(self) -> tuple[str, ...]:
        """The parameters in axis order: stiffnesses, rest angles, ratio."""
        return self.space.names

    @property
    def shape(self) -> tuple[int, ...]:
        """Steps per parameter, in :attr:`names` order."""
        return tuple(len(self.values[name]) for name in self.names)

    @property
    def parameter_sets(self) -> int:
        """Number of parameter sets, the product of the steps."""
        return int(np.prod(self.shape))

    def point(self, index: tuple[int, ...]) -> dict[str, float]:
        """The parameter set at a grid index (one integer per parameter)."""
        return {
            name: float(self.values[name][i]) for name, i in zip(self.names, index, strict=True)
        }

    def bounds(self) -> dict[str, tuple[float, float]]:
        """``(lo, hi)`` per parameter."""
        return {name: (float(v[0]), float(v[-1])) for name, v in self.values.items()}

    def as_lists(self) -> dict[str, list[float]]:
        """The values as plain lists (for JSON)."""
        return {name: [float(x) for x in self.values[name]] for name in self.names}


def _check_names(mapping: Mapping[str, object], space: DesignSpace) -> None:
    for name in mapping:
        if name not in space.names:
            raise UnknownParameter(name, space.names)


def design_grid(
    steps: Mapping[str, int] | None = None,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    *,
    space: DesignSpace,
) -> DesignGrid:
    """The grid of a design space with the paper's ranges and steps, overridden per parameter.

    Args:
        steps: parameter -> number of values (>= 1); a single value is the range's low end.
        ranges: parameter -> ``(lo, hi)`` with ``lo <= hi`` (``lo == hi`` needs 1 step).
        space: the model's design space (:func:`.space.design_space`).

    Raises:
        UnknownParameter: a name outside the space.
        InvalidParameter: a step count below 1, an inverted or non-finite range.
    """
    steps, ranges = dict(steps or {}), dict(ranges or {})
    _check_names(steps, space)
    _check_names(ranges, space)
    values = {}
    for name in space.names:
        role = space.role(name)
        count = steps.get(name, DEFAULT_STEPS[role])
        if isinstance(count, float) and not count.is_integer():
            raise InvalidParameter(f"steps of {name}", count, "a step count is an integer")
        count = int(count)
        if count < 1:
            raise InvalidParameter(f"steps of {name}", count, "a step count must be >= 1")
        lo, hi = (float(v) for v in ranges.get(name, DEFAULT_RANGES[role]))
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise InvalidParameter(f"range of {name}", f"{lo}:{hi}", "not finite")
        if lo > hi:
            raise InvalidParameter(f"range of {name}", f"{lo:g}:{hi:g}", "inverted (lo > hi)")
        if lo == hi and count > 1:
            raise InvalidParameter(
                f"range of {name}", f"{lo:g}:{hi:g}", f"one value but {count} steps asked"
            )
        values[name] = np.linspace(lo, hi, count) if count > 1 else np.array([lo])
    return DesignGrid(values, space)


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


def parse_steps(text: str, space: DesignSpace) -> dict[str, int]:
    """``"K2=13,r=30"`` -> ``{"K2": 13, "r": 30}``, names from the model's design space.

    Raises:
        UnknownParameter, InvalidInput, InvalidParameter: unknown name, bad syntax, count < 1.
    """
    out = {}
    for name, value in _split_items(text, "--steps"):
        if name not in space.names:
            raise UnknownParameter(name, space.names)
        try:
            count = int(value)
        except ValueError as e:
            raise InvalidInput("--steps", f"{name}: expected an integer, got {value!r}") from e
        if count < 1:
            raise InvalidParameter(f"steps of {name}", count, "a step count must be >= 1")
        out[name] = count
    return out


def parse_ranges(text: str, space: DesignSpace) -> dict[str, tuple[float, float]]:
    """``"K2=0:3,r=0.1:3"`` -> ``{"K2": (0.0, 3.0), "r": (0.1, 3.0)}``, names from the space.

    Raises:
        UnknownParameter, InvalidInput, InvalidParameter: unknown name, bad syntax, lo > hi.
    """
    out = {}
    for name, value in _split_items(text, "--ranges"):
        if name not in space.names:
            raise UnknownParameter(name, space.names)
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
