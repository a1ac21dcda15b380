"""Dynamics of a grasp: its inertia through the closed loop, and simulations of the loop."""

from .chain import SimulatedChain, simulated_chain
from .check import ModeCheck, check_modes, locked_joints
from .forces import grasp_forces
from .inertia import (
    ChainIndices,
    chain_indices,
    grasp_configuration,
    loop_map,
    object_inertia,
    reflected_inertia,
)
from .modes import GraspModes, grasp_modes
from .signals import growth_rate, measured_frequency
from .simulation import Trajectory, close_loop, displaced_pose, simulate

__all__ = [
    "ChainIndices",
    "GraspModes",
    "ModeCheck",
    "SimulatedChain",
    "Trajectory",
    "chain_indices",
    "check_modes",
    "close_loop",
    "displaced_pose",
    "grasp_configuration",
    "grasp_forces",
    "grasp_modes",
    "growth_rate",
    "locked_joints",
    "loop_map",
    "measured_frequency",
    "object_inertia",
    "reflected_inertia",
    "simulate",
    "simulated_chain",
]
