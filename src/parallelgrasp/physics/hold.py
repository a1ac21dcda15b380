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

The contacts' states at every step are those of :mod:`.run`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics import chain_indices, grasp_configuration, grasp_forces
from ..errors import InvalidInput, ModelError
from ..model import HandModel
from ..statics import Design, Load, PointContact, StaticsResult
from .contacts import FrictionalContacts, frictional_contacts
from .engine import ContactStepper, Step
from .run import (
    FirstSlip,
    HoldRun,
    LoadStep,
    contact_margins,
    contact_states,
    first_mover,
    step_count,
)


class _GraspForces:
    """The generalized forces of the grasp: efforts, springs and the load on the object."""

    def __init__(self, hand, statics, row, design, load_step) -> None:
        if hand.couplings:
            raise ModelError(hand.source, "position couplings (mimic joints): not simulated here")
        self.efforts = np.asarray(statics.efforts[row], dtype=float)
        if not np.all(np.isfinite(self.efforts)):
            raise InvalidInput("grasp", "the statics have no solution here: no efforts to apply")
        self.indices = chain_indices(hand, three_joints=False)
        self.q_indices = hand.q_indices
        self.actuation, self.design = statics.actuation, design
        self.load = statics.problem.load
        self.load_step = load_step
        stepped = None
        if load_step is not None:
            stepped = Load(self.load.wrench + load_step.wrench, self.load.point)
        self.stepped = stepped

    def __call__(self, time: float, q: np.ndarray, nv: int) -> np.ndarray:
        load = self.load
        if self.stepped is not None and time >= self.load_step.time - 1e-12:
            load = self.stepped
        return grasp_forces(nv, self.indices, q, q[self.q_indices], self.efforts,
                            self.actuation, self.design, load, cables_pull_only=True)  # fmt: skip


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
    if not isinstance(statics.contact_model, PointContact):
        raise InvalidInput(
            "--contact", "the simulation has point contacts only (Pinocchio's point contacts)"
        )
    steps = step_count(duration, dt)
    setup = _set_up(hand, statics, design, joint_angles, rotation, dt, row, load_step)
    records, first_slip = _run_steps(setup, steps, dt, stop_at_slip)
    return HoldRun(
        times=np.array([r.time for r in records]),
        contact_forces=np.array([r.step.contact_forces for r in records]),
        contact_velocities=np.array([r.step.contact_velocities for r in records]),
        contact_frames=np.array([r.step.contact_frames for r in records]),
        margins=np.array([r.margins for r in records]),
        states=np.array([r.states for r in records]),
        object_poses=np.array([setup.start[setup.forces_of.indices.object_q]]
                              + [r.q[setup.forces_of.indices.object_q] for r in records]),
        joint_angles=np.array([setup.start[hand.q_indices]]
                              + [r.q[hand.q_indices] for r in records]),
        iterations=np.array([r.step.iterations for r in records]),
        loop_gaps=np.array([r.step.loop_gap for r in records]),
        statics_forces=statics.contact_wrenches[row][:, [1, 2, 0]],  # (n, t1, t2) to (t1, t2, n)
        undetermined=records[0].step.undetermined,
        friction=setup.contacts.friction,
        frictions=setup.contacts.frictions(),
        dt=float(dt),
        duration=float(duration),
        finger_names=setup.names,
        first_slip=first_slip,
    )  # fmt: skip


@dataclass(frozen=True)
class _Setup:
    """The model (gravity off), its contacts and stepper, the forces and the start q."""

    model: object
    contacts: FrictionalContacts
    stepper: ContactStepper
    forces_of: _GraspForces
    start: np.ndarray
    names: tuple[str, ...]


@dataclass(frozen=True)
class _Record:
    """One step taken: its end time, outcome, margins, states and the q it reached."""

    time: float
    step: Step
    margins: np.ndarray
    states: np.ndarray
    q: np.ndarray


def _set_up(hand, statics, design, joint_angles, rotation, dt, row, load_step) -> _Setup:
    """The grasp's model, contacts and forces at the start of the run (see simulate_hold)."""
    import pinocchio as pin

    problem = statics.problem
    q = grasp_configuration(hand, joint_angles, problem.positions[row], rotation)
    model = pin.Model(hand.model)  # a copy: the hand's own model keeps its gravity
    model.gravity = pin.Motion.Zero()
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    contacts = frictional_contacts(
        hand, model, data, problem.frames[row], problem.contact_points[row], problem.friction
    )
    forces_of = _GraspForces(hand, statics, row, design, load_step)
    names = tuple(finger.name for finger in hand.fingers)
    return _Setup(model, contacts, ContactStepper(model, contacts, dt), forces_of, q, names)


def _run_steps(
    setup: _Setup, steps: int, dt: float, stop_at_slip: bool
) -> tuple[list[_Record], FirstSlip | None]:
    """Step from rest; stop after the first slip or separation where ``stop_at_slip``."""
    import pinocchio as pin

    model, q = setup.model, setup.start
    v = np.zeros(model.nv)
    records, first_slip = [], None
    for i in range(steps):
        time = i * dt
        step = setup.stepper.step(time, q, v, setup.forces_of(time, q, model.nv))
        margins = contact_margins(step.contact_forces, setup.contacts.friction)
        states = contact_states(step, margins)
        v = step.velocity
        q = pin.integrate(model, q, dt * v)
        records.append(_Record(time + dt, step, margins, states, q))
        if first_slip is None:
            first_slip = first_mover(step, states, time + dt, setup.names)
            if first_slip is not None and stop_at_slip:
                break
    return records, first_slip
