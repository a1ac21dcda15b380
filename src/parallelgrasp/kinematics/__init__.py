"""Inverse and forward kinematics of the closed hand-object chain, batched over N.

``poses`` (pose batches, eq. 9) <- ``chains`` (Pinocchio fingertips, Jacobians, reach) <-
``multistart`` (Newton from a seed table) <- ``numeric`` (the Newton IK, warm-started along
a grid); ``poses`` <- ``urs`` (the closed form of eqs. 9-11) <- ``methods``
(``auto | closed_form | pinocchio``); ``ik`` imports ``numeric``, ``urs`` and ``methods``;
``mobility`` (the grasp's DoF from its Jacobians) stands alone.
"""

from .chains import (
    LIMIT_SLACK,
    MODEL_PRECISION,
    FingerRanks,
    finger_ranks,
    fingertip_jacobians,
    joint_reach,
)
from .ik import (
    BELOW_PALM,
    JOINT_LIMIT,
    NO_CONVERGENCE,
    OFF_SURFACE,
    OUT_OF_REACH,
    REACHED,
    STATUS_TEXT,
    IKSolution,
    contact_constraint_residual,
    fingertip_positions,
    forward_kinematics,
    inverse_kinematics,
    kinematic_failures,
    loop_residual,
)
from .methods import METHODS, resolve_method
from .mobility import FingerMobility, Mobility, grasp_mobility
from .poses import (
    as_batch,
    check_rotations,
    contact_points,
    cross,
    euler_angles,
    object_rotations,
    poses_to_transforms,
    rotated_normals,
    rotation_matrices,
    surface_contacts,
    surface_normals,
    transforms_to_poses,
)
from .urs import URSGeometry, has_closed_form, urs_fingertips, urs_geometry

__all__ = [
    "cross",
    "BELOW_PALM",
    "JOINT_LIMIT",
    "LIMIT_SLACK",
    "METHODS",
    "MODEL_PRECISION",
    "NO_CONVERGENCE",
    "OFF_SURFACE",
    "OUT_OF_REACH",
    "REACHED",
    "STATUS_TEXT",
    "FingerMobility",
    "FingerRanks",
    "IKSolution",
    "Mobility",
    "URSGeometry",
    "as_batch",
    "check_rotations",
    "contact_constraint_residual",
    "contact_points",
    "euler_angles",
    "finger_ranks",
    "fingertip_jacobians",
    "fingertip_positions",
    "forward_kinematics",
    "grasp_mobility",
    "has_closed_form",
    "inverse_kinematics",
    "kinematic_failures",
    "joint_reach",
    "loop_residual",
    "object_rotations",
    "poses_to_transforms",
    "resolve_method",
    "rotated_normals",
    "rotation_matrices",
    "surface_contacts",
    "surface_normals",
    "transforms_to_poses",
    "urs_fingertips",
    "urs_geometry",
]
