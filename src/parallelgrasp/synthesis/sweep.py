"""A sweep of hand geometries: every combination of a few varied xacro parameters.

``--vary palm_diameter=1.6:3.2:5`` gives five palm diameters, ends included; several ``--vary``
give their Cartesian product, the first parameter the slowest. A geometry is the model's xacro
arguments (the fixed ``--set`` ones and one value of each varied parameter).
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidInput, ParallelGraspError
from ..files import parse_float
from ..model.xacro_source import (
    default_model_path,
    parameter_text,
    validate_parameters,
    xacro_parameters,
)

MAX_GEOMETRIES = 1_000_000  # a typo in N should fail at once, not after a day


@dataclass(frozen=True)
class Varied:
    """One varied parameter: its xacro name and its values (ends included)."""

    name: str
    values: tuple[float, ...]


def parse_vary(text: str) -> Varied:
    """``"palm_diameter=1.6:3.2:5"`` -> five values from 1.6 to 3.2.

    Raises:
        InvalidInput: not ``NAME=LO:HI:N``, N not an integer >= 1 or above
            :data:`MAX_GEOMETRIES` (checked before the values are made), LO or HI not a finite
            decimal number, LO > HI, or values that are not distinct (N > 1 with LO = HI, or
            steps below the numbers' resolution).
    """
    name, sep, spec = text.partition("=")
    parts = spec.split(":")
    if not sep or not name.strip() or len(parts) != 3:
        raise InvalidInput("--vary", f"expected NAME=LO:HI:N, got {text!r}")
    try:
        lo, hi = parse_float(parts[0].strip()), parse_float(parts[1].strip())
        if not parts[2].strip().isascii() or not parts[2].strip().lstrip("+-").isdigit():
            raise ValueError(parts[2])
        count = int(parts[2])
    except ValueError as e:
        raise InvalidInput("--vary", f"expected numbers LO:HI and an integer N in {text!r}") from e
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InvalidInput("--vary", f"LO and HI must be finite in {text!r}")
    if count < 1 or lo > hi or (count == 1 and lo != hi):
        raise InvalidInput(
            "--vary", f"need LO <= HI and N >= 1 (N = 1 only with LO = HI) in {text!r}"
        )
    if count > MAX_GEOMETRIES:
        raise InvalidInput("--vary", f"N = {count:,} in {text!r}; at most {MAX_GEOMETRIES:,}")
    values = np.linspace(lo, hi, count)
    if count > 1 and not np.all(np.diff(values) > 0):
        raise InvalidInput(
            "--vary", f"{count} values from {lo:g} to {hi:g} are not distinct in {text!r}: "
            "the same geometry would be computed again (use N = 1 for one value)"
        )  # fmt: skip
    return Varied(name.strip(), tuple(float(v) for v in values))


def value_text(value: float) -> str:
    """A varied value as xacro text: integral values as integers (``finger_count=4``)."""
    return parameter_text(int(value) if float(value).is_integer() else float(value))


@dataclass(frozen=True)
class Sweep:
    """The geometries of a sweep.

    Attributes:
        model: the xacro file.
        fixed: the xacro arguments every geometry shares (``--set``), name -> text.
        varied: the varied parameters, in grid-axis order.
        declared: every parameter the model declares, with its default text.
    """

    model: str
    fixed: tuple[tuple[str, str], ...]
    varied: tuple[Varied, ...]
    declared: tuple[tuple[str, str], ...]

    @property
    def names(self) -> tuple[str, ...]:
        """The varied parameters' names (the dataset's dimensions)."""
        return tuple(v.name for v in self.varied)

    @property
    def shape(self) -> tuple[int, ...]:
        """Values per varied parameter."""
        return tuple(len(v.values) for v in self.varied)

    @property
    def size(self) -> int:
        """The number of geometries."""
        return math.prod(self.shape)

    def indices(self) -> Iterator[tuple[int, ...]]:
        """Every grid index, in C order (the last parameter the fastest)."""
        return itertools.product(*(range(n) for n in self.shape))

    def values_at(self, index: Sequence[int]) -> dict[str, float]:
        """The varied values of one geometry."""
        return {v.name: v.values[i] for v, i in zip(self.varied, index, strict=True)}

    def parameters_at(self, index: Sequence[int]) -> dict[str, str]:
        """Every xacro argument of one geometry (fixed and varied), as text."""
        varied = {name: value_text(value) for name, value in self.values_at(index).items()}
        return {**dict(self.fixed), **varied}

    def invalid_reason(self, index: Sequence[int]) -> str | None:
        """Why the xacro arguments of a geometry are impossible (None when they are not).

        Only the arguments' own checks (types, positive lengths, object narrower than the
        palm, ...); a model that fails later, while being built, fails in its evaluation.
        """
        try:
            validate_parameters(self.parameters_at(index), dict(self.declared))
        except ParallelGraspError as e:
            return str(e)
        return None


def make_sweep(
    model: str | os.PathLike[str] | None,
    fixed: Mapping[str, str],
    varied: Sequence[Varied],
) -> Sweep:
    """A checked sweep over a xacro model.

    Args:
        model: a ``*.xacro`` file; the paper's hand when None.
        fixed: the xacro arguments every geometry shares.
        varied: at least one varied parameter, each named once and not also fixed.

    Raises:
        InvalidInput: no varied parameter, a name given twice or also fixed, a model that is
            not xacro, a name the model does not declare, or too many geometries.
    """
    path = Path(model) if model is not None else default_model_path()
    if not varied:
        raise InvalidInput("--vary", "give at least one NAME=LO:HI:N")
    if not path.name.endswith(".xacro"):
        raise InvalidInput("--model", f"varying parameters needs a xacro model, got {str(path)!r}")
    if not path.is_file():
        raise InvalidInput("--model", f"file not found: {path}")
    declared = tuple((p.name, p.default) for p in xacro_parameters(path))
    known = [name for name, _ in declared]
    names = [v.name for v in varied]
    for name in names:
        if names.count(name) > 1:
            raise InvalidInput("--vary", f"{name} is varied twice")
        if name in fixed:
            raise InvalidInput("--vary", f"{name} is also fixed by --set")
        if name not in known:
            raise InvalidInput(
                "--vary", f"{path.name} has no parameter {name!r}; it has {', '.join(known)}"
            )
    sweep = Sweep(str(path.resolve()), tuple(sorted(fixed.items())), tuple(varied), declared)
    if sweep.size > MAX_GEOMETRIES:
        raise InvalidInput(
            "--vary", f"{sweep.size:,} geometries; at most {MAX_GEOMETRIES:,} in one sweep"
        )
    return sweep
