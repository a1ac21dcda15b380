"""Dynamics of a grasp: its inertia through the closed loop, and simulations of the loop."""

from .inertia import (
    ChainIndices,
    chain_indices,
    grasp_configuration,
    loop_map,
    object_inertia,
    reflected_inertia,
)
from .signals import growth_rate, measured_frequency
from .simulation import Trajectory, close_loop, displaced_pose, simulate

__all__ = [
    "ChainIndices",
    "Trajectory",
    "chain_indices",
    "close_loop",
    "displaced_pose",
    "grasp_configuration",
    "growth_rate",
    "loop_map",
    "measured_frequency",
    "object_inertia",
    "reflected_inertia",
    "simulate",
]
