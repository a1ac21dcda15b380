"""Does the object stay? The grasp's statics applied to the hand in frictional contact.

The hand and the object of the model, each fingertip in unilateral frictional point contact
with the object at the grasp problem's contact frame (mu of the problem), the actuators as
force sources holding the statics' efforts (a cable only pulls: a negative cable effort is
applied as 0), the springs ``c_tau = -K (theta - delta)`` recomputed at every step, the load
at the object as the statics apply it (optionally changed at a time: a load step), gravity
off (the statics ignore the fingers' weight). Time-stepped by :class:`.engine.ContactStepper`.

Pinocchio's point contacts join fixed points of the two bodies: once a contact slides or
separates, the motion after it is not a physical one (the contact point would have to move
on the surfaces). The run therefore stops at the first slip or separation and reports it.

A contact sticks at a step when the NCP leaves it no relative velocity (below
:data:`SPEED_TOLERANCE` of the step's free contact speed) and its force strictly inside its
cone (friction margin above :data:`MARGIN_TOLERANCE`); it slides when its tangential velocity
is above the tolerance, separates when its normal velocity is; a force on the cone's edge
without velocity is neither (held, but not strictly: the grasp does not "stick").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics import grasp_configuration
from ..errors import InvalidInput, ModelError
from ..model import HandModel
from ..statics import Design, Load, PointContact, StaticsResult, friction_margin
from .contacts import frictional_contacts
from .engine import ContactStepper, Step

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
        wrench: ``(6,)`` force then moment, read as the statics' load is (its ``point``).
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
        dt: step; ``duration`` asked; ``finger_names`` ``(n,)``.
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
        """Steps taken (fewer than asked when the run stopped at a slip)."""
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
            f"{duration:g} at dt = {dt:g} is {steps} steps, more than the {MAX_STEPS} allowed; "
            f"it would take about {estimate:.3g} s of computing (about "
            f"{1e3 * SECONDS_PER_STEP:.2g} ms a step); shorten the run or lengthen dt",
        )
    return steps


@dataclass(frozen=True)
class _Indices:
    """Where the finger joints and the object's free joint sit in Pinocchio's q and v."""

    finger_v: np.ndarray
    object_q: slice
    object_v: slice


def _indices(hand: HandModel) -> _Indices:
    """The fingers' and the object's places, any number of one-DoF joints a finger.

    Raises:
        ModelError: position couplings (gears, mimic joints: the simulation would need them
            as constraints), a finger joint of other than one DoF, or an object joint that is
            not a free joint at the palm origin.
    """
    model = hand.model
    if hand.couplings:
        raise ModelError(hand.source, "position couplings (mimic joints): not simulated here")
    ids = [model.getJointId(name) for name in hand.joint_names]
    if any(model.nvs[i] != 1 for i in ids):
        raise ModelError(hand.source, "a finger joint with other than one velocity")
    joint = model.getJointId(hand.object_joint)
    if model.nvs[joint] != 6 or not model.jointPlacements[joint].isIdentity():
        raise ModelError(hand.source, f"object joint {hand.object_joint!r} is not a free joint")
    q0, v0 = model.idx_qs[joint], model.idx_vs[joint]
    return _Indices(
        np.array([model.idx_vs[i] for i in ids]), slice(q0, q0 + 7), slice(v0, v0 + 6)
    )


class _GraspForces:
    """The generalized forces of the grasp: efforts, springs and the load on the object."""

    def __init__(self, hand, statics, row, design, load_step) -> None:
        actuation = statics.actuation
        efforts = np.asarray(statics.efforts[row], dtype=float)
        if not np.all(np.isfinite(efforts)):
            raise InvalidInput("grasp", "the statics have no solution here: no efforts to apply")
        efforts = np.where(actuation.pull_only, np.maximum(efforts, 0.0), efforts)
        self.indices = _indices(hand)
        self.q_indices = hand.q_indices
        self.actuated = actuation.coupling @ efforts
        self.stiffness = np.asarray(design.stiffness, dtype=float)
        self.rest_angles = np.asarray(design.rest_angles, dtype=float)
        self.load = statics.problem.load
        self.load_step = load_step
        stepped = None
        if load_step is not None:
            stepped = Load(self.load.wrench + load_step.wrench, self.load.point)
        self.stepped = stepped

    def __call__(self, time: float, q: np.ndarray, nv: int) -> np.ndarray:
        import pinocchio as pin

        indices = self.indices
        tau = np.zeros(nv)
        angles = q[self.q_indices]
        tau[indices.finger_v] = self.actuated - self.stiffness * (angles - self.rest_angles)
        load = self.load
        if self.stepped is not None and time >= self.load_step.time - 1e-12:
            load = self.stepped
        placement = pin.XYZQUATToSE3(q[indices.object_q])  # palm from object
        about_palm = load.about_palm(placement.translation[None])[0]
        # the free joint's generalized force is the spatial force in the object's own frame
        tau[indices.object_v] = placement.actInv(pin.Force(about_palm)).vector
        return tau


def _states(step: Step, margins: np.ndarray) -> np.ndarray:
    """``(n,)`` each contact's state at a step (indices into :data:`STATES`)."""
    tolerance = SPEED_TOLERANCE * max(step.free_speed, 1e-300)
    sliding = np.linalg.norm(step.contact_velocities[:, :2], axis=1) > tolerance
    separating = step.contact_velocities[:, 2] > tolerance
    inside = margins > MARGIN_TOLERANCE
    return np.where(separating, 3, np.where(sliding, 2, np.where(inside, 0, 1)))


