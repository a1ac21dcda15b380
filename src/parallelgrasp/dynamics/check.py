"""The modes checked by simulation: released along its lowest mode, does the grasp do as told?

A stable grasp displaced a little along the lowest mode of ``K v = omega^2 M v`` oscillates at
the lowest predicted frequency; an unstable one departs at the predicted rate. The check runs
Pinocchio's constrained dynamics (:func:`.simulation.simulate`: bilateral point contacts,
gravity off, the efforts as joint torques) and measures the mode's coordinate
``c(t) = v^T M x(t)`` (``v`` of unit M-norm).

A position-held actuator that drives one joint (a base motor: its column of T has one nonzero)
is a locked joint of a reduced model, kept at its equilibrium angle; the prediction is then
the restricted problem on the free motions (:func:`.modes.grasp_modes`), which is what the
reduced model moves along. A position-held actuator that drives several joints (a locked
cable) would need a constraint between joints: it is refused.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from ..statics import StaticsResult
from ..stiffness import ActuatorModel
from .modes import GraspModes
from .signals import growth_rate, measured_frequency
from .simulation import simulate

AMPLITUDE = 1e-4  # the start's largest scaled coordinate (dp / L or dphi [rad])
STEPS_PER_PERIOD = 200  # of the fastest mode: the semi-implicit Euler's phase error ~1e-4
MAX_SAMPLES = 2000  # samples kept in the reported displacement
LINEAR_GROWTH = 100.0  # a departure is fitted while it is below this many times its start


@dataclass(frozen=True)
class ModeCheck:
    """A simulation along the lowest mode and what it measured.

    Attributes:
        times: ``(T,)`` kept samples [model time]; displacement ``(T, 6)`` x = (dp, dphi).
        dt: the step; steps: how many.
        predicted: omega [rad / time] (stable) or the departure rate [1 / time].
        measured: the same quantity measured; None where the run was too short to measure.
        kind: ``"frequency"`` or ``"growth rate"``.
        max_loop_residual: the largest fingertip-to-contact gap [model length].
    """

    times: np.ndarray
    displacement: np.ndarray
    dt: float
    steps: int
    predicted: float
    measured: float | None
    kind: str
    max_loop_residual: float


def check_modes(
    hand: HandModel,
    statics: StaticsResult,
    joint_angles: np.ndarray,
    rotation: np.ndarray,
    modes: GraspModes,
    inertia: np.ndarray,
    models: Sequence[ActuatorModel],
    duration: float,
) -> ModeCheck:
    """Release the grasp along its lowest mode and measure its frequency or departure rate.

    Args:
        hand: the hand.
        statics: the grasp's statics (one row), its efforts the equilibrium's.
        joint_angles: ``(m,)`` its joint angles [rad].
        rotation: ``(3, 3)`` its object orientation, palm from object.
        modes: its modes (:func:`.modes.grasp_modes`).
        inertia: ``(6, 6)`` the M the modes were computed with.
        models: one actuator model an actuator (force, series elastic, or position-held
            when it drives one joint).
        duration: simulated time [model time].

    Raises:
        InvalidInput: a position-held actuator driving several joints (:func:`locked_joints`),
            no free motion, or a run of too many steps.
    """
    locked = locked_joints(statics, models)
    if not len(modes.squared):
        raise InvalidInput("--simulate", "the grasp has no free motion to simulate")
    fastest = float(np.sqrt(np.abs(modes.squared).max()))
    dt = 2 * np.pi / fastest / STEPS_PER_PERIOD
    lowest = modes.modes[:, 0]
    scale = np.r_[np.full(3, _length(statics)), np.ones(3)]
    start = AMPLITUDE * lowest / np.abs(lowest / scale).max()
    problem = statics.problem
    trajectory = simulate(
        hand, joint_angles, problem.positions[0], rotation,
        _efforts(statics, models, joint_angles),
        start, duration, dt, actuation=problem.actuation, load=problem.load, locked=locked,
    )  # fmt: skip
    stable = modes.squared[0] > 0
    signal = trajectory.displacements @ (inertia @ lowest)  # c(t) = v^T M x(t), modes M-orthogonal
    predicted = float(modes.frequencies[0] if stable else modes.rates[0])
    measured = _measure(trajectory.times, signal, stable, predicted)
    keep = np.unique(np.linspace(0, len(trajectory.times) - 1, MAX_SAMPLES).astype(int))
    return ModeCheck(
        trajectory.times[keep],
        trajectory.displacements[keep],
        float(dt),
        len(trajectory.times) - 1,
        predicted,
        measured,
        "frequency" if stable else "growth rate",
        float(trajectory.loop_residuals.max()),
    )


def locked_joints(statics: StaticsResult, models: Sequence[ActuatorModel]) -> list[int]:
    """The joints (indices in the hand's order) the position-held actuators lock.

    Raises:
        InvalidInput: a position-held actuator whose column of T drives other than one joint
            (a cable): locking it would tie joints together, which is not simulated.
    """
    coupling = statics.problem.transmission
    locked = []
    for column, (model, name) in enumerate(zip(models, statics.actuation.names, strict=True)):
        if not model.holds_position:
            continue
        joints = np.flatnonzero(coupling[:, column])
        if len(joints) != 1:
            raise InvalidInput(
                "--simulate",
                f"position-held {name} drives {len(joints)} joints (a cable): only a held motor "
                "of one joint is simulated, as a locked joint; give it force or elastic:K",
            )
        locked.append(int(joints[0]))
    return locked


def _measure(times: np.ndarray, signal: np.ndarray, stable: bool, predicted: float):
    """The frequency of an oscillation; the rate of a departure while it is still small.

    A start at rest departs as ``cosh(s t)``, a line in log past ``s t = 2``; past
    :data:`LINEAR_GROWTH` times the start the motion is no longer small (the linearisation
    the prediction rests on), so the fit stops there.
    """
    try:
        if stable:
            return measured_frequency(times, signal)
        window = (times >= 2.0 / predicted) & (np.abs(signal) <= LINEAR_GROWTH * abs(signal[0]))
        if window.sum() < 10:
            return None
        return growth_rate(times[window], signal[window])
    except InvalidInput:
        return None


def _length(statics: StaticsResult) -> float:
    arms = statics.problem.contact_points[0] - statics.problem.positions[0]
    return float(np.linalg.norm(arms, axis=1).max())


def _efforts(statics: StaticsResult, models: Sequence[ActuatorModel], joint_angles):
    """The efforts held (force sources) or sprung about the equilibrium (series elastic)."""
    held = statics.efforts[0]
    springs = np.array([m.stiffness for m in models])
    if not springs.any():
        return held
    coupling = statics.problem.transmission
    origin = coupling.T @ np.asarray(joint_angles, dtype=float)

    def law(t, theta, theta_dot):  # noqa: ARG001
        return held - springs * (coupling.T @ theta - origin)

    return law
