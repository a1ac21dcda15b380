"""How actuator efforts become joint torques: the hand's transmissions or a motor a joint.

``a_tau = T e``: ``T`` is the ``(m, a)`` motor-to-joint matrix (a column per actuator, the
URDF ``<mechanicalReduction>`` of each joint it drives), ``e`` the actuator efforts. A cable
over several joints pulls only (``e >= 0``); a motor pushes and pulls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel

ACTUATIONS = ("cable", "full")


def finger_joint_positions(hand: HandModel) -> np.ndarray:
    """``(m,)`` one a joint: its position within its finger, 0 for a finger's first joint."""
    return np.concatenate([np.arange(len(f.joint_names)) for f in hand.fingers])


def joint_fingers(hand: HandModel) -> np.ndarray:
    """``(m,)`` one a joint: the finger it belongs to (an index into the fingers)."""
    return np.concatenate([np.full(len(f.joint_names), k) for k, f in enumerate(hand.fingers)])


@dataclass(frozen=True)
class Actuation:
    """How actuator efforts e become joint torques, ``a_tau = T e``.

    Attributes:
        name: ``"cable"`` (the model's transmissions) or ``"full"`` (one motor a joint).
        coupling: ``(m, a)`` motor-to-joint matrix T, a row per joint, a column per actuator.
        pull_only: ``(a,)`` True for cables (effort >= 0).
        first_reduction: ``(a,)`` reduction of each actuator's first joint (its torque there
            is the reported actuation torque).
        owner: ``(a,)`` finger of each actuator (of its first joint).
        names: actuator names.
    """

    name: str
    coupling: np.ndarray
    pull_only: np.ndarray
    first_reduction: np.ndarray
    owner: np.ndarray
    names: tuple[str, ...]

    @property
    def count(self) -> int:
        """Number of actuators a."""
        return self.coupling.shape[1]

    def torques(self, efforts: np.ndarray) -> np.ndarray:
        """``(..., a)`` the torque each actuator puts on its first joint."""
        return efforts * self.first_reduction

    def describe(self) -> str:
        """In words that fit the hand: cables, a motor a joint, or a direct drive."""
        if self.name == "full":
            return "full actuation (a motor a joint)"
        if self.pull_only.any():
            return "cable actuation"
        return "the model's transmissions (direct drive: no cables)"


def hand_actuation(hand: HandModel, name: str = "cable", ratio: float | None = None) -> Actuation:
    """A hand's actuation: its transmissions (``"cable"``) or a motor a joint (``"full"``).

    Args:
        hand: the hand.
        name: ``"cable"`` or ``"full"``.
        ratio: every cable's transmission ratio (the model's when omitted).
    """
    fingers = joint_fingers(hand)
    if name == "cable":
        return Actuation(
            "cable",
            hand.coupling_matrix(ratio),
            np.array([a.is_cable for a in hand.actuators]),
            np.array([a.reductions[0] for a in hand.actuators]),
            np.array([fingers[a.joint_indices[0]] for a in hand.actuators]),
            tuple(a.name for a in hand.actuators),
        )
    if name == "full":
        m = hand.joint_count
        return Actuation(
            "full",
            np.eye(m),
            np.zeros(m, dtype=bool),
            np.ones(m),
            fingers,
            tuple(f"{joint}_motor" for joint in hand.joint_names),
        )
    raise InvalidInput("actuation", f"expected one of {', '.join(ACTUATIONS)}, got {name!r}")


TorqueLimit = float | tuple[float, ...] | None


def check_torque_limit(torque_limit: object) -> TorqueLimit:
    """Validate a torque limit: one positive finite number, or one an actuator.

    Args:
        torque_limit: a number (every actuator), a sequence of numbers (one an actuator), or
            None for no limit.

    Returns:
        None, a float (a number given), or a tuple of floats (a sequence given).

    Raises:
        InvalidInput: a value that is not positive and finite, or an empty sequence.
    """
    if torque_limit is None:
        return None
    if isinstance(torque_limit, (str, bytes)) or not np.ndim(torque_limit):
        values = (torque_limit,)
    else:
        values = tuple(np.ravel(np.asarray(torque_limit, dtype=object)))
    if not values:
        raise InvalidInput("torque limit", "need a positive number, got an empty list")
    numbers = []
    for value in values:
        try:
            number = float(value)
        except (TypeError, ValueError):
            number = math.nan
        if not np.isfinite(number) or number <= 0:
            raise InvalidInput("torque limit", f"need a positive number, got {value}")
        numbers.append(number)
    return numbers[0] if np.ndim(torque_limit) == 0 else tuple(numbers)


def actuator_limits(torque_limit: TorqueLimit, count: int) -> np.ndarray | None:
    """``(a,)`` the limits of ``count`` actuators, one an actuator; None for no limit.

    Raises:
        InvalidInput: a per-actuator limit of another length.
    """
    limit = check_torque_limit(torque_limit)
    if limit is None:
        return None
    if isinstance(limit, tuple):
        if len(limit) != count:
            raise InvalidInput(
                "torque limit",
                f"expected one number or {count} (one an actuator), got {len(limit)}",
            )
        return np.array(limit)
    return np.full(count, limit)


def collapsed_limit(limits: np.ndarray | None) -> TorqueLimit:
    """Per-actuator limits ``(a,)`` as one number when they are equal, else a tuple."""
    if limits is None:
        return None
    values = tuple(float(v) for v in limits)
    return values[0] if len(set(values)) == 1 else values


def uniform_torque_limit(torque_limit: TorqueLimit, where: str) -> float | None:
    """The one limit of every actuator, for code that takes one (``where`` names it).

    Raises:
        InvalidInput: limits that differ per actuator.
    """
    limit = check_torque_limit(torque_limit)
    if isinstance(limit, tuple):
        raise InvalidInput(
            "torque limit", f"{where} takes one limit for every actuator, got {len(limit)}"
        )
    return limit


def limit_text(torque_limit: TorqueLimit) -> str:
    """``"0.36"``, or ``"2.45, 1.4, ..."`` one an actuator; ``"none"`` for no limit."""
    if torque_limit is None:
        return "none"
    if isinstance(torque_limit, tuple):
        return "(" + ", ".join(f"{v:g}" for v in torque_limit) + ") per actuator"
    return f"{torque_limit:g}"
