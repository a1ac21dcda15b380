"""Workspace slices (Sec. III.A): pose grids, the kinematic workspace and the feasible one.

- :mod:`.slices`: the pose grids (the paper's orientation and position slices, their defaults);
- :mod:`.grasps`: the IK over a slice and the screws of its reachable grasps;
- :mod:`.result`: :class:`WorkspaceResult`, the maps and how they were made;
- :mod:`.mapping`: :func:`map_workspace`, the statics of every reachable grasp.
"""

from .grasps import (
    WARM_MINIMUM,
    WARM_STRIDE,
    Grasps,
    deficient_mobility,
    grasp_jacobians,
    grid_neighbours,
    reachable_grasps,
)
from .mapping import map_workspace
from .result import WorkspaceResult
from .slices import (
    DEFAULT_RESOLUTION,
    HALF_PI,
    PAPER_Z,
    SLICES,
    WorkspaceSlice,
    default_position_box,
    home_pose,
    home_rotation,
    make_slice,
    orientation_slice,
    position_slice,
)

__all__ = [
    "DEFAULT_RESOLUTION",
    "HALF_PI",
    "PAPER_Z",
    "SLICES",
    "WARM_MINIMUM",
    "WARM_STRIDE",
    "Grasps",
    "WorkspaceResult",
    "WorkspaceSlice",
    "default_position_box",
    "deficient_mobility",
    "grasp_jacobians",
    "grid_neighbours",
    "home_pose",
    "home_rotation",
    "make_slice",
    "map_workspace",
    "orientation_slice",
    "position_slice",
    "reachable_grasps",
]
