"""Hand models: xacro source -> URDF text -> :class:`HandModel` (Pinocchio model plus metadata).

``hand`` (the data types) <- ``extension`` (the URDF's declaration read into plain data) <-
``build`` (checked against the Pinocchio model, assembled) <- ``load`` (files and text).
"""

from ..xacro_model import default_model_path, generate_urdf, models_dir, xacro_parameters
from .hand import Actuator, Finger, HandModel
from .load import load_hand, load_urdf, load_with_yourdfpy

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
