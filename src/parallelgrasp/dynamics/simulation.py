"""Motion of the closed hand-object chain by Pinocchio's constrained dynamics.

Each fingertip frame is held on the object's contact frame by a bilateral point constraint
(``RigidConstraintModel`` CONTACT_3D, :meth:`.chain.SimulatedChain.constraints`) and
``pinocchio.constraintDynamics`` gives the accelerations under the joint torques
``tau = T e + c_tau(theta)`` (the actuators as force sources hold their efforts e, or follow a
given law; the springs ``c_tau = -K (theta - delta)`` are recomputed at every step) and the
external load on the object. Gravity is off: the load is the statics' load. Steps are
semi-implicit (symplectic) Euler on the configuration manifold (``pinocchio.integrate``):
it keeps the energy of an oscillation bounded and shifts a frequency omega by about
``(omega dt)^2 / 24`` only. Locked joints (position-held base motors) are fixed joints of a
reduced model (:mod:`.chain`): they keep their equilibrium angles whatever lands on them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from ..statics import PAPER_LOAD, Actuation, Design, Load, hand_actuation, hand_design
from .chain import SimulatedChain, simulated_chain
from .forces import grasp_forces
from .inertia import chain_indices, grasp_configuration

# The Baumgarte corrector drives a loop gap e as e'' + Kd e' + Kp e = 0, critically damped with
# a time constant of this many steps: slow enough for the explicit step (Kd dt = 0.2), fast
# enough that the gap each step leaves is taken back within a few dozen steps.
BAUMGARTE_STEPS = 10.0
LOOP_TOLERANCE = 1e-13  # [model length] the start's fingertips on their contacts
MAX_PLACEMENT_ITERATIONS = 30

EffortLaw = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Trajectory:
    """A simulated motion of the grasp, sampled at every step (the start included).

    Attributes:
        times: ``(T,)`` [model time unit].
        displacements: ``(T, 6)`` the object's x = (dp, dphi) from the equilibrium pose
            (p0, R0): ``dp = p - p0``, ``dphi = log(R R0^T)``, palm frame.
        joint_angles: ``(T, m)`` finger joint angles [rad], the locked ones at their angles.
        loop_residuals: ``(T,)`` the largest fingertip-to-contact gap [model length].
    """

    times: np.ndarray
    displacements: np.ndarray
    joint_angles: np.ndarray
    loop_residuals: np.ndarray

    @property
    def max_loop_residual(self) -> float:
        """The largest fingertip-to-contact gap over the motion [model length]."""
        return float(self.loop_residuals.max())


def displaced_pose(
    position: np.ndarray, rotation: np.ndarray, displacement: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``p0 + dp`` ``(3,)`` and ``exp([dphi]) R0`` ``(3, 3)`` for ``x = (dp, dphi)``, palm frame.

    Args:
        position: ``(3,)`` the object's position p0, palm frame.
        rotation: ``(3, 3)`` its orientation R0, palm from object.
        displacement: ``(6,)`` x = (dp, dphi), palm frame.
    """
    import pinocchio as pin

    return position + displacement[:3], pin.exp3(displacement[3:]) @ rotation


def close_loop(chain: SimulatedChain, q: np.ndarray) -> np.ndarray:
    """The configuration q with the fingers moved (object held) onto their contacts.

    Newton on the loop equations ``-c1Mc2.translation = 0`` of the chain's contact constraints
    over its :attr:`~.SimulatedChain.loop_columns` (the free fingers; the object too where a
    joint is locked), from the fingers of q (stays on their branch).

    Args:
        chain: the simulated chain (its contact constraints and loop columns).
        q: ``(nq,)`` Pinocchio's configuration: the joint angles, then the object's free
            joint (palm frame).

    Returns:
        ``(nq,)`` the configuration with the loop closed, the object where it was.

    Raises:
        InvalidInput: the fingers do not reach the contacts from there.
    """
    import pinocchio as pin

    model, data = chain.model, chain.model.createData()
    columns = chain.loop_columns
    constraints = chain.constraints()
    q = q.copy()
    for _ in range(MAX_PLACEMENT_ITERATIONS):
        pin.computeJointJacobians(model, data, q)
        gaps, rows = [], []
        for constraint, constraint_data in constraints:
            constraint.calc(model, data, constraint_data)
            gaps.append(-constraint_data.c1Mc2.translation)
            rows.append(pin.getConstraintJacobian(model, data, constraint, constraint_data))
        gap = np.concatenate(gaps)
        if np.abs(gap).max() <= LOOP_TOLERANCE:
            return q
        step = np.zeros(model.nv)
        step[columns] = -np.linalg.lstsq(np.vstack(rows)[:, columns], gap, rcond=None)[0]
        q = pin.integrate(model, q, step)
    raise InvalidInput("displacement", "the fingers cannot follow the displaced object there")


