"""Where the object settles for given motor inputs: the quasi-static equilibrium of the loop.

The closed chain (object, fingers, contacts held as the framework's spherical joints) is
parameterised by the object pose: with three joints a finger and point contacts the fingers
follow the contacts uniquely (the loop closed by the IK in its assembly mode). Each actuator
gets its input as its model says (:mod:`parallelgrasp.stiffness.actuators`): a force source
its effort, a series-elastic actuator the rest coordinate of its spring (effort
``k (u - s)``), a position-held actuator its coordinate ``s = T^T theta`` (its effort is then
an unknown). The equations are the net wrench on the object ``W(x, e_held) = 0`` (6) and the
held coordinates ``s_held(theta(x)) = u_held``; Newton's Jacobian is the grasp's own stiffness
(``dW/dx = -K``, :func:`parallelgrasp.stiffness.stiffness_matrix`), ``dW/de_held = P T_held``
and ``ds_held/dx = T_held^T P^T``: one closed loop serves the stiffness and the settling.

Where every force derives from a potential this is the stationary point of the potential on
the loop's constraint manifold; its stability is the restricted stiffness's there. A couple or
the palm-moment reading has no potential: the same equations are then the KKT system.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InvalidInput, ParallelGraspError
from ..kinematics import cross, inverse_kinematics, resolve_method, transforms_to_poses
from ..model import HandModel
from ..screws import finger_jacobians
from ..statics import Actuation, Design, Load, PointContact, build_problem, contact_frames
from ..statics.result import StaticsResult, assemble
from ..stiffness import (
    ActuatorModel,
    ForceSource,
    LoopState,
    joint_stiffness,
    screws_about_centre,
    stiffness_matrix,
)

TOLERANCE = 1e-11  # |W| [model force] and |s - u| [rad] of a converged settle
MAX_ITERATIONS = 40
NEIGHBOUR_ITERATIONS = 12  # from a neighbour's answer Newton converges in 2-4 steps
HALVINGS = 16  # line-search halvings of a step (to 1.5e-5 of it)
MAX_STAGES = 32  # continuation stages at most before "no equilibrium"
STEP_LIMIT = (0.05, 0.1)  # a Newton step's largest |dp| / L and |dphi| [rad]


class NoEquilibrium(ParallelGraspError):
    """No equilibrium was found from the start (the loop left its workspace, or Newton stalled)."""


@dataclass(frozen=True)
class Settled:
    """The equilibrium the object settles at.

    Attributes:
        position: ``(3,)``; rotation ``(3, 3)``; pose ``(6,)`` PX PY PZ YAW PITCH ROLL.
        joint_angles: ``(m,)`` [rad].
        efforts: ``(a,)`` every actuator's effort there (the held ones' reactions).
        coordinates: ``(a,)`` every actuator's coordinate ``s = T^T theta``.
        gradient_norm: max |W| there (the net wrench on the object, force and moment).
        input_residual: max |s_held - u_held|.
        iterations: Newton steps.
    """

    position: np.ndarray
    rotation: np.ndarray
    pose: np.ndarray
    joint_angles: np.ndarray
    efforts: np.ndarray
    coordinates: np.ndarray
    gradient_norm: float
    input_residual: float
    iterations: int
    _equations: _Equations
    _loop: _Loop

    def statics(self) -> StaticsResult:
        """The grasp there with these efforts: its contact forces, cones and cables."""
        return settled_statics(self._equations, self._loop, self.position, self.efforts)


@dataclass(frozen=True)
class _Loop:
    """The loop at one object pose: joint angles, the loop state, the screws about the centre."""

    angles: np.ndarray
    contacts: np.ndarray
    jacobians: np.ndarray
    screws: np.ndarray


def _close(hand, method, joint_limits, position, rotation) -> _Loop | None:
    """The fingers on the contacts of the object at (position, rotation); None: unreachable."""
    ik = inverse_kinematics(hand, position[None], rotation[None], method, joint_limits=joint_limits)
    if not ik.reachable[0]:
        return None
    jacobians = (
        ik.jacobians
        if ik.jacobians is not None
        else finger_jacobians(hand, ik.joint_angles, method)[0]
    )
    state = LoopState(jacobians[:, :, :, :3], ik.contact_points, position[None], np.zeros((1, 1)))
    screws, _ = screws_about_centre(state)
    return _Loop(ik.joint_angles[0], ik.contact_points[0], jacobians[0], screws[0])


class _Equations:
    """W(x, e_held) and s_held - u_held at a loop, and their Jacobian."""

    def __init__(self, hand, actuation, design, load, models, inputs):
        self.hand, self.actuation, self.design, self.load = hand, actuation, design, load
        self.columns = hand.finger_columns
        self.held = np.array([m.holds_position for m in models], dtype=bool)
        self.models = tuple(models)
        self.inputs = inputs
        self.joints = joint_stiffness(design.stiffness, actuation.coupling, models)

    def efforts(self, loop: _Loop, held_efforts: np.ndarray) -> np.ndarray:
        """Every actuator's effort: inputs, springs about their inputs, the held unknowns."""
        coordinates = self.actuation.coupling.T @ loop.angles
        efforts = np.array(
            [m.effort(u, s) for m, u, s in zip(self.models, self.inputs, coordinates, strict=True)]
        )
        efforts[self.held] = held_efforts
        return efforts

    def forces(self, loop: _Loop, efforts: np.ndarray) -> np.ndarray:
        """``(n, 3)`` each finger's force on the object, ``J_k^-T tau_k``."""
        torques = self.actuation.coupling @ efforts - self.design.stiffness * (
            loop.angles - self.design.rest_angles
        )
        return np.stack(
            [np.linalg.solve(loop.jacobians[k, :3, :3].T, torques[columns])
             for k, columns in enumerate(self.columns)]
        )  # fmt: skip

    def residual(self, loop: _Loop, position: np.ndarray, held_efforts: np.ndarray):
        """``(6 + h,)``: W (force, moment about the centre) then s_held - u_held; the forces."""
        forces = self.forces(loop, self.efforts(loop, held_efforts))
        arms = loop.contacts - position
        wrench = np.r_[forces.sum(axis=0), cross(arms, forces).sum(axis=0)]
        f, m = self.load.wrench[:3], self.load.wrench[3:]
        moment = m if self.load.point == "object" else m - cross(position, f)
        wrench += np.r_[f, moment]
        gaps = self.actuation.coupling[:, self.held].T @ loop.angles - self.inputs[self.held]
        return np.r_[wrench, gaps], forces

    def jacobian(self, loop: _Loop, position: np.ndarray, forces: np.ndarray) -> np.ndarray:
        """``(6 + h, 6 + h)``: [[-K, P T_held], [T_held^T P^T, 0]]."""
        state = LoopState(loop.jacobians[None, :, :, :3], loop.contacts[None], position[None],
                          forces[None])  # fmt: skip
        stiffness = stiffness_matrix(state, self.joints, self.load, loop.screws[None])[0]
        columns = loop.screws @ self.actuation.coupling[:, self.held]  # (6, h)
        h = int(self.held.sum())
        out = np.zeros((6 + h, 6 + h))
        out[:6, :6], out[:6, 6:], out[6:, :6] = -stiffness, columns, columns.T
        return out


