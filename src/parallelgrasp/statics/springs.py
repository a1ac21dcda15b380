"""The hand's design: joint springs, cable ratio and friction (the design space of Sec. III.B).

Spring torques are ``c_tau = -K (theta - delta)``; the model gives the defaults and every
value can be overridden for all fingers at once.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidParameter, UnknownParameter
from ..model import HandModel
from .transmission import finger_joint_positions


@dataclass(frozen=True)
class Design:
    """Spring and transmission parameters; the design space of Sec. III.B.

    Attributes:
        stiffness: ``(m,)`` spring constants K [torque/rad].
        rest_angles: ``(m,)`` spring rest angles delta [rad].
        ratio: cable transmission ratio r = r_3 / r_2.
        friction: Coulomb coefficient mu.
        finger_joint: ``(m,)`` position of each joint in its finger (0 for the first joint);
            joints at the same position share a name (``K2``); ``None``: every joint is named
            by its own index.
    """

    stiffness: np.ndarray
    rest_angles: np.ndarray
    ratio: float
    friction: float
    finger_joint: tuple[int, ...] | None = None

    def describe(self) -> dict[str, float]:
        """Values shared by every finger, ``{"K2": 0.5, ..., "r": 1, "mu": 0.7}``."""
        return {
            **self._per_joint(self.stiffness, "K"),
            **self._per_joint(self.rest_angles, "delta"),
            "r": self.ratio,
            "mu": self.friction,
        }

    def _per_joint(self, values: np.ndarray, prefix: str) -> dict[str, float]:
        position = np.asarray(
            self.finger_joint if self.finger_joint is not None else np.arange(len(values))
        )
        out = {}
        for j in np.unique(position):
            column = values[position == j]
            if column.size and np.all(column == column[0]):
                out[f"{prefix}{j + 1}"] = float(column[0])
        return out


DESIGN_NAME = re.compile(r"^(K|delta)(\d+)$")


def hand_design(hand: HandModel, overrides: Mapping[str, float | None] | None = None) -> Design:
    """The model's design with overrides applied to every finger.

    Args:
        hand: the hand whose model values are the defaults.
        overrides: ``K<j>`` / ``delta<j>`` for joint j of each finger (1-based), ``r`` (or
            ``ratio``) and ``mu``; ``None`` values are ignored.

    Raises:
        UnknownParameter, InvalidParameter: bad names or values.
    """
    stiffness, rest = hand.stiffness.copy(), hand.rest_angles.copy()
    ratio, friction = hand.transmission_ratio, hand.friction
    position = finger_joint_positions(hand)
    s = int(position.max()) + 1
    known = (
        [f"K{j}" for j in range(1, s + 1)] + [f"delta{j}" for j in range(1, s + 1)] + ["r", "mu"]
    )
    for name, value in (overrides or {}).items():
        if value is None:
            continue
        value = float(value)
        if not math.isfinite(value):
            raise InvalidParameter(name, value, "not finite")
        match = DESIGN_NAME.match(name)
        if name in ("r", "ratio"):
            if value <= 0:
                raise InvalidParameter("r", value, "a transmission ratio must be positive")
            ratio = value
        elif name == "mu":
            if value <= 0:
                raise InvalidParameter("mu", value, "a friction coefficient must be positive")
            friction = value
        elif match and 1 <= int(match.group(2)) <= s:
            j = int(match.group(2)) - 1
            if match.group(1) == "K":
                if value < 0:
                    raise InvalidParameter(name, value, "a stiffness must be >= 0")
                stiffness[position == j] = value
            else:
                lower, upper = hand.lower[position == j], hand.upper[position == j]
                if np.any(value < lower) or np.any(value > upper):
                    raise InvalidParameter(
                        name, value, f"outside the joint limits [{lower.max():g}, {upper.min():g}]"
                    )
                rest[position == j] = value
        else:
            raise UnknownParameter(name, known)
    return Design(stiffness, rest, ratio, friction, tuple(int(j) for j in position))


def spring_torques(design: Design, joint_angles: np.ndarray) -> np.ndarray:
    """``(N, m)`` c_tau = -K (theta - delta), the springs' joint torques.

    Args:
        design: the springs.
        joint_angles: ``(N, m)`` finger-major joint angles theta [rad].
    """
    return -design.stiffness * (joint_angles - design.rest_angles)
