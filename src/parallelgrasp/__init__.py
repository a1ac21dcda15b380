"""parallelgrasp: a hand holding an object in a fingertip grasp, studied as a parallel robot."""

from .errors import (
    InvalidInput,
    InvalidParameter,
    ModelError,
    ParallelGraspError,
    UnknownParameter,
    UnreachablePose,
)
from .kinematics import (
    IKSolution,
    contact_constraint_residual,
    forward_kinematics,
    inverse_kinematics,
    loop_residual,
    rotation_matrices,
)
from .model import HandModel, default_model_path, generate_urdf, load_hand, load_urdf
from .screws import screw_jacobian
from .statics import PAPER_LOAD, Design, Load, StaticsResult, hand_design, solve_statics
from .workspace import (
    WorkspaceResult,
    WorkspaceSlice,
    make_slice,
    map_workspace,
    orientation_slice,
    position_slice,
)

__all__ = [
    "PAPER_LOAD",
    "Design",
    "HandModel",
    "IKSolution",
    "InvalidInput",
    "InvalidParameter",
    "Load",
    "ModelError",
    "ParallelGraspError",
    "StaticsResult",
    "UnknownParameter",
    "UnreachablePose",
    "WorkspaceResult",
    "WorkspaceSlice",
    "contact_constraint_residual",
    "default_model_path",
    "forward_kinematics",
    "generate_urdf",
    "hand_design",
    "inverse_kinematics",
    "load_hand",
    "load_urdf",
    "loop_residual",
    "make_slice",
    "map_workspace",
    "orientation_slice",
    "position_slice",
    "rotation_matrices",
    "screw_jacobian",
    "solve_statics",
]
