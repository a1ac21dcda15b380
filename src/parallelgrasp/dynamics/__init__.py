"""Dynamics of a grasp: its inertia through the closed loop, (simulations to come)."""

from .inertia import (
    ChainIndices,
    chain_indices,
    grasp_configuration,
    loop_map,
    object_inertia,
    reflected_inertia,
)

__all__ = [
    "ChainIndices",
    "chain_indices",
    "grasp_configuration",
    "loop_map",
    "object_inertia",
    "reflected_inertia",
]
