"""Hand models: xacro source -> URDF text -> :class:`HandModel` (Pinocchio model plus metadata).

``hand`` (the data types) <- ``extension`` (the URDF's declaration read into plain data) <-
``build`` (checked against the Pinocchio model, assembled) <- ``load`` (files and text). A real
hand's own URDF comes with a sidecar file (``sidecar``, plain data) that ``assemble`` turns into
one URDF with palm, object, contacts and fingertips; ``registry`` names the bundled ones and
``packages`` finds example-robot-data's share folder.
"""

from .hand import Actuator, Finger, HandModel
from .load import load_hand, load_urdf, load_with_yourdfpy
from .packages import MissingPackage, robot_data_share
from .registry import BUNDLED
from .sidecar import read_sidecar
from .xacro_source import default_model_path, generate_urdf, models_dir, xacro_parameters

__all__ = [
    "BUNDLED",
    "Actuator",
    "Finger",
    "HandModel",
    "MissingPackage",
    "default_model_path",
    "generate_urdf",
    "load_hand",
    "load_urdf",
    "load_with_yourdfpy",
    "models_dir",
    "read_sidecar",
    "robot_data_share",
    "xacro_parameters",
]