def check_settle_hand(hand: HandModel, count: int, inputs: np.ndarray) -> None:
    """Refuse, in one line, a hand or inputs the settling here does not handle.

    Raises:
        InvalidInput: fingers of other than three joints, position couplings (a structure),
            or inputs of the wrong count or not finite.
    """
    if any(len(f.joint_names) != 3 for f in hand.fingers):
        raise InvalidInput(
            "model",
            "settle needs three joints a finger (the fingers follow the contacts uniquely); "
            f"this hand has {[len(f.joint_names) for f in hand.fingers]}",
        )
    if hand.couplings:
        raise InvalidInput(
            "model",
            f"{hand.name} couples its joints' positions: with the contacts held it is a "
            "structure (see info); settle moves hands whose joints are their own coordinates",
        )
    if inputs.shape != (count,):
        raise InvalidInput("--inputs", f"expected {count} numbers (one an actuator), got "
                           f"{inputs.size}")  # fmt: skip
    if not np.isfinite(inputs).all():
        raise InvalidInput("--inputs", "contains NaN or infinite values")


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
    args = (models, design, load, actuation, method, joint_limits)
    try:
        return settle_once(hand, inputs, models, start, *args[1:])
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
                                      current, *args[1:])  # fmt: skip
            return current
        except NoEquilibrium as e:
            failure = e
        stages *= 2
    raise NoEquilibrium(f"{failure} (also continued in up to {MAX_STAGES} stages)")


