"""Stiffness and stability of grasps: K = -dW/dx, actuator models, free motions, eigenvalues."""

from .actuators import (
    ActuatorModel,
    ForceSource,
    PositionHeld,
    SeriesElastic,
    actuator_model,
    actuator_models,
)
from .matrix import grasp_stiffness, screws_about_centre, skew
from .stability import GraspStability, default_length_scale, grasp_stability

__all__ = [
    "ActuatorModel",
    "ForceSource",
    "GraspStability",
    "PositionHeld",
    "SeriesElastic",
    "actuator_model",
    "actuator_models",
    "default_length_scale",
    "grasp_stability",
    "grasp_stiffness",
    "screws_about_centre",
    "skew",
]
