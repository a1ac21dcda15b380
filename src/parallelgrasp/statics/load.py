"""The external load on the object, and the point its moment is taken about."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput

LOAD_POINTS = ("object", "palm")


@dataclass(frozen=True)
class Load:
    """The external wrench F_ext on the object.

    Attributes:
        wrench: ``(6,)`` force then moment.
        point: ``"object"``: the force acts at the object's centre (as gravity does) and the
            moment is a pure couple; ``"palm"``: the moment is about the palm origin, the
            paper's literal reading of ``F = (0, 0, -1, 0, 0, 0)``.
    """

    wrench: np.ndarray
    point: str = "object"

    def __post_init__(self) -> None:
        wrench = np.asarray(self.wrench, dtype=float)
        if wrench.shape != (6,):
            raise InvalidInput(
                "load", f"expected 6 values FX FY FZ MX MY MZ, got shape {wrench.shape}"
            )
        if not np.all(np.isfinite(wrench)):
            raise InvalidInput("load", "contains NaN or infinite values")
        if self.point not in LOAD_POINTS:
            raise InvalidInput("load point", f"expected 'object' or 'palm', got {self.point!r}")
        object.__setattr__(self, "wrench", wrench)

    def about_palm(self, positions: np.ndarray) -> np.ndarray:
        """``(N, 6)`` wrench with moments about the palm origin, for object positions ``(N, 3)``."""
        wrench = np.broadcast_to(self.wrench, (len(positions), 6)).copy()
        if self.point == "object":
            wrench[:, 3:] += np.cross(positions, wrench[:, :3])
        return wrench

    def describe(self) -> str:
        """One line naming the load and where its moment is taken."""
        values = ", ".join(f"{v:g}" for v in self.wrench)
        where = (
            "force at the object centre"
            if self.point == "object"
            else "moment about the palm origin"
        )
        return f"F_ext = ({values}), {where}"


PAPER_LOAD = Load(np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), "object")
