"""Statics of grasps: loads, designs, transmissions, contact models, the grasp problem, solvers."""

from .contact import (
    CONTACT_MODELS,
    ContactModel,
    PointContact,
    SoftContact,
    check_contact,
    cone_holds,
    cone_holds_compiled,
    contact_frames,
    contact_model,
    friction_margin,
    hand_contact,
    in_cone,
    tangent_frames,
)
from .load import LOAD_POINTS, PAPER_LOAD, Load, LoadBox
from .margin import DisturbanceMargin, disturbance_margin
from .objectives import (
    DEFAULT_OBJECTIVE,
    OBJECTIVES,
    MaxMargin,
    MinForce,
    MinTorque,
    Objective,
    check_objective,
    objective,
)
from .problem import GraspProblem, build_problem
from .result import StaticsResult
from .robust import RobustFeasibility, robust_feasibility
from .singular import SINGULAR_CONDITION
from .solve import SOLVERS, solve_problem, solve_statics
from .springs import Design, hand_design, spring_torques
from .transmission import (
    ACTUATIONS,
    Actuation,
    TorqueLimit,
    actuator_limits,
    check_torque_limit,
    finger_joint_positions,
    hand_actuation,
    joint_fingers,
    limit_text,
    uniform_torque_limit,
)

__all__ = [
    "ACTUATIONS",
    "CONTACT_MODELS",
    "DEFAULT_OBJECTIVE",
    "LOAD_POINTS",
    "OBJECTIVES",
    "PAPER_LOAD",
    "SINGULAR_CONDITION",
    "SOLVERS",
    "Actuation",
    "ContactModel",
    "PointContact",
    "SoftContact",
    "Design",
    "DisturbanceMargin",
    "GraspProblem",
    "Load",
    "LoadBox",
    "MaxMargin",
    "MinForce",
    "MinTorque",
    "Objective",
    "RobustFeasibility",
    "StaticsResult",
    "TorqueLimit",
    "actuator_limits",
    "build_problem",
    "check_contact",
    "check_objective",
    "check_torque_limit",
    "cone_holds",
    "cone_holds_compiled",
    "contact_frames",
    "contact_model",
    "disturbance_margin",
    "finger_joint_positions",
    "friction_margin",
    "hand_actuation",
    "hand_contact",
    "hand_design",
    "in_cone",
    "joint_fingers",
    "limit_text",
    "objective",
    "robust_feasibility",
    "solve_problem",
    "solve_statics",
    "spring_torques",
    "tangent_frames",
    "uniform_torque_limit",
]
