"""Statics of grasps: loads, designs, transmissions, contact models, the grasp problem, solvers."""

from .contact import CONTACT_MODELS, ContactModel, contact_frames, friction_margin, tangent_frames
from .load import LOAD_POINTS, PAPER_LOAD, Load, LoadBox
from .margin import DisturbanceMargin, disturbance_margin
from .problem import GraspProblem, build_problem
from .result import StaticsResult
from .robust import RobustFeasibility, robust_feasibility
from .solve import SOLVERS, solve_problem, solve_statics
from .springs import Design, hand_design, spring_torques
from .square import SINGULAR_CONDITION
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
    "check_torque_limit",
    "contact_frames",
    "disturbance_margin",
    "finger_joint_positions",
    "friction_margin",
    "hand_actuation",
    "hand_design",
    "joint_fingers",
    "limit_text",
    "robust_feasibility",
    "solve_problem",
    "solve_statics",
    "spring_torques",
    "tangent_frames",
    "uniform_torque_limit",
]
