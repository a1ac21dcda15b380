"""A simulated hold's record: its steps' contact forces, velocities and states.

A contact sticks at a step when the NCP leaves it no relative velocity (below
:data:`SPEED_TOLERANCE` of the step's free contact speed) and its force strictly inside its
cone (friction margin above :data:`MARGIN_TOLERANCE`); it slides when its tangential velocity
is above the tolerance, separates when its normal velocity is; a force on the cone's edge
without velocity is neither (held, but not strictly: the grasp does not "stick").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..statics import PointContact, friction_margin
from .engine import Step

# the NCP is solved to 1e-12 in force units (engine.SOLVER_TOLERANCE); the margins and
# speeds it leaves at a sticking contact were seen below 1e-10 relative
MARGIN_TOLERANCE = 1e-8  # scale-free friction margin in [-1 - mu, mu]
SPEED_TOLERANCE = 1e-7  # of the step's free contact speed
DRIFT_TOLERANCE = 1e-6  # [model length] or [rad]: a motion of the object, not rounding
MAX_STEPS = 100_000
SECONDS_PER_STEP = 2.4e-3  # wall, paper's hand, shared 2 cores (benchmarks/physics_speed.py)
STATES = ("stick", "edge", "slip", "separate")


@dataclass(frozen=True)
class LoadStep:
    """A change of load during the run: from ``time`` on, the load is the statics' plus this.

    Attributes:
        wrench: ``(6,)`` force then moment, palm axes, read as the statics' load is (its
            ``point``).
        time: when it is applied [model time unit], >= 0.
    """

    wrench: np.ndarray
    time: float

    def __post_init__(self) -> None:
        wrench = np.asarray(self.wrench, dtype=float)
        if wrench.shape != (6,) or not np.all(np.isfinite(wrench)):
            raise InvalidInput("--load-step", "expected 6 finite values FX FY FZ MX MY MZ")
        if not (np.isfinite(self.time) and self.time >= 0):
            raise InvalidInput("--load-step", f"expected a time AT >= 0, got {self.time!r}")
        object.__setattr__(self, "wrench", wrench)


@dataclass(frozen=True)
class FirstSlip:
    """The first contact that slid or separated: when, which, how.

    Attributes:
        time: the end of the step it happened in [model time unit].
        contact: the contact's index (0-based, the order of the fingers).
        finger: the finger's name.
        kind: ``"slip"`` or ``"separate"``.
        speed: its relative speed then (tangential for a slip, normal for a separation).
    """

    time: float
    contact: int
    finger: str
    kind: str
    speed: float


@dataclass(frozen=True)
class HoldRun:
    """A simulated hold, sampled at the end of every step taken.

    Attributes:
        times: ``(T,)`` end of each step.
        contact_forces: ``(T, n, 3)`` force on the object per contact, ``(t1, t2, n)`` of its
            contact frame (attached to the fingertip).
        contact_velocities: ``(T, n, 3)`` the object's contact point relative to the
            fingertip's, same axes.
        contact_frames: ``(T, n, 4, 4)`` palm from each contact frame at the step's start
            (rotation columns ``(t1, t2, n)``, translation the fingertip's contact point).
        margins: ``(T, n)`` friction margin of each force (:func:`~parallelgrasp.statics.
            friction_margin`, scale-free, positive inside the cone).
        states: ``(T, n)`` indices into :data:`STATES`.
        object_poses: ``(T + 1, 7)`` the object's position and quaternion (x y z w), palm
            frame, the start included.
        joint_angles: ``(T + 1, m)`` [rad], the start included.
        iterations: ``(T,)`` the NCP solver's iterations.
        loop_gaps: ``(T,)`` the largest gap between joined points [model length].
        statics_forces: ``(n, 3)`` the statics' contact forces in the start's contact frames.
        undetermined: at the first step, the dimension of contact forces no joint and not the
            object feels (rigid contacts leave them to the solver: the first step's forces may
            then differ from the statics' by such a force, both in equilibrium); 0: determinate.
        friction: mu set on the contacts; ``frictions`` ``(n,)`` as Pinocchio holds them.
        dt: step; ``duration`` the run's intended length; ``finger_names`` ``(n,)``.
        first_slip: the first slip or separation, None when the run saw none.
    """

    times: np.ndarray
    contact_forces: np.ndarray
    contact_velocities: np.ndarray
    contact_frames: np.ndarray
    margins: np.ndarray
    states: np.ndarray
    object_poses: np.ndarray
    joint_angles: np.ndarray
    iterations: np.ndarray
    loop_gaps: np.ndarray
    statics_forces: np.ndarray
    undetermined: int
    friction: float
    frictions: np.ndarray
    dt: float
    duration: float
    finger_names: tuple[str, ...]
    first_slip: FirstSlip | None

    @property
    def steps(self) -> int:
        """Steps taken (fewer than the duration holds when the run stopped at a slip)."""
        return len(self.times)

    @property
    def palm_forces(self) -> np.ndarray:
        """``(T, n, 3)`` each contact's force on the object in palm axes."""
        return np.einsum("tkij,tkj->tki", self.contact_frames[..., :3, :3], self.contact_forces)

    @property
    def sticks(self) -> bool:
        """Every contact stuck at every step of the whole run."""
        return self.first_slip is None and bool(np.all(self.states == 0))

    @property
    def on_edge(self) -> np.ndarray:
        """``(n,)`` the contact held at some step on its cone's edge, without velocity."""
        return np.any(self.states == 1, axis=0)

    @property
    def separated(self) -> np.ndarray:
        """``(n,)`` the contact separated."""
        return np.any(self.states == 3, axis=0)

    @property
    def slip_speeds(self) -> np.ndarray:
        """``(T, n)`` tangential relative speed of each contact."""
        return np.linalg.norm(self.contact_velocities[..., :2], axis=-1)

    @property
    def max_slip_speed(self) -> float:
        """The largest tangential relative speed over the run [model length / time]."""
        return float(self.slip_speeds.max())

    def first_step_difference(self) -> float:
        """``max |f_sim - f_statics| / max |f_statics|`` at the first step."""
        scale = float(np.abs(self.statics_forces).max())
        return float(np.abs(self.contact_forces[0] - self.statics_forces).max() / scale)

    def drift(self) -> tuple[float, float]:
        """The object's distance [model length] and angle [rad] from its start at the end."""
        import pinocchio as pin

        start = pin.XYZQUATToSE3(self.object_poses[0])
        end = pin.XYZQUATToSE3(self.object_poses[-1])
        angle = float(np.linalg.norm(pin.log3(end.rotation @ start.rotation.T)))
        return float(np.linalg.norm(end.translation - start.translation)), angle

    @property
    def drifts(self) -> bool:
        """The object moved more than :data:`DRIFT_TOLERANCE` from its start."""
        return max(self.drift()) > DRIFT_TOLERANCE


def step_count(duration: float, dt: float) -> int:
    """Steps of a run, checked: a positive dt within the duration, at most :data:`MAX_STEPS`.

    Raises:
        InvalidInput: a non-positive or non-finite dt or duration, a dt longer than the
            duration, or more steps than :data:`MAX_STEPS` (saying how long they would take).
    """
    if not (np.isfinite(dt) and dt > 0):
        raise InvalidInput("--dt", f"expected a positive finite step, got {dt!r}")
    if not (np.isfinite(duration) and duration > 0):
        raise InvalidInput("--duration", f"expected a positive finite time, got {duration!r}")
    if dt > duration:
        raise InvalidInput("--dt", f"{dt:g} is longer than the duration {duration:g}")
    steps = int(round(duration / dt))
    if steps > MAX_STEPS:
        estimate = steps * SECONDS_PER_STEP
        raise InvalidInput(
            "--duration",
            f"{duration:g} at dt = {dt:g} is {steps:.3g} steps, more than the {MAX_STEPS} allowed; "
            f"it would take about {estimate:.3g} s of computing (about "
            f"{1e3 * SECONDS_PER_STEP:.2g} ms a step); shorten the run or lengthen dt",
        )
    return steps


def contact_states(step: Step, margins: np.ndarray) -> np.ndarray:
    """``(n,)`` each contact's state at a step (indices into :data:`STATES`)."""
    tolerance = SPEED_TOLERANCE * max(step.free_speed, 1e-300)
    sliding = np.linalg.norm(step.contact_velocities[:, :2], axis=1) > tolerance
    separating = step.contact_velocities[:, 2] > tolerance
    inside = margins > MARGIN_TOLERANCE
    return np.where(separating, 3, np.where(sliding, 2, np.where(inside, 0, 1)))


def contact_margins(forces: np.ndarray, friction: float) -> np.ndarray:
    """``(n,)`` friction margin of each force ``(n, 3)`` in ``(t1, t2, n)`` axes."""
    wrenches = forces[:, [2, 0, 1]][:, None, :]  # (n, 1, 3): one contact a "grasp"
    return np.asarray(friction_margin(wrenches, PointContact(), friction))


def first_mover(step: Step, states: np.ndarray, time: float, names: tuple[str, ...]):
    """The fastest contact that slid or separated at a step, None where none moved.

    Args:
        step: the step.
        states: ``(n,)`` its contacts' states (:func:`contact_states`).
        time: the end of the step.
        names: ``(n,)`` the fingers' names.
    """
    moving = np.flatnonzero(states >= 2)
    if not moving.size:
        return None
    k = int(moving[np.argmax(np.linalg.norm(step.contact_velocities[moving], axis=1))])
    kind = STATES[int(states[k])]
    velocity = step.contact_velocities[k]
    speed = velocity[2] if kind == "separate" else np.linalg.norm(velocity[:2])
    return FirstSlip(time, k, names[k], kind, float(speed))
