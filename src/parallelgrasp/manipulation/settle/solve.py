"""Where the object settles for given motor inputs: the quasi-static equilibrium of the loop.

Each actuator gets its input as its model says (:mod:`parallelgrasp.stiffness.actuators`): a
force source its effort, a series-elastic actuator the rest coordinate of its spring, a
position-held actuator its coordinate ``s = T^T theta`` (its effort is then an unknown). The
equilibrium is solved on one of two paths over the same closed loop: the fast one
(:mod:`.fast`, Newton on the object pose, for hands whose fingers follow the contacts
uniquely) or the general one (:mod:`.general`, the KKT system on the loop's own coordinates:
position couplings, fingers of any joint count).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...errors import InvalidInput
from ...kinematics import inverse_kinematics, resolve_method, transforms_to_poses
from ...kinematics.pads import anchored_hand
from ...model import HandModel
from ...statics import Actuation, Design, Load
from ...stiffness import ActuatorModel, ForceSource
from ..conditions import refuse_structure
from .fast import settle_fast
from .general import LoopEquilibrium, NoEquilibrium, solve_equilibrium
from .result import Settled

MAX_ITERATIONS = 40
MAX_STAGES = 32  # continuation stages at most before "no equilibrium"


def uses_fast_path(hand: HandModel) -> bool:
    """The fingers follow the contacts uniquely: three joints a finger, no position couplings.

    And no fingertip pads: a pad's contact is anchored on its fingertip at the start
    (:func:`parallelgrasp.kinematics.pads.anchored_hand`), which the general path's loop holds.
    """
    return (
        not hand.couplings
        and not np.any(hand.pads)
        and all(len(f.joint_names) == 3 for f in hand.fingers)
    )


def check_settle_hand(hand: HandModel, count: int, inputs: np.ndarray) -> None:
    """Refuse, in one line, a hand or inputs the settling does not handle.

    Args:
        hand: the hand.
        count: its actuators.
        inputs: ``(a,)`` one an actuator: its input (effort, rest or held coordinate).

    Raises:
        InvalidInput: a structure (couplings that leave the grasp no mobility), or inputs of
            the wrong count or not finite.
    """
    refuse_structure(hand, "settle")
    if inputs.shape != (count,):
        raise InvalidInput("inputs", f"expected {count} numbers (one an actuator), got "
                           f"{inputs.size}")  # fmt: skip
    if not np.isfinite(inputs).all():
        raise InvalidInput("inputs", "contains NaN or infinite values")


def settle(
    hand: HandModel,
    inputs: object,
    models: Sequence[ActuatorModel],
    start: tuple[np.ndarray, np.ndarray] | Settled,
    design: Design,
    load: Load,
    actuation: Actuation,
    method: str = "auto",
    joint_limits: bool = True,
) -> Settled:
    """The equilibrium of the loop for the actuators' inputs, continued from the start.

    Newton from the start (:func:`settle_once`); where it finds no equilibrium, the held and
    series-elastic inputs are moved from the start's own coordinates to the targets in 2, 4,
    ..., :data:`MAX_STAGES` stages, each settled from the last.

    Args: as :func:`settle_once`.

    Raises:
        InvalidInput: see :func:`check_settle_hand`.
        NoEquilibrium: none found, in any number of stages.
    """
    args = (design, load, actuation, method, joint_limits)
    try:
        return settle_once(hand, inputs, models, start, *args)
    except NoEquilibrium as first:
        failure = first
    inputs = np.asarray(inputs, dtype=float)
    origin = _start_inputs(hand, inputs, models, start, actuation, method, joint_limits)
    stages = 2
    while stages <= MAX_STAGES:
        current = start
        try:
            for k in range(1, stages + 1):
                current = settle_once(hand, origin + k / stages * (inputs - origin), models,
                                      current, *args)  # fmt: skip
            return current
        except NoEquilibrium as e:
            failure = e
        stages *= 2
    raise NoEquilibrium(f"{failure} (also continued in up to {MAX_STAGES} stages)")


def _start_angles(hand, start, method, joint_limits) -> np.ndarray:
    """``(m,)`` the joint angles of a start pose's grasp (the IK in its assembly mode)."""
    position, rotation = (np.asarray(v, dtype=float) for v in start)
    ik = inverse_kinematics(
        hand, position[None], rotation[None], resolve_method(hand, method),
        joint_limits=joint_limits,
    )  # fmt: skip
    if not ik.reachable[0]:
        raise NoEquilibrium("settle: the start pose is outside the kinematic workspace")
    return ik.joint_angles[0]


