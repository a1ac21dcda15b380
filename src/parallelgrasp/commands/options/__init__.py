"""Options the commands share (model, pose, design, load, method, slice) and their output.

Every command module registers its own sub-parser with these helpers and turns the parsed
options into the API's values; :mod:`parallelgrasp.cli` only assembles the commands.

- :mod:`.common`: numbers on the command line, JSON and matrix output;
- :mod:`.schema`: the JSON keys of the concepts every command shares;
- :mod:`.model`: the hand and the pose;
- :mod:`.statics`: actuation, contact, torque limits, springs, load, load box, method;
- :mod:`.slices`: the workspace slice;
- :mod:`.stiffness`: the actuator models and the eigenvalues' length scale;
- :mod:`.paths`: no output file is an input or another output.
"""

from .common import (
    MAX_FRICTION,
    MAX_MAGNITUDE,
    ROTATION_TOLERANCE,
    finite_float,
    format_matrix,
    friction_coefficient,
    integer,
    positive_float,
    print_json,
)
from .model import (
    add_model_arguments,
    add_pose_arguments,
    check_parameter_number,
    hand_from_args,
    parse_settings,
    pose_from_args,
    typed_rotation,
)
from .paths import check_outputs, same_file
from .schema import SHARED_KEYS, shared_keys
from .slices import SLICE_OPTIONS, add_slice_arguments, slice_from_args, slice_options_from_args
from .statics import (
    DESIGN_FLAGS,
    SPRING_JOINTS,
    add_contact_arguments,
    add_load_arguments,
    add_objective_argument,
    add_solver_arguments,
    add_statics_arguments,
    check_ratio,
    design_from_args,
    design_overrides_from_args,
    load_box_from_args,
    load_from_args,
    method_from_args,
    model_load,
    statics_options,
    torque_limit_from_args,
)
from .stiffness import (
    actuator_models_from_args,
    add_actuator_model_arguments,
    length_scale_from_args,
)

__all__ = [
    "DESIGN_FLAGS",
    "MAX_FRICTION",
    "MAX_MAGNITUDE",
    "ROTATION_TOLERANCE",
    "SHARED_KEYS",
    "SLICE_OPTIONS",
    "SPRING_JOINTS",
    "actuator_models_from_args",
    "add_actuator_model_arguments",
    "add_contact_arguments",
    "add_load_arguments",
    "add_model_arguments",
    "add_objective_argument",
    "add_pose_arguments",
    "add_slice_arguments",
    "add_solver_arguments",
    "add_statics_arguments",
    "check_outputs",
    "check_parameter_number",
    "check_ratio",
    "design_from_args",
    "design_overrides_from_args",
    "finite_float",
    "format_matrix",
    "friction_coefficient",
    "hand_from_args",
    "length_scale_from_args",
    "integer",
    "load_box_from_args",
    "load_from_args",
    "method_from_args",
    "model_load",
    "parse_settings",
    "pose_from_args",
    "positive_float",
    "print_json",
    "shared_keys",
    "same_file",
    "slice_from_args",
    "slice_options_from_args",
    "statics_options",
    "torque_limit_from_args",
    "typed_rotation",
]
