"""The design space a model offers a search: its cable springs and the cable ratio.

A cable over joints ``a, b`` of every finger (positions within the finger, the model's
transmissions) makes the searched parameters ``K<a>, K<b>, delta<a>, delta<b>`` (1-based
joint numbers) and ``r``, the ratio of the cable's further reduction to its first. The paper's
hand (cables over joints 2 and 3) gives ``K2, K3, delta2, delta3, r``; the other joints keep
the model's springs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from ..statics import finger_joint_positions

RATIO = "r"


@dataclass(frozen=True)
class DesignSpace:
    """The parameters a search varies.

    Attributes:
        spring_joints: position within a finger (0-based) of each joint a cable drives, its
            first joint first.
    """

    spring_joints: tuple[int, ...]

    @property
    def stiffness_names(self) -> tuple[str, ...]:
        """``K<j>`` of every spring joint (1-based)."""
        return tuple(f"K{j + 1}" for j in self.spring_joints)

    @property
    def rest_names(self) -> tuple[str, ...]:
        """``delta<j>`` of every spring joint (1-based)."""
        return tuple(f"delta{j + 1}" for j in self.spring_joints)

    @property
    def names(self) -> tuple[str, ...]:
        """Every parameter: the stiffnesses, the rest angles, then the ratio ``r``."""
        return (*self.stiffness_names, *self.rest_names, RATIO)

    def role(self, name: str) -> str:
        """``"stiffness"``, ``"rest"`` or ``"ratio"``."""
        if name in self.stiffness_names:
            return "stiffness"
        if name in self.rest_names:
            return "rest"
        return "ratio"

    def spring_values(self, parameters: Mapping[str, float]) -> np.ndarray:
        """``(2 J,)`` the springs of one set, joint by joint: ``K_a, delta_a, K_b, delta_b``."""
        pairs = zip(self.stiffness_names, self.rest_names, strict=True)
        return np.array([parameters[name] for pair in pairs for name in pair], dtype=float)


def design_space(hand: HandModel) -> DesignSpace:
    """The design space of a model, read from its cable actuators.

    Raises:
        InvalidInput: the model has no cable (nothing to search), or its cables drive
            different joints in different fingers (one spring set is shared by all fingers).
    """
    cables = [actuator for actuator in hand.actuators if actuator.is_cable]
    if not cables:
        raise InvalidInput(
            "model",
            f"{hand.name!r} has no cable actuator: there are no cable springs or ratio to search",
        )
    position = finger_joint_positions(hand)
    driven = {tuple(int(position[j]) for j in cable.joint_indices) for cable in cables}
    if len(driven) > 1:
        listed = "; ".join(", ".join(str(j + 1) for j in joints) for joints in sorted(driven))
        raise InvalidInput(
            "model",
            f"the cables of {hand.name!r} drive different joints in different fingers "
            f"({listed}): a search shares one spring set between the fingers",
        )
    return DesignSpace(driven.pop())
