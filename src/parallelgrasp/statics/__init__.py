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
    normal_frames,
    surface_frames,
    tangent_frames,
)
from .load import LOAD_POINTS, PAPER_LOAD, Load, LoadBox
from .margin import DisturbanceMargin, disturbance_margin
from .problem import GraspProblem, build_problem, contact_jacobians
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
    "LOAD_POINTS",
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
    "RobustFeasibility",
    "StaticsResult",
    "TorqueLimit",
    "actuator_limits",
    "build_problem",
    "contact_jacobians",
    "check_contact",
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
    "normal_frames",
    "surface_frames",
    "hand_design",
    "in_cone",
    "joint_fingers",
    "limit_text",
    "robust_feasibility",
    "solve_problem",
    "solve_statics",
    "spring_torques",
    "tangent_frames",
    "uniform_torque_limit",
]
