"""How actuator efforts become joint torques: the hand's transmissions or a motor a joint.

``a_tau = T e``: ``T`` is the ``(m, a)`` motor-to-joint matrix (a column per actuator, the
URDF ``<mechanicalReduction>`` of each joint it drives), ``e`` the actuator efforts. A cable
over several joints pulls only (``e >= 0``); a motor pushes and pulls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel

ACTUATIONS = ("cable", "full")


def finger_joint_positions(hand: HandModel) -> np.ndarray:
    """``(m,)`` position of each joint within its finger, 0 for a finger's first joint."""
    return np.concatenate([np.arange(len(f.joint_names)) for f in hand.fingers])


def joint_fingers(hand: HandModel) -> np.ndarray:
    """``(m,)`` the finger each joint belongs to."""
    return np.concatenate([np.full(len(f.joint_names), k) for k, f in enumerate(hand.fingers)])


@dataclass(frozen=True)
class Actuation:
    """How actuator efforts e become joint torques, ``a_tau = T e``.

    Attributes:
        name: ``"cable"`` (the model's transmissions) or ``"full"`` (one motor a joint).
        coupling: ``(m, a)`` motor-to-joint matrix T.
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


def check_torque_limit(torque_limit: float | None) -> float | None:
    """Validate ``--torque-limit``: positive and finite, or None for no limit."""
    if torque_limit is None:
        return None
    value = float(torque_limit)
    if not np.isfinite(value) or value <= 0:
        raise InvalidInput("torque limit", f"need a positive number, got {torque_limit}")
    return value