def _start_inputs(hand, inputs, models, start, actuation, method, joint_limits):
    """The inputs the start holds: its coordinates for held and elastic actuators."""
    if isinstance(start, Settled):
        coordinates = start.coordinates
    else:
        loop = _close(hand, resolve_method(hand, method), joint_limits, *start)
        if loop is None:
            raise NoEquilibrium("settle: the start pose is outside the kinematic workspace")
        coordinates = actuation.coupling.T @ loop.angles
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
        hand: the hand (three joints a finger, no position couplings).
        inputs: ``(a,)`` each actuator's input as its model says (an effort, a spring's rest
            coordinate, a held coordinate [rad]).
        models: one actuator model an actuator.
        start: ``(position (3,), rotation (3, 3))`` where Newton starts, or a neighbour's
            answer (its loop and held efforts continue a sweep).
        design: springs and ratio (``actuation`` built with it).
        load: the external load.
        actuation: the actuators (T).
        method: ``"auto"``, ``"closed_form"`` or ``"pinocchio"`` (the IK closing the loop).
        joint_limits: the loop must stay within the joint limits.
        max_iterations: Newton steps at most.

    Raises:
        InvalidInput: see :func:`check_settle_hand`.
        NoEquilibrium: Newton found none from the start.
    """
    inputs = np.asarray(inputs, dtype=float)
    check_settle_hand(hand, actuation.count, inputs)
    method = resolve_method(hand, method)
    equations = _Equations(hand, actuation, design, load, models, inputs)
    held = np.zeros(int(equations.held.sum()))
    if isinstance(start, Settled) and np.array_equal(start._equations.held, equations.held):
        position, rotation, loop = start.position, start.rotation, start._loop
        held = start.efforts[equations.held]
    else:
        position, rotation = (np.array(v, dtype=float) for v in (
            (start.position, start.rotation) if isinstance(start, Settled) else start
        ))  # fmt: skip
        loop = _close(hand, method, joint_limits, position, rotation)
    if loop is None:
        raise NoEquilibrium("settle: the start pose is outside the kinematic workspace")
    scale = _length(hand)
    residual, forces = equations.residual(loop, position, held)
    first = np.abs(residual).max()
    for iteration in range(max_iterations + 1):
        size = np.abs(residual).max()
        if size <= TOLERANCE:
            return _settled(hand, equations, loop, position, rotation, held, residual, iteration)
        if iteration == max_iterations or (
            max_iterations <= NEIGHBOUR_ITERATIONS and iteration >= 4 and size > 1e-3 * first
        ):  # from a neighbour Newton converges fast or not at all: a boundary
            break
        step = np.linalg.lstsq(equations.jacobian(loop, position, forces), -residual, rcond=None)[0]
        step[:6] *= min(1.0, STEP_LIMIT[0] * scale / max(np.abs(step[:3]).max(), 1e-300),
                        STEP_LIMIT[1] / max(np.abs(step[3:6]).max(), 1e-300))  # fmt: skip
        moved = _line_search(hand, method, joint_limits, equations, position, rotation, held,
                             step, np.abs(residual).max())  # fmt: skip
        if moved is None:
            break
        position, rotation, held, loop, residual, forces = moved
    raise NoEquilibrium(
        f"settle: no equilibrium found from the start (|W| {np.abs(residual[:6]).max():.3g}, "
        f"held-coordinate gap {np.abs(residual[6:]).max(initial=0.0):.3g} after "
        f"{iteration} Newton steps): start nearer (--near) or change the inputs"
    )


def _line_search(hand, method, joint_limits, equations, position, rotation, held, step, size):
    """The longest of 1, 1/2, ... of the step that lowers max |residual| and keeps the loop."""
    factor = 1.0
    for _ in range(HALVINGS):
        trial_position = position + factor * step[:3]
        trial_rotation = Rotation.from_rotvec(factor * step[3:6]).as_matrix() @ rotation
        loop = _close(hand, method, joint_limits, trial_position, trial_rotation)
        if loop is not None:
            trial_held = held + factor * step[6:]
            residual, forces = equations.residual(loop, trial_position, trial_held)
            if np.abs(residual).max() < size:
                return trial_position, trial_rotation, trial_held, loop, residual, forces
        factor *= 0.5
    return None


def _length(hand: HandModel) -> float:
    return float(np.linalg.norm(hand.contact_points, axis=1).max())


def _settled(hand, equations, loop, position, rotation, held, residual, iterations) -> Settled:
    efforts = equations.efforts(loop, held)
    return Settled(
        position,
        rotation,
        transforms_to_poses(position[None], rotation[None])[0],
        loop.angles,
        efforts,
        equations.actuation.coupling.T @ loop.angles,
        float(np.abs(residual[:6]).max()),
        float(np.abs(residual[6:]).max(initial=0.0)),
        iterations,
        equations,
        loop,
    )


def settled_statics(equations, loop, position, efforts) -> StaticsResult:
    """The grasp problem at the settled pose with these efforts: its cones and cables."""
    forces = equations.forces(loop, efforts)
    problem = build_problem(
        equations.hand, loop.angles[None], loop.jacobians[None], position[None],
        loop.contacts[None], equations.design, equations.load, equations.actuation,
        PointContact(),
    )  # fmt: skip
    frames = contact_frames(position[None], loop.contacts[None])
    wrenches = np.einsum("nkij,nkj->nki", frames, forces[None])  # contact-frame components
    solved = np.ones(1, dtype=bool)
    return assemble(problem, efforts[None], wrenches, ~solved, solved, "settle")
