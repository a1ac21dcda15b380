"""Xacro sources: the declared parameters, their validation, and expansion into URDF text.

Every dimension and design parameter of a hand is a ``<xacro:arg>``; values are checked for
type and physical sense before xacro sees them, and expansions are cached by their arguments.
"""

from __future__ import annotations

import ast
import functools
import math
import operator
import os
import threading
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..errors import InvalidParameter, ModelError, UnknownParameter

XACRO_NS = "http://www.ros.org/wiki/xacro"
_XACRO_LOCK = threading.Lock()  # xacro keeps module-global state


def models_dir() -> Path:
    """The folder holding the bundled ``*.urdf.xacro`` models (wheel or source checkout)."""
    packaged = Path(__file__).parents[1] / "models"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[3] / "models"


def default_model_path() -> Path:
    """The paper's hand, ``models/three_urs_hand.urdf.xacro``."""
    return models_dir() / "three_urs_hand.urdf.xacro"


# ---------------------------------------------------------------------------------------------
# xacro parameters


@dataclass(frozen=True)
class XacroParameter:
    """One ``<xacro:arg>`` of a model, with its default text."""

    name: str
    default: str


def xacro_parameters(path: str | os.PathLike[str]) -> tuple[XacroParameter, ...]:
    """The ``<xacro:arg>`` declarations of a top-level xacro file, in file order."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except FileNotFoundError as e:
        raise ModelError(str(path), "file not found") from e
    except ET.ParseError as e:
        raise ModelError(str(path), f"malformed XML: {e}") from e
    return tuple(
        XacroParameter(el.get("name", ""), el.get("default", ""))
        for el in root.iter(f"{{{XACRO_NS}}}arg")
    )


def _number(name: str, value: str) -> float:
    try:
        number = float(value)
    except ValueError as e:
        raise InvalidParameter(name, value, "not a number") from e
    if not math.isfinite(number):
        raise InvalidParameter(name, value, "not finite")
    return number


_ARITHMETIC = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
    ast.USub: operator.neg,
    ast.UAdd: operator.pos,
}


def _default_expression(text: str) -> float | None:
    """The value of a default such as ``${-2*pi}``: numbers, ``pi`` and arithmetic only.

    Returns None for anything else (the value is then left to xacro and not checked here).
    """
    text = text.strip()
    if not (text.startswith("${") and text.endswith("}")):
        return None

    def value(node: ast.AST) -> float:
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _ARITHMETIC:
            return _ARITHMETIC[type(node.op)](value(node.left), value(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _ARITHMETIC:
            return _ARITHMETIC[type(node.op)](value(node.operand))
        raise ValueError(text)

    try:
        return value(ast.parse(text[2:-1], mode="eval").body)
    except (SyntaxError, ValueError, ZeroDivisionError, OverflowError):
        return None


def _check_color(name: str, value: str) -> None:
    parts = value.split()
    if len(parts) != 4:
        raise InvalidParameter(name, value, 'expected four numbers "r g b a" in [0, 1]')
    for part in parts:
        channel = _number(name, part)
        if not 0.0 <= channel <= 1.0:
            raise InvalidParameter(name, value, 'expected four numbers "r g b a" in [0, 1]')


def _check_lengths(name: str, value: str, finger_count: str) -> None:
    """A per-finger list "l_1 ... l_n" of positive lengths, one per finger (or empty)."""
    parts = value.split()
    if not parts:
        return
    count = int(_number("finger_count", finger_count))
    if len(parts) != count:
        raise InvalidParameter(name, value, f"need {count} lengths, one per finger")
    for part in parts:
        if _number(name, part) <= 0:
            raise InvalidParameter(name, value, "a length must be positive")


def _check_cable_motors(value: str) -> None:
    """``cable_motors``: 3 (a cable motor a finger, whatever their count) or 1 (one, joined)."""
    if value.strip() not in ("1", "3"):
        raise InvalidParameter(
            "cable_motors", value, "expected 3 (a cable motor a finger) or 1 (the cables "
            "joined by a differential into one motor)"
        )  # fmt: skip


def validate_parameters(values: Mapping[str, str], declared: Mapping[str, str]) -> None:
    """Check xacro parameter values for type and physical sense.

    Args:
        values: the values the user sets (strings, as xacro takes them).
        declared: every declared parameter with its default text; defaults that are xacro
            expressions (``${...}``) are not checked.

    Raises:
        UnknownParameter: a name the model does not declare.
        InvalidParameter: a non-numeric or impossible value.
    """
    for name in values:
        if name not in declared:
            raise UnknownParameter(name, sorted(declared))
    merged = {**declared, **values}

    def numeric(name: str) -> float | None:
        text = merged.get(name)
        if text is None or "$(" in text:
            return None
        if "${" in text:
            return _default_expression(text)
        return _number(name, text)

    for name, text in values.items():
        if name.endswith("_color"):
            _check_color(name, text)
        elif name.endswith("_lengths"):
            _check_lengths(name, text, merged.get("finger_count", "3"))
        else:
            _number(name, text)

    count = numeric("finger_count")
    if "cable_motors" in values:
        _check_cable_motors(values["cable_motors"])
    if count is not None and (count != int(count) or count < 3):
        raise InvalidParameter("finger_count", merged["finger_count"], "need an integer >= 3")
    if count is not None and count > 12:
        raise InvalidParameter("finger_count", merged["finger_count"], "at most 12 fingers")
    for name in merged:
        value = numeric(name) if not name.endswith(("_color", "_lengths")) else None
        if value is None:
            continue
        if (name.endswith(("_length", "_diameter"))) and value <= 0:
            raise InvalidParameter(name, merged[name], "a length must be positive")
        if name.endswith("_stiffness") and value < 0:
            raise InvalidParameter(name, merged[name], "a stiffness must be >= 0")
        if name in ("transmission_ratio", "friction") and value <= 0:
            raise InvalidParameter(name, merged[name], "must be positive")
    palm, obj = numeric("palm_diameter"), numeric("object_diameter")
    if palm is not None and obj is not None and obj >= palm:
        raise InvalidParameter(
            "object_diameter", merged["object_diameter"], f"wider than the palm ({palm:g})"
        )
    for j in range(1, 10):
        lower, upper = numeric(f"joint{j}_lower"), numeric(f"joint{j}_upper")
        if lower is not None and upper is not None and lower >= upper:
            raise InvalidParameter(f"joint{j}_lower", merged[f"joint{j}_lower"], "not below upper")
        rest = numeric(f"joint{j}_rest_angle")
        if rest is not None and lower is not None and upper is not None:
            if not lower <= rest <= upper:
                raise InvalidParameter(
                    f"joint{j}_rest_angle",
                    merged[f"joint{j}_rest_angle"],
                    f"outside the joint limits [{lower:g}, {upper:g}]",
                )


def generate_urdf(
    path: str | os.PathLike[str] | None = None, params: Mapping[str, object] | None = None
) -> str:
    """Expand a xacro model into URDF text.

    Args:
        path: a ``*.urdf.xacro`` file; the paper's hand when omitted.
        params: xacro args to set, ``{"palm_diameter": 2.4}``; values are converted to text.

    Returns:
        The URDF document as a string.
    """
    path = Path(path) if path is not None else default_model_path()
    path = path.resolve()
    values = {str(k): parameter_text(v) for k, v in (params or {}).items()}
    declared = {p.name: p.default for p in xacro_parameters(path)}
    validate_parameters(values, declared)
    return _expand_cached(str(path), path.stat().st_mtime_ns, tuple(sorted(values.items())))


def parameter_text(value: object) -> str:
    """A xacro arg value as text (floats keep every digit)."""
    if isinstance(value, float):
        return repr(value)
    return str(value)


@functools.lru_cache(maxsize=64)
def _expand_cached(path: str, mtime: int, items: tuple[tuple[str, str], ...]) -> str:
    del mtime  # part of the cache key only: an edited file is expanded again
    import xacro

    with _XACRO_LOCK:
        try:
            document = xacro.process_file(path, mappings=dict(items))
        except xacro.XacroException as e:
            raise ModelError(path, f"xacro: {e}") from e
        except Exception as e:  # expat, file errors and xacro's own bugs surface here
            raise ModelError(path, f"xacro could not expand the file: {e}") from e
    return document.toprettyxml(indent="  ")