def simulate_hold(
    hand: HandModel,
    statics: StaticsResult,
    design: Design,
    joint_angles: object,
    rotation: object,
    duration: float,
    dt: float,
    *,
    row: int = 0,
    load_step: LoadStep | None = None,
    stop_at_slip: bool = True,
) -> HoldRun:
    """The grasp of a statics row held by its efforts, in frictional contact, for a duration.

    Args:
        hand: the hand (one-DoF finger joints, no position couplings, the object on a free
            joint at the palm origin).
        statics: the statics of the grasp (point contacts); ``row`` its row.
        design: the springs K, delta the statics were solved with.
        joint_angles: ``(m,)`` the grasp's finger joint angles [rad].
        rotation: ``(3, 3)`` the object's orientation, palm from object (its position is the
            statics').
        duration: simulated time [model time unit].
        dt: the time step.
        row: the statics row of the grasp.
        load_step: a change of load during the run, None for none.
        stop_at_slip: stop at the first slip or separation (the point contacts hold fixed
            points: the motion after it is not physical); False runs on (for study only).

    Returns:
        The run, up to and including the step of the first slip or separation.

    Raises:
        InvalidInput: a contact model other than point contacts, a grasp without a statics
            solution, a bad dt or duration (:func:`step_count`).
        SolverFailure: the NCP solver did not converge at a step.
    """
    import pinocchio as pin

    if not isinstance(statics.contact_model, PointContact):
        raise InvalidInput(
            "--contact", "the simulation has point contacts only (Pinocchio's point contacts)"
        )
    steps = step_count(duration, dt)
    problem = statics.problem
    position = problem.positions[row]
    q = grasp_configuration(hand, joint_angles, position, rotation)
    model = pin.Model(hand.model)  # a copy: the hand's own model keeps its gravity
    model.gravity = pin.Motion.Zero()
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    contacts = frictional_contacts(
        hand, model, data, problem.frames[row], problem.contact_points[row], problem.friction
    )
    forces_of = _GraspForces(hand, statics, row, design, load_step)
    stepper = ContactStepper(model, contacts, dt)
    names = tuple(finger.name for finger in hand.fingers)
    v = np.zeros(model.nv)
    object_q = forces_of.indices.object_q
    records, poses, angles = [], [q[object_q].copy()], [q[hand.q_indices]]
    first_slip = None
    for i in range(steps):
        time = i * dt
        step = stepper.step(time, q, v, forces_of(time, q, model.nv))
        per_contact = _contact_margins(step.contact_forces, contacts.friction)
        states = _states(step, per_contact)
        v = step.velocity
        q = pin.integrate(model, q, dt * v)
        records.append((time + dt, step, per_contact, states))
        poses.append(q[object_q].copy())
        angles.append(q[hand.q_indices])
        moving = np.flatnonzero(states >= 2)
        if moving.size and first_slip is None:
            k = int(moving[np.argmax(np.linalg.norm(step.contact_velocities[moving], axis=1))])
            kind = STATES[int(states[k])]
            speed = step.contact_velocities[k, 2] if kind == "separate" else float(
                np.linalg.norm(step.contact_velocities[k, :2])
            )
            first_slip = FirstSlip(time + dt, k, names[k], kind, float(speed))
            if stop_at_slip:
                break
    statics_forces = statics.contact_wrenches[row][:, [1, 2, 0]]
    return HoldRun(
        times=np.array([r[0] for r in records]),
        contact_forces=np.array([r[1].contact_forces for r in records]),
        contact_velocities=np.array([r[1].contact_velocities for r in records]),
        contact_frames=np.array([r[1].contact_frames for r in records]),
        margins=np.array([r[2] for r in records]),
        states=np.array([r[3] for r in records]),
        object_poses=np.array(poses),
        joint_angles=np.array(angles),
        iterations=np.array([r[1].iterations for r in records]),
        loop_gaps=np.array([r[1].loop_gap for r in records]),
        statics_forces=statics_forces,
        undetermined=records[0][1].undetermined,
        friction=contacts.friction,
        frictions=contacts.frictions(),
        dt=float(dt),
        duration=float(duration),
        finger_names=names,
        first_slip=first_slip,
    )


def _contact_margins(forces: np.ndarray, friction: float) -> np.ndarray:
    """``(n,)`` friction margin of each force ``(n, 3)`` in ``(t1, t2, n)`` axes."""
    wrenches = forces[:, [2, 0, 1]][:, None, :]  # (n, 1, 3): one contact a "grasp"
    return np.asarray(friction_margin(wrenches, PointContact(), friction))
