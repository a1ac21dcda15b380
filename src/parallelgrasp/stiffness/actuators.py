"""Actuator models: what each actuator does when the object moves.

- :class:`ForceSource` holds its effort (a cable at constant tension, a torque-controlled
  motor): the paper's statics, and the default;
- :class:`PositionHeld` holds its coordinate ``s = T^T theta`` (a position-controlled motor, a
  locked cable): it removes directions of motion;
- :class:`SeriesElastic` a spring of stiffness ``k`` in its coordinate: its effort changes by
  ``-k ds``, so the joints see ``T k T^T`` beside their own springs.

On the command line one word for every actuator (``force``, ``position``, ``elastic:K``) or a
comma list, one an actuator in the model's actuator order.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import InvalidInput
from ..statics import Actuation


@dataclass(frozen=True)
class ActuatorModel:
    """What an actuator does when its coordinate moves (a base class)."""

    name: ClassVar[str] = ""

    @property
    def holds_position(self) -> bool:
        """True when the actuator keeps its coordinate (a constraint on the motion)."""
        return False

    @property
    def stiffness(self) -> float:
        """``-d effort / d s`` [effort per coordinate unit] (0 for a force source)."""
        return 0.0

    def describe(self) -> str:
        """The command line's word for it."""
        return self.name

    def effort(self, value: float, coordinate: float) -> float:
        """Its effort for the input ``value`` at its coordinate ``s`` (NaN: a reaction)."""
        raise NotImplementedError


@dataclass(frozen=True)
class ForceSource(ActuatorModel):
    """Holds its effort whatever the motion (the paper's statics); its input is the effort."""

    name: ClassVar[str] = "force"

    def effort(self, value: float, coordinate: float) -> float:  # noqa: D102
        return value


@dataclass(frozen=True)
class PositionHeld(ActuatorModel):
    """Holds its coordinate ``s = T^T theta``; its effort is whatever the grasp needs."""

    name: ClassVar[str] = "position"

    @property
    def holds_position(self) -> bool:  # noqa: D102
        return True

    def effort(self, value: float, coordinate: float) -> float:  # noqa: D102
        return math.nan  # whatever holds the coordinate at its input: a reaction


@dataclass(frozen=True)
class SeriesElastic(ActuatorModel):
    """A spring in the actuator's coordinate, ``e = e0 - k (s - s0)``.

    Attributes:
        spring: k [effort per unit of the coordinate], finite and >= 0.
    """

    name: ClassVar[str] = "elastic"
    spring: float = 0.0

    def __post_init__(self) -> None:
        if not (isinstance(self.spring, (int, float)) and math.isfinite(self.spring)):
            raise InvalidInput("--actuator-model", f"elastic:K needs a finite K, got {self.spring}")
        if self.spring < 0:
            raise InvalidInput("--actuator-model", f"elastic:K needs K >= 0, got {self.spring:g}")

    @property
    def stiffness(self) -> float:  # noqa: D102
        return float(self.spring)

    def describe(self) -> str:  # noqa: D102
        return f"elastic:{self.spring:g}"

    def effort(self, value: float, coordinate: float) -> float:
        """``k (u - s)``: the input is the spring's rest coordinate (the motor side)."""
        return self.spring * (value - coordinate)


def actuator_model(word: str) -> ActuatorModel:
    """The model of one word: ``force``, ``position`` or ``elastic:K``.

    Raises:
        InvalidInput: another word, or a K that is not a finite number >= 0.
    """
    word = word.strip()
    if word == "force":
        return ForceSource()
    if word == "position":
        return PositionHeld()
    if word.startswith("elastic:"):
        text = word.split(":", 1)[1]
        try:
            spring = float(text)
        except ValueError:
            raise InvalidInput(
                "--actuator-model", f"elastic:K needs a number K, got {text!r}"
            ) from None
        return SeriesElastic(spring)
    raise InvalidInput(
        "--actuator-model", f"expected force, position or elastic:K (or a comma list), got {word!r}"
    )


def actuator_models(
    spec: str | ActuatorModel | Sequence[ActuatorModel] | None, actuation: Actuation
) -> tuple[ActuatorModel, ...]:
    """One model an actuator, in ``actuation``'s order.

    Args:
        spec: a word for every actuator, a comma list (one an actuator), one model, a
            sequence of models, or None (every actuator a force source).
        actuation: the actuators.

    Raises:
        InvalidInput: an unknown word or a list of the wrong length.
    """
    count = actuation.count
    if spec is None:
        return (ForceSource(),) * count
    if isinstance(spec, ActuatorModel):
        return (spec,) * count
    if isinstance(spec, str):
        words = [w for w in spec.split(",")]
        models = [actuator_model(w) for w in words]
    else:
        models = list(spec)
        if not all(isinstance(m, ActuatorModel) for m in models):
            raise InvalidInput("actuator model", f"expected ActuatorModel objects, got {spec!r}")
    if len(models) == 1:
        return tuple(models) * count
    if len(models) != count:
        names = ", ".join(actuation.names)
        raise InvalidInput(
            "--actuator-model",
            f"expected one model or {count} (one an actuator: {names}), got {len(models)}",
        )
    return tuple(models)


def held_columns(models: Sequence[ActuatorModel]) -> np.ndarray:
    """``(a,)`` the actuators that hold their coordinate."""
    return np.array([m.holds_position for m in models], dtype=bool)


def actuator_springs(models: Sequence[ActuatorModel]) -> np.ndarray:
    """``(a,)`` each actuator's stiffness in its coordinate (0 for force sources)."""
    return np.array([m.stiffness for m in models], dtype=float)


def describe_models(models: Sequence[ActuatorModel]) -> list[str]:
    """One word an actuator (the JSON's ``actuator_model``)."""
    return [m.describe() for m in models]
