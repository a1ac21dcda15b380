"""Hand models: xacro source -> URDF text -> :class:`HandModel` (Pinocchio model plus metadata)."""

from .hand import (
    Actuator,
    Finger,
    HandModel,
    default_model_path,
    generate_urdf,
    load_hand,
    load_urdf,
    load_with_yourdfpy,
    models_dir,
    xacro_parameters,
)

__all__ = [
    "Actuator",
    "Finger",
    "HandModel",
    "default_model_path",
    "generate_urdf",
    "load_hand",
    "load_urdf",
    "load_with_yourdfpy",
    "models_dir",
    "xacro_parameters",
]
