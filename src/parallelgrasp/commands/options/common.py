"""Numbers on the command line and the commands' output (JSON, matrices)."""

from __future__ import annotations

import argparse
import json
import math
import re
from collections.abc import Callable, Sequence

import numpy as np

from ...files import parse_float
from ...jsonio import jsonable
from ...model.extension import MAX_FRICTION, MAX_FRICTION_REASON

# The largest magnitude a number on the command line may have: the statics square and multiply
# values (norms, cone tests, Jacobian products), and float64 overflows past about 1e308, so
# anything beyond 1e100 would end as inf or NaN in the answer; no hand needs it.
MAX_MAGNITUDE = 1e100
# |R^T R - I| accepted for a typed rotation matrix: entries given to 7 significant digits
# (0.7071068) are orthonormal to about 1e-7; the matrix is then projected onto the nearest
# rotation before use.
ROTATION_TOLERANCE = 1e-6

# ---------------------------------------------------------------------------------------------
# numbers


def finite_float(text: str) -> float:
    """An argparse ``type``: a float of magnitude at most :data:`MAX_MAGNITUDE`.

    NaN and infinities pass: the value's own check names them with what the value must be
    (``torque limit: need a positive number``, ``--pose: contains NaN or infinite values``).
    """
    try:
        value = parse_float(text.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {text!r}") from None
    if math.isfinite(value) and abs(value) > MAX_MAGNITUDE:
        raise argparse.ArgumentTypeError(
            f"{text} is too large: magnitudes above {MAX_MAGNITUDE:g} overflow the statics"
        )
    return value


def positive_float(text: str) -> float:
    """An argparse ``type``: a finite number above 0 (and below :data:`MAX_MAGNITUDE`)."""
    value = finite_float(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"need a positive finite number, got {text!r}")
    return value


def friction_coefficient(text: str) -> float:
    """An argparse ``type``: a friction coefficient, at most :data:`MAX_FRICTION`."""
    value = finite_float(text)
    if math.isfinite(value) and value > MAX_FRICTION:
        raise argparse.ArgumentTypeError(
            f"{text} is not a friction coefficient, above {MAX_FRICTION:g}: {MAX_FRICTION_REASON}"
        )
    return value


def integer(minimum: float, maximum: float, why: str = "") -> Callable[[str], int]:
    """An argparse ``type``: a decimal integer in ``[minimum, maximum]``.

    Args:
        minimum: the smallest value accepted.
        maximum: the largest; ``why`` says what it bounds (shown when it is passed).
        why: the reason for the maximum, e.g. ``"the roadmap's samples are held in memory"``.
    """

    def parse(text: str) -> int:
        stripped = text.strip()
        if not re.fullmatch(r"[+-]?[0-9]+", stripped):
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
        value = int(stripped)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"need an integer >= {minimum:,}, got {value:,}")
        if value > maximum:
            reason = f" ({why})" if why else ""
            raise argparse.ArgumentTypeError(f"at most {maximum:,}{reason}, got {value:,}")
        return value

    parse.__name__ = "integer"  # argparse names the type in its own messages
    return parse


def print_json(value: object) -> None:
    """Print one JSON object."""
    print(json.dumps(jsonable(value), indent=2, allow_nan=False))


def format_matrix(matrix: np.ndarray, row_names: Sequence[str], column_names: Sequence[str]) -> str:
    """A fixed-width table, four decimals (values that round to zero print as 0.0000)."""
    width = max(9, *(len(c) for c in column_names)) + 1
    lines = [" " * 4 + "".join(c.rjust(width) for c in column_names)]
    matrix = np.where(np.abs(matrix) < 5e-5, 0.0, matrix)
    for name, row in zip(row_names, matrix, strict=True):
        lines.append(name.ljust(4) + "".join(f"{v:{width}.4f}" for v in row))
    return "\n".join(lines)