MAX_STEPS = 1_000_000  # a longer run is a mistake in duration or dt, not a wish


class _LoopDynamics:
    """The chain's accelerations under the grasp's torques: Pinocchio's constrained dynamics."""

    def __init__(
        self,
        chain: SimulatedChain,
        efforts: np.ndarray | EffortLaw,
        design: Design,
        actuation: Actuation,
        load: Load,
        dt: float,
    ) -> None:
        import pinocchio as pin

        self.chain = chain
        self.model = chain.model
        self.data = self.model.createData()
        self.models = pin.StdVec_RigidConstraintModel()
        self.datas = pin.StdVec_RigidConstraintData()
        rate = 1.0 / (BAUMGARTE_STEPS * dt)
        for constraint, _ in chain.constraints():
            constraint.setBaumgarteCorrectorParameters(
                pin.BaumgarteCorrectorParameters(rate**2, 2.0 * rate)
            )
            self.models.append(constraint)
            self.datas.append(constraint.createData())
        pin.initConstraintDynamics(self.model, self.data, self.models, self.datas)
        self.efforts = efforts
        self.actuation, self.design, self.load = actuation, design, load

    def joint_torques(self, time: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``(nv,)`` generalized forces: ``T e + c_tau`` on the fingers, the load on the object.

        A locked joint takes whatever torque lands on it: only the free joints' are applied.
        """
        chain = self.chain
        angles, rates = chain.joint_angles(q), chain.joint_rates(v)
        efforts = self.efforts
        if callable(efforts):
            efforts = np.asarray(efforts(time, angles, rates), dtype=float)
            if efforts.shape != (self.actuation.count,) or not np.all(np.isfinite(efforts)):
                raise InvalidInput("efforts", f"the law gave {efforts!r} at t = {time:g}")
        return grasp_forces(self.model.nv, chain, q, angles, efforts, self.actuation, self.design,
                            self.load, free=chain.free)  # fmt: skip

    def acceleration(self, time: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, float]:
        """``(nv,)`` the acceleration at (q, v), and the largest loop gap at q."""
        import pinocchio as pin

        tau = self.joint_torques(time, q, v)
        acceleration = pin.constraintDynamics(
            self.model, self.data, q, v, tau, self.models, self.datas
        )
        gap = max(float(np.linalg.norm(d.c1Mc2.translation)) for d in self.datas)
        return acceleration.copy(), gap


def simulate(
    hand: HandModel,
    joint_angles: object,
    position: object,
    rotation: object,
    efforts: object,
    displacement: object,
    duration: float,
    dt: float,
    *,
    design: Design | None = None,
    actuation: Actuation | None = None,
    load: Load = PAPER_LOAD,
    locked: Sequence[int] = (),
) -> Trajectory:
    """The grasp released at rest from a displaced pose, by Pinocchio's constrained dynamics.

    Args:
        hand: the hand (three joints a finger, the object on a free joint).
        joint_angles: ``(m,)`` finger joint angles at the equilibrium [rad].
        position: ``(3,)`` equilibrium object centre p0, palm frame.
        rotation: ``(3, 3)`` equilibrium orientation R0, palm from object.
        efforts: ``(a,)`` actuator efforts e held constant (force sources, e.g. the statics'
            ``efforts``), or a law ``efforts(t, theta (m,), theta_dot (m,)) -> (a,)``.
        displacement: ``(6,)`` the start's x = (dp, dphi) from (p0, R0), palm frame: p = p0 +
            dp, R = exp([dphi]) R0; the fingers are placed on the displaced contacts.
        duration: simulated time [model time unit].
        dt: time step.
        design: springs K, delta (and ratio r); the model's own when omitted.
        actuation: the transmission T; the model's cables at ``design.ratio`` when omitted.
        load: the external load on the object, constant (a force at the object centre and a
            couple, or with ``point="palm"`` a wrench fixed in the palm frame).
        locked: indices (in the hand's joint order) of joints locked at their ``joint_angles``
            (position-held base motors): fixed joints of a reduced model. The displacement
            should then be a motion they leave free (the loop is closed moving the object too).

    Returns:
        The trajectory, ``round(duration / dt) + 1`` samples.

    Raises:
        InvalidInput: bad shapes, non-finite values, a non-positive or too long duration or
            step, or a displacement the fingers cannot follow.
    """
    design = design or hand_design(hand)
    actuation = actuation or hand_actuation(hand, "cable", design.ratio)
    steps = _step_count(duration, dt)
    if not callable(efforts):
        efforts = np.asarray(efforts, dtype=float)
        if efforts.shape != (actuation.count,) or not np.all(np.isfinite(efforts)):
            raise InvalidInput("efforts", f"expected {actuation.count} finite values")
    displacement = np.asarray(displacement, dtype=float)
    if displacement.shape != (6,) or not np.all(np.isfinite(displacement)):
        raise InvalidInput("displacement", "expected 6 finite values (dp, dphi)")
    grasp_configuration(hand, joint_angles, position, rotation)  # validates the grasp
    reference = (np.asarray(position, dtype=float), np.asarray(rotation, dtype=float))
    start = grasp_configuration(hand, joint_angles, *displaced_pose(*reference, displacement))
    chain = simulated_chain(hand, locked, joint_angles)
    start = chain.configuration(start[hand.q_indices], start[chain_indices(hand).object_q])
    dynamics = _LoopDynamics(chain, efforts, design, actuation, load, dt)
    return _integrate(dynamics, close_loop(chain, start), steps, dt, reference)


def _step_count(duration: float, dt: float) -> int:
    if not (np.isfinite(duration) and duration > 0):
        raise InvalidInput("duration", f"expected a positive finite time, got {duration!r}")
    if not (np.isfinite(dt) and 0 < dt <= duration):
        raise InvalidInput("dt", f"expected a positive step within the duration, got {dt!r}")
    steps = int(round(duration / dt))
    if steps > MAX_STEPS:
        raise InvalidInput("duration", f"{steps} steps of dt: more than {MAX_STEPS}")
    return steps


def _integrate(
    dynamics: _LoopDynamics,
    q: np.ndarray,
    steps: int,
    dt: float,
    reference: tuple[np.ndarray, np.ndarray],
) -> Trajectory:
    """Semi-implicit Euler from q at rest: ``v += dt a(q, v)``, then ``q = integrate(q, dt v)``.

    ``reference``: the equilibrium (p0 ``(3,)``, R0 ``(3, 3)``) the displacements are from.
    """
    import pinocchio as pin

    position0, rotation0 = reference
    chain = dynamics.chain
    times = dt * np.arange(steps + 1)
    displacements = np.empty((steps + 1, 6))
    angles = np.empty((steps + 1, len(chain.locked)))
    gaps = np.empty(steps + 1)
    v = np.zeros(dynamics.model.nv)
    for i, time in enumerate(times):
        acceleration, gaps[i] = dynamics.acceleration(time, q, v)
        placement = pin.XYZQUATToSE3(q[chain.object_q])
        displacements[i, :3] = placement.translation - position0
        displacements[i, 3:] = pin.log3(placement.rotation @ rotation0.T)
        angles[i] = chain.joint_angles(q)
        v = v + dt * acceleration
        q = pin.integrate(dynamics.model, q, dt * v)
    return Trajectory(times, displacements, angles, gaps)
