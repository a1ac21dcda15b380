"""Options of the stiffness: the actuator models and the length scale of the eigenvalues."""

from __future__ import annotations

import argparse
import math

from ...errors import InvalidInput
from ...statics import Actuation
from ...stiffness import ActuatorModel, actuator_models
from .common import MAX_MAGNITUDE, finite_float


def add_actuator_model_arguments(parser: argparse.ArgumentParser, scale: bool = True) -> None:
    """``--actuator-model`` (and, with ``scale``, ``--length-scale``)."""
    parser.add_argument(
        "--actuator-model",
        default=None,
        metavar="MODEL",
        help="what each actuator does when the object moves: force (holds its effort, the "
        "default), position (holds its coordinate) or elastic:K (a spring of stiffness K in "
        "its coordinate); one word for every actuator or a comma list in the model's "
        "actuator order",
    )
    if scale:
        parser.add_argument(
            "--length-scale",
            type=finite_float,
            default=None,
            metavar="L",
            help="eigenvalues in (dp / L, dphi) [model length]; default: the largest "
            "distance from the object centre to a contact",
        )


def actuator_models_from_args(
    args: argparse.Namespace, actuation: Actuation
) -> tuple[ActuatorModel, ...]:
    """The actuator models of ``--actuator-model`` for these actuators (force by default)."""
    return actuator_models(getattr(args, "actuator_model", None), actuation)


def length_scale_from_args(args: argparse.Namespace) -> float | None:
    """``--length-scale``: None for the default; a positive length otherwise.

    Raises:
        InvalidInput: a length that is not positive, or absurdly large.
    """
    scale = getattr(args, "length_scale", None)
    if scale is None:
        return None
    if not (math.isfinite(scale) and 0 < scale <= MAX_MAGNITUDE):
        raise InvalidInput("--length-scale", f"need a positive length, got {scale:g}")
    return scale
