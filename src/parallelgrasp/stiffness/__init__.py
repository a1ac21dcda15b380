"""Stiffness and stability of grasps: K = -dW/dx, actuator models, free motions, eigenvalues."""

from .actuators import (
    ActuatorModel,
    ForceSource,
    PositionHeld,
    SeriesElastic,
    actuator_model,
    actuator_models,
)
from .matrix import (
    LoopState,
    grasp_stiffness,
    joint_stiffness,
    screws_about_centre,
    skew,
    stiffness_matrix,
)
from .stability import (
    GraspStability,
    default_length_scale,
    grasp_stability,
    is_stable,
    restricted_eigen,
)

__all__ = [
    "ActuatorModel",
    "ForceSource",
    "GraspStability",
    "LoopState",
    "PositionHeld",
    "SeriesElastic",
    "actuator_model",
    "actuator_models",
    "default_length_scale",
    "grasp_stability",
    "grasp_stiffness",
    "is_stable",
    "joint_stiffness",
    "restricted_eigen",
    "screws_about_centre",
    "skew",
    "stiffness_matrix",
]
