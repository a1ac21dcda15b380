"""Play a motor trajectory: the forward problem step by step, then the statics along the way."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInput
from ..kinematics import contact_points
from ..model import HandModel
from .conditions import Conditions, refuse_structure
from .evaluate import NO_SOLUTION, ManipulationPath, assemble_path, limit_reasons
from .forward import solve_loop, start_loop
from .loop import ForwardFailure


def play_actuators(
    hand: HandModel,
    actuator_positions: object,
    near: object | None = None,
    conditions: Conditions | None = None,
) -> ManipulationPath:
    """The object's path under a trajectory of actuator coordinates ``(K, a)``.

    Step 0 is solved from the grasp of ``near`` (the home grasp by default), every further
    step from the one before, so the object stays on one branch. At the first step without a
    forward solution the play stops: that step and the rest have no grasp. The path's
    ``first_failure`` is the first step that has no solution or whose grasp does not hold.

    Args:
        hand: the hand.
        actuator_positions: ``(K, a)`` coordinates ``s = T^T theta`` of the conditions'
            actuation [rad], one row a step.
        near: ``(6,)`` pose near step 0's.
        conditions: actuation, statics settings, IK method.

    Raises:
        InvalidInput: not one column per actuator, or no row.
        UnreachablePose: ``near`` is outside the kinematic workspace.
    """
    refuse_structure(hand, "manipulate --actuator-path")
    conditions = (conditions or Conditions()).for_hand(hand)
    actuation = conditions.actuators(hand)
    targets = np.asarray(actuator_positions, dtype=float)
    if targets.ndim != 2 or targets.shape[1] != actuation.count or not len(targets):
        raise InvalidInput(
            "actuator path",
            f"expected rows of {actuation.count} coordinates ({', '.join(actuation.names)}), "
            f"got shape {targets.shape}",
        )
    if not np.all(np.isfinite(targets)):
        raise InvalidInput("actuator path", "contains NaN or infinite values")
    loop, q = start_loop(hand, actuation, near, conditions)
    hand = loop.hand  # anchored where the fingertips have pads
    count, m = len(targets), hand.joint_count
    positions, rotations = np.full((count, 3), np.nan), np.full((count, 3, 3), np.nan)
    angles = np.full((count, m), np.nan)
    unsolved: dict[int, list[str]] = {}
    extra: dict[int, list[str]] = {}
    for step, row in enumerate(targets):
        try:
            solution = solve_loop(loop, row, q)
        except ForwardFailure as e:
            unsolved[step] = [f"{NO_SOLUTION}: {e.kind}: {e.detail}"]
            for later in range(step + 1, count):
                unsolved[later] = [f"{NO_SOLUTION}: not played past step {step}"]
            break
        q = solution.q
        angles[step], positions[step] = solution.joint_angles, solution.position
        rotations[step] = solution.rotation
        contacts = contact_points(hand, solution.position[None], solution.rotation[None])[0]
        found = limit_reasons(hand, solution.joint_angles, contacts, conditions.joint_limits)
        if found:
            extra[step] = found
    rotations[list(unsolved)] = np.eye(3)  # placeholders: these rows hold no grasp
    path = assemble_path(
        hand, positions, rotations, angles, unsolved, conditions, planner="actuators",
        extra_reasons=extra,
    )  # fmt: skip
    rotations[list(unsolved)] = np.nan
    return path
