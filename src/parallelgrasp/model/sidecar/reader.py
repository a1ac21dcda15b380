"""Typed access to a sidecar document: a YAML or TOML file parsed, and its values checked.

Every failure names the file, the key and what was expected; the file is parsed by
:mod:`.document`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from ...errors import ModelError


class Reader:
    """Typed access to the parsed document; every failure names the file and the key."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, expected: str, got: object = None) -> ModelError:
        """The error to raise: ``key`` held ``got``, not ``expected``."""
        shown = "" if got is None else f", got {got!r}"
        return ModelError(self.source, f"key {key}: expected {expected}{shown}")

    def table(self, value: object, key: str, known: tuple[str, ...]) -> Mapping[str, object]:
        """``value`` as a table whose keys are all in ``known``."""
        if not isinstance(value, Mapping):
            raise self.fail(key, "a table of keys", value)
        for name in value:
            if name not in known:
                where = f"{key}." if key else ""
                raise ModelError(
                    self.source,
                    f"unknown key {where}{name} (expected one of: {', '.join(known)})",
                )
        return value

    def required(self, table: Mapping[str, object], key: str, where: str) -> object:
        """``table[key]``; ``where`` prefixes the key in the message (``"palm."``)."""
        if key not in table:
            raise ModelError(self.source, f"missing key {where}{key}")
        return table[key]

    def text(self, value: object, key: str) -> str:
        """``value`` as a non-empty string, stripped."""
        if not isinstance(value, str) or not value.strip():
            raise self.fail(key, "a non-empty string", value)
        return value.strip()

    def number(self, value: object, key: str, minimum: float | None = None,
               positive: bool = False, maximum: float | None = None) -> float:  # fmt: skip
        """``value`` as a finite number, at least ``minimum`` (or positive), at most ``maximum``."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, "a number", value)
        number = float(value)
        if not math.isfinite(number):
            raise self.fail(key, "a finite number", value)
        if positive and number <= 0:
            raise self.fail(key, "a positive number", value)
        if minimum is not None and number < minimum:
            raise self.fail(key, f"a number >= {minimum:g}", value)
        if maximum is not None and number > maximum:
            raise self.fail(key, f"a number <= {maximum:g}", value)
        return number

    def numbers(self, value: object, key: str, length: int | None = None) -> tuple[float, ...]:
        """``value`` as a list of finite numbers (of ``length`` when given)."""
        count = "" if length is None else f"{length} "
        if not isinstance(value, (list, tuple)) or (length is not None and len(value) != length):
            raise self.fail(key, f"a list of {count}numbers", value)
        return tuple(self.number(v, f"{key}[{i}]") for i, v in enumerate(value))

    def names(self, value: object, key: str) -> tuple[str, ...]:
        """``value`` as a non-empty list of non-empty strings."""
        if not isinstance(value, (list, tuple)) or not value:
            raise self.fail(key, "a non-empty list of names", value)
        return tuple(self.text(v, f"{key}[{i}]") for i, v in enumerate(value))

    def items(self, value: object, key: str) -> list[object]:
        """``value`` as a non-empty list."""
        if not isinstance(value, (list, tuple)) or not value:
            raise self.fail(key, "a non-empty list", value)
        return list(value)