def _start_inputs(hand, inputs, models, start, actuation, method, joint_limits):
    """The inputs the start holds: its coordinates for held and elastic actuators."""
    if isinstance(start, Settled):
        coordinates = start.coordinates
    else:
        coordinates = actuation.coupling.T @ _start_angles(hand, start, method, joint_limits)
    moved = np.array([not isinstance(m, ForceSource) for m in models])
    return np.where(moved, coordinates, inputs)


def settle_once(
    hand: HandModel,
    inputs: object,
    models: Sequence[ActuatorModel],
    start: tuple[np.ndarray, np.ndarray] | Settled,
    design: Design,
    load: Load,
    actuation: Actuation,
    method: str = "auto",
    joint_limits: bool = True,
    max_iterations: int = MAX_ITERATIONS,
) -> Settled:
    """The equilibrium of the loop for the actuators' inputs, from a start pose.

    Args:
        hand: the hand (any but a structure, :func:`check_settle_hand`).
        inputs: ``(a,)`` each actuator's input as its model says (an effort, a spring's rest
            coordinate, a held coordinate [rad]).
        models: one actuator model an actuator.
        start: ``(position (3,), rotation (3, 3))`` (palm frame) where Newton starts, or a
            neighbour's answer (its loop and held efforts continue a sweep).
        design: springs and ratio (``actuation`` built with it).
        load: the external load.
        actuation: the actuators (T).
        method: ``"auto"``, ``"closed_form"`` or ``"pinocchio"`` (the IK closing the start's
            loop; the fast path's loop too).
        joint_limits: the loop must stay within the joint limits.
        max_iterations: Newton steps at most.

    Raises:
        InvalidInput: see :func:`check_settle_hand`.
        NoEquilibrium: Newton found none from the start.
    """
    inputs = np.asarray(inputs, dtype=float)
    check_settle_hand(hand, actuation.count, inputs)
    if uses_fast_path(hand):
        return settle_fast(
            hand, inputs, models, start, design, load, actuation, resolve_method(hand, method),
            joint_limits, max_iterations,
        )  # fmt: skip
    return settle_loop(
        hand, inputs, models, start, design, load, actuation, method, joint_limits,
        max_iterations,
    )  # fmt: skip


def settle_loop(
    hand: HandModel,
    inputs: np.ndarray,
    models: Sequence[ActuatorModel],
    start: tuple[np.ndarray, np.ndarray] | Settled,
    design: Design,
    load: Load,
    actuation: Actuation,
    method: str = "auto",
    joint_limits: bool = True,
    max_iterations: int = MAX_ITERATIONS,
) -> Settled:
    """The general path of :func:`settle_once`: the KKT system on the loop's coordinates.

    Args: as :func:`settle_once` (inputs checked).

    Every hand takes it (the tests hold the fast path to it); a start pose is closed by the
    IK (a coupled hand's own), a neighbour's answer on this path continues with its
    multipliers.

    Raises:
        NoEquilibrium: Newton found none from the start.
    """
    point = None
    if isinstance(start, Settled) and start.path == "loop":
        hand = start._equations.hand  # the pads anchored where the sweep began
        equations = LoopEquilibrium(hand, actuation, design, load, models, inputs)
        if np.array_equal(start._equations.held, equations.held):
            point = start._point
        q = equations.loop.configuration(start.joint_angles, start.position, start.rotation)
    else:
        if isinstance(start, Settled):
            angles, position, rotation = start.joint_angles, start.position, start.rotation
        else:
            angles = _start_angles(hand, start, method, joint_limits)
            position, rotation = (np.asarray(v, dtype=float) for v in start)
        hand = anchored_hand(hand, angles, position, rotation)
        equations = LoopEquilibrium(hand, actuation, design, load, models, inputs)
        q = equations.loop.configuration(angles, position, rotation)
    point, residual, iterations = solve_equilibrium(
        equations, q, equations.length_scale, joint_limits, max_iterations, point
    )
    angles, position, rotation = equations.loop.split(point.q)
    count = equations.loop.unknown_count
    return Settled(
        position,
        rotation,
        transforms_to_poses(position[None], rotation[None])[0],
        angles,
        equations.efforts(point.q, point.held_efforts),
        actuation.coupling.T @ angles,
        float(np.abs(residual[:count]).max()),
        float(np.abs(residual[count + equations.loop_rows :]).max(initial=0.0)),
        iterations,
        "loop",
        equations,
        point,
    )
