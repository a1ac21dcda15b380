"""The settle's fast path: the loop parameterised by the object pose.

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

This path serves hands whose fingers follow the contacts uniquely (three joints a finger, no
position couplings); :mod:`.general` solves the same equilibrium on the closed loop's own
coordinates for every hand, and the tests hold this path to it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ...kinematics import cross, inverse_kinematics, transforms_to_poses
from ...model import HandModel
from ...screws import finger_jacobians
from ...statics import Actuation, Design, Load, spring_torques
from ...stiffness import (
    ActuatorModel,
    LoopState,
    grasp_stability,
    joint_stiffness,
    screws_about_centre,
    stiffness_matrix,
)
from .general import HALVINGS, TOLERANCE, LoopStability, NoEquilibrium
from .result import Settled

NEIGHBOUR_ITERATIONS = 12  # from a neighbour's answer Newton converges in 2-4 steps
STEP_LIMIT = (0.05, 0.1)  # a Newton step's largest |dp| / L and |dphi| [rad]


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

    def stability(self, settled: Settled) -> LoopStability:
        """The grasp's stability there (:func:`parallelgrasp.stiffness.grasp_stability`)."""
        found = grasp_stability(settled.statics(), self.models)
        free = int(found.free_dof[0])
        return LoopStability(
            free, found.free_basis[0, :, :free], found.restricted[0, :free, :free],
            found.eigenvalues[0, :free], bool(found.symmetric[0]), bool(found.stable[0]),
        )  # fmt: skip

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
        torques = self.actuation.coupling @ efforts + spring_torques(self.design, loop.angles)
        return np.stack(
            [np.linalg.solve(loop.jacobians[k, :3, :3].T, torques[columns])
             for k, columns in enumerate(self.columns)]
        )  # fmt: skip

    def residual(self, loop: _Loop, position: np.ndarray, held_efforts: np.ndarray):
        """``(6 + h,)``: W (force, moment about the centre) then s_held - u_held; the forces."""
        forces = self.forces(loop, self.efforts(loop, held_efforts))
        arms = loop.contacts - position
        wrench = np.r_[forces.sum(axis=0), cross(arms, forces).sum(axis=0)]
        wrench += self.load.about_centre(position[None])[0]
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


def settle_fast(
    hand: HandModel,
    inputs: np.ndarray,
    models: Sequence[ActuatorModel],
    start: tuple[np.ndarray, np.ndarray] | Settled,
    design: Design,
    load: Load,
    actuation: Actuation,
    method: str,
    joint_limits: bool,
    max_iterations: int,
) -> Settled:
    """Newton on ``W(x, e_held) = 0`` and the held coordinates from a start pose or neighbour.

    Args: as :func:`.solve.settle_once` (inputs checked, the method resolved).

    Raises:
        NoEquilibrium: Newton found none from the start.
    """
    equations = _Equations(hand, actuation, design, load, models, inputs)
    held = np.zeros(int(equations.held.sum()))
    if (
        isinstance(start, Settled)
        and start.path == "fast"
        and np.array_equal(start._equations.held, equations.held)
    ):
        position, rotation, loop = start.position, start.rotation, start._point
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
        "fast",
        equations,
        loop,
    )
