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

    @property
    def has_potential(self) -> bool:
        """A constant force at the object centre derives from a potential; a couple does not.

        Nor does the palm-moment reading (its moment about the centre, ``M - p x F``, moves
        with the object): then a grasp's stiffness has an antisymmetric part.
        """
        return self.point == "object" and not np.any(self.wrench[3:])

    def about_centre(self, positions: np.ndarray) -> np.ndarray:
        """``(N, 6)`` wrench with moments about the object centre, for positions ``(N, 3)``.

        A palm reading's moment is about the palm origin: about the centre at p it is
        ``M - p x F``.
        """
        wrench = np.broadcast_to(self.wrench, (len(positions), 6)).copy()
        if self.point != "object":
            wrench[:, 3:] -= np.cross(positions, wrench[:, :3])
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


@dataclass(frozen=True)
class LoadBox:
    """A box of loads around a nominal load: ``F_ext = nominal + offset``, ``|offset_i| <= h_i``.

    The offsets are in the nominal load's reading (:attr:`Load.point`): with ``"object"`` a
    force offset acts at the object's centre, with ``"palm"`` the moment offsets are about the
    palm origin. The loads a grasp holds form a convex set (the projection of the convex set
    of admissible contact wrenches and efforts), so a grasp holds every load of the box
    exactly when it holds the box's vertices.

    Attributes:
        half_widths: ``(6,)`` h, force then moment, each >= 0.
    """

    half_widths: np.ndarray

    def __post_init__(self) -> None:
        widths = np.asarray(self.half_widths, dtype=float)
        if widths.shape != (6,):
            raise InvalidInput(
                "load box",
                f"expected 6 half-widths HFX HFY HFZ HMX HMY HMZ, got shape {widths.shape}",
            )
        if not np.all(np.isfinite(widths)) or np.any(widths < 0):
            raise InvalidInput("load box", f"half-widths must be finite and >= 0, got {widths}")
        object.__setattr__(self, "half_widths", widths)

    @property
    def axes(self) -> np.ndarray:
        """``(k,)`` the load components with a non-zero half-width."""
        return np.flatnonzero(self.half_widths > 0)

    @property
    def is_zero(self) -> bool:
        """True for the box of the nominal load alone."""
        return not self.axes.size

    @property
    def signs(self) -> np.ndarray:
        """``(V, k)`` the +-1 of each vertex along each box axis, ``V = 2^k``."""
        k = self.axes.size
        corners = (np.arange(2**k)[:, None] >> np.arange(k)[None, :]) & 1
        return 2.0 * corners - 1.0

    def offsets(self) -> np.ndarray:
        """``(V, 6)`` the vertices' offsets from the nominal load, in its reading."""
        out = np.zeros((len(self.signs), 6))
        out[:, self.axes] = self.signs * self.half_widths[self.axes]
        return out

    def vertices(self, load: Load) -> list[Load]:
        """The ``V`` loads at the box's vertices (one, the nominal, for a zero box)."""
        return [Load(load.wrench + offset, load.point) for offset in self.offsets()]

    def describe(self) -> str:
        """One line: the half-widths and the number of vertices."""
        if self.is_zero:
            return "no load box (the nominal load only)"
        values = ", ".join(f"{v:g}" for v in self.half_widths)
        return f"load box +-({values}) around the nominal load, {len(self.signs)} vertices"


def unit_loads(axes: np.ndarray, point: str) -> list[Load]:
    """Unit loads along the given components (``(k,)`` indices 0-5), in one reading."""
    return [Load(np.eye(6)[axis], point) for axis in np.asarray(axes, dtype=int)]
