"""Dexterous manipulation: the forward problem, paths of the object, motor trajectories.

``conditions`` (settings, actuator coordinates s = T^T theta, the pose metric) <- ``loop``
(the closed chain's equations in Pinocchio, Newton) and ``evaluate`` (statics along poses) <-
``forward`` <- ``playback``; ``evaluate`` <- ``search`` (graph search, shortcutting) <-
``planner``; ``trajectory`` reads and writes the CSV files.
"""

from .conditions import (
    HOME_POSE,
    Conditions,
    actuator_coordinates,
    contact_radius,
    interpolate_poses,
    pose_distance,
)
from .evaluate import ManipulationPath, evaluate_path, feasible_poses, grasp_statics
from .forward import ForwardResult, LoopSolution, forward, solve_loop
from .loop import ClosedLoop, ForwardFailure
from .planner import PLANNERS, map_graph, plan_on_map, plan_path, straight_path
from .playback import play_actuators
from .search import shortcut
from .trajectory import read_actuator_csv, write_path_csv

__all__ = [
    "HOME_POSE",
    "PLANNERS",
    "ClosedLoop",
    "Conditions",
    "ForwardFailure",
    "ForwardResult",
    "LoopSolution",
    "ManipulationPath",
    "actuator_coordinates",
    "contact_radius",
    "evaluate_path",
    "feasible_poses",
    "forward",
    "grasp_statics",
    "interpolate_poses",
    "map_graph",
    "plan_on_map",
    "plan_path",
    "play_actuators",
    "pose_distance",
    "read_actuator_csv",
    "shortcut",
    "solve_loop",
    "straight_path",
    "write_path_csv",
]
