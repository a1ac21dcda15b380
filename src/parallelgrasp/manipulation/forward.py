"""The forward problem: the object pose that given actuator coordinates put it at.

With as many actuator coordinates as the object has DoF the hand is a non-redundant parallel
robot and the motors' positions fix the object's pose, up to the branch of solutions. The
closed chain's equations (:mod:`.loop`) are solved by Newton from the grasp of a nearby pose
(``near``): directly when that converges within the trust region, otherwise by continuation,
moving the targets from the near grasp's actuator coordinates to the given ones in steps that
shrink where Newton struggles. The solution returned is on the branch of the near grasp.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput, UnreachablePose
from ..kinematics import (
    as_batch,
    contact_points,
    inverse_kinematics,
    poses_to_transforms,
    transforms_to_poses,
)
from ..kinematics.pads import anchored_hand
from ..model import HandModel
from ..statics import StaticsResult
from ..workspace import home_pose
from .conditions import Conditions, actuator_coordinates, refuse_structure
from .evaluate import grasp_statics, limit_reasons, statics_reasons
from .loop import SINGULAR_RATIO, STATIONARY_STEP, ClosedLoop, ForwardFailure, NewtonResult
from .loop import TOLERANCE as LOOP_TOLERANCE_OF_LOOP

DIRECT_ITERATIONS = 12  # a direct solve from a neighbouring grasp converges in 2-4
MIN_CONTINUATION_STEP = 1e-3  # smallest share of the way from the near grasp per stage
CONTINUATION_ITERATIONS = 8
STAGE_TOLERANCE = 1e-8  # intermediate stages need only stay on the branch
# Coordinates known only to their printed digits: the loop rows are held this much harder than
# the actuator rows, so the loop closes to about LOOP_WEIGHT^-1 of the rounding (far below
# LOOP_TOLERANCE) while the actuator rows take up the rounding.
LOOP_WEIGHT = 1e8
LOOP_TOLERANCE = LOOP_TOLERANCE_OF_LOOP
CONSISTENT_ITERATIONS = 20


@dataclass(frozen=True)
class LoopSolution:
    """A closed-loop configuration with the given actuator coordinates.

    Attributes:
        q: ``(nq,)`` Pinocchio's configuration (fingers and the object's free joint).
        joint_angles: ``(m,)`` [rad].
        position: ``(3,)``; rotation ``(3, 3)``: the object pose, palm frame.
        actuator_positions: ``(a,)`` the actuator coordinates solved for.
        loop_residual: max over fingers of |fingertip - contact point| [model length].
        actuator_residual: max |T^T theta - s| [rad].
        singular_ratio: sigma_min / sigma_max of the equations' Jacobian at the solution.
        iterations: Newton steps in all.
        stages: continuation stages (1: a direct solve).
    """

    q: np.ndarray
    joint_angles: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    actuator_positions: np.ndarray
    loop_residual: float
    actuator_residual: float
    singular_ratio: float
    iterations: int
    stages: int

    @property
    def pose(self) -> np.ndarray:
        """``(6,)`` ``[px, py, pz, yaw, pitch, roll]``."""
        return transforms_to_poses(self.position, self.rotation[None])[0]


def near_grasp(
    hand: HandModel, near: object | None, conditions: Conditions
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint angles ``(m,)``, position ``(3,)`` and rotation ``(3, 3)`` of pose ``near``'s grasp.

    The home grasp when ``near`` is None; palm frame.

    Raises:
        UnreachablePose: the pose is outside the kinematic workspace.
    """
    pose = as_batch(home_pose(hand) if near is None else near, "near", (6,))
    position, rotation = poses_to_transforms(pose)
    ik = inverse_kinematics(
        hand, position, rotation, method=conditions.method, joint_limits=conditions.joint_limits
    )
    if not ik.reachable[0]:
        names = tuple(f.name for f in hand.fingers)
        failing = [names[k] for k in np.flatnonzero(ik.finger_status[0])]
        where = "the home grasp" if near is None else "the --near pose"
        raise UnreachablePose(failing, f"{where}: " + "; ".join(ik.failures(0, names)))
    return ik.joint_angles[0], position[0], rotation[0]


def anchored_at(hand: HandModel, pose: object, conditions: Conditions) -> HandModel:
    """The hand with its pads anchored at pose ``pose``'s grasp (itself without pads).

    A motion from that grasp keeps each pad's contact a point fixed on both bodies
    (:func:`.kinematics.pads.anchored_hand`). A start outside the kinematic workspace leaves
    the hand as it is: the motion then reports that itself.
    """
    if not np.any(hand.pads):
        return hand
    try:
        angles, position, rotation = near_grasp(hand, pose, conditions)
    except UnreachablePose:
        return hand
    return anchored_hand(hand, angles, position, rotation)


def start_loop(
    hand: HandModel, actuation, near: object | None, conditions: Conditions
) -> tuple[ClosedLoop, np.ndarray]:
    """The closed loop from pose ``near``'s grasp (home by default) and Pinocchio's q there.

    A hand with fingertip pads is anchored at that grasp (:func:`.kinematics.pads.anchored_hand`):
    each pad's contact stays a point fixed on both bodies as the object moves (no rolling), and
    ``loop.hand`` is that hand.

    Raises:
        UnreachablePose: the pose is outside the kinematic workspace.
    """
    angles, position, rotation = near_grasp(hand, near, conditions)
    loop = ClosedLoop(anchored_hand(hand, angles, position, rotation), actuation)
    return loop, loop.configuration(angles, position, rotation)


def _continue(loop: ClosedLoop, q: np.ndarray, start: np.ndarray, targets: np.ndarray):
    """Continuation from ``start`` (the coordinates of q) to ``targets``; None when it stalls."""
    done, share, iterations, stages = 0.0, 0.5, 0, 0
    while done < 1.0:
        share = min(share, 1.0 - done)
        last = done + share >= 1.0
        tolerance = None if last else STAGE_TOLERANCE
        goal = start + (done + share) * (targets - start)
        options = {} if tolerance is None else {"tolerance": tolerance}
        trial = loop.newton(q, goal, max_iterations=CONTINUATION_ITERATIONS, **options)
        iterations += trial.iterations
        stages += 1
        # An overdetermined system's intermediate targets need not be consistent: there a
        # least-squares point keeps the branch as well as a root does.
        if trial.converged or (not last and trial.stationary):
            q, done = trial.q, done + share
            share *= 2.0
        else:
            share *= 0.5
            if share < MIN_CONTINUATION_STEP:
                return None, trial, iterations, stages
    # polish the last stage to the full tolerance
    final = loop.newton(q, targets)
    return final if final.converged else None, final, iterations + final.iterations, stages


def _consistent(loop: ClosedLoop, candidates, targets: np.ndarray, rounding: float):
    """A closed loop whose coordinates are within rounding of inconsistent ``targets``, or None.

    With more actuators than the object's DoF, coordinates rounded to some digits (as printed)
    are no longer consistent. Some consistent set ``s*`` has ``|s* - s|_inf <= rounding``, so
    ``|s* - s|_2 <= sqrt(a) rounding``; the loop closed nearest the targets (least squares on
    the actuator rows, the loop rows held by a weight of :data:`LOOP_WEIGHT`) is no farther.
    """
    if rounding <= 0 or loop.equation_count <= loop.unknown_count:
        return None
    q = min(candidates, key=lambda r: float(np.linalg.norm(r.residual))).q
    weights = np.ones(loop.equation_count)
    weights[: loop.loop_rows] = LOOP_WEIGHT
    for _ in range(CONSISTENT_ITERATIONS):
        residual, jacobian = loop.evaluate(q, targets)
        step = -np.linalg.lstsq(weights[:, None] * jacobian, weights * residual, rcond=None)[0]
        q = loop.advance(q, step)
        if np.sqrt(step @ step) < STATIONARY_STEP:
            break
    residual, _ = loop.evaluate(q, targets)
    closed = loop.loop_gaps(residual).max() <= LOOP_TOLERANCE
    near = np.linalg.norm(residual[loop.loop_rows :]) <= np.sqrt(targets.size) * rounding
    if not (closed and near):
        return None
    result = loop.newton(q, targets, max_iterations=0)
    return NewtonResult(q, True, residual, result.iterations, result.singular_ratio, True)


def solve_loop(
    loop: ClosedLoop, actuator_positions: object, start: np.ndarray, rounding: float = 0.0
) -> LoopSolution:
    """The closed-loop configuration with these actuator coordinates, from configuration q.

    Args:
        loop: the closed chain and its actuation.
        actuator_positions: ``(a,)`` the coordinates ``s`` [rad].
        start: ``(nq,)`` Pinocchio's configuration to start from (a grasp, ideally a
            neighbouring one): the joint angles, then the object's free joint (palm frame).
        rounding: each coordinate is known only to within this [rad] (coordinates printed
            to some digits): where more actuators than the object's DoF make rounded
            coordinates inconsistent, a loop closed within it of them is the solution.

    Raises:
        ForwardFailure: no solution (Newton and the continuation stall, or an overdetermined
            system is inconsistent), or the Jacobian is singular where it ends.
    """
    targets = as_batch(actuator_positions, "actuators", (loop.actuation.count,))[0]
    result = loop.newton(start, targets, max_iterations=DIRECT_ITERATIONS)
    iterations, stages = result.iterations, 1
    if not result.converged:
        theta = start[loop.hand.q_indices]
        begin = actuator_coordinates(loop.actuation, theta)
        found, last, more, stages = _continue(loop, start, begin, targets)
        iterations += more
        if found is None:
            found = _consistent(loop, (result, last), targets, rounding)
        if found is None:
            _raise_failure(loop, last)
        result = found
    if result.singular_ratio < SINGULAR_RATIO:
        raise ForwardFailure(
            "singular Jacobian",
            f"the solution is not isolated (sigma_min / sigma_max = {result.singular_ratio:.1e}):"
            " a direct-kinematic singularity, where det J_a^T = 0",
        )
    joint_angles, position, rotation = loop.split(result.q)
    residual = result.residual
    return LoopSolution(
        q=result.q,
        joint_angles=joint_angles,
        position=position,
        rotation=rotation,
        actuator_positions=targets,
        loop_residual=float(loop.loop_gaps(residual).max()),
        actuator_residual=float(
            np.abs(actuator_coordinates(loop.actuation, joint_angles) - targets).max()
        ),
        singular_ratio=result.singular_ratio,
        iterations=iterations,
        stages=stages,
    )


def _raise_failure(loop: ClosedLoop, last: NewtonResult) -> None:
    size = float(np.abs(last.residual).max())
    if last.singular_ratio < 1e3 * SINGULAR_RATIO:
        raise ForwardFailure(
            "singular Jacobian",
            f"Newton stalls at a configuration where the loop and actuator equations are "
            f"singular (sigma_min / sigma_max = {last.singular_ratio:.1e}, residual "
            f"{size:.2e}): the actuator coordinates lie past a direct-kinematic singularity "
            "seen from the start",
        )
    overdetermined = loop.equation_count > loop.unknown_count
    raise ForwardFailure(
        "no solution",
        "no closed-loop configuration on the start's branch has these actuator coordinates "
        f"(residual {size:.2e} where Newton and the continuation stall)"
        + (
            "; with more actuators than the object's DoF they must be consistent"
            if overdetermined
            else ""
        ),
    )


@dataclass(frozen=True)
class ForwardResult:
    """The forward problem's solution with the statics of its grasp.

    Attributes:
        solution: the closed-loop configuration.
        actuator_names: ``(a,)``.
        statics: the statics of the grasp (one row).
        reasons: why the grasp is not feasible (empty when it is).
        conditions: what the statics were solved under.
    """

    solution: LoopSolution
    actuator_names: tuple[str, ...]
    statics: StaticsResult
    reasons: tuple[str, ...]
    conditions: Conditions

    @property
    def feasible(self) -> bool:
        """Inside the limits, in equilibrium with pulling cables, forces in their cones."""
        return not self.reasons


def forward(
    hand: HandModel,
    actuator_positions: object,
    near: object | None = None,
    conditions: Conditions | None = None,
    rounding: float = 0.0,
) -> ForwardResult:
    """The object pose, joint angles and statics for given actuator coordinates.

    Args:
        hand: the hand.
        actuator_positions: ``(a,)`` coordinates ``s = T^T theta`` of the conditions'
            actuation [rad] (for the paper's hand per finger theta_k1 and theta_k2 +
            r theta_k3).
        near: ``(6,)`` a pose whose grasp starts the solve and picks the branch; the home
            grasp when omitted.
        conditions: actuation, statics settings, IK method (defaults when omitted).
        rounding: each coordinate's precision [rad] (:func:`solve_loop`); 0: exact.

    Raises:
        ForwardFailure: no solution, or a singular Jacobian.
        UnreachablePose: ``near`` is outside the kinematic workspace.
        InvalidInput: not one coordinate per actuator.
    """
    refuse_structure(hand, "forward")
    conditions = (conditions or Conditions()).for_hand(hand)
    actuation = conditions.actuators(hand)
    values = np.asarray(actuator_positions, dtype=float).reshape(-1)
    if values.size != actuation.count:
        raise InvalidInput(
            "actuators",
            f"expected {actuation.count} coordinates ({', '.join(actuation.names)}), "
            f"got {values.size}",
        )
    loop, start = start_loop(hand, actuation, near, conditions)
    solution = solve_loop(loop, values, start, rounding)
    return forward_statics(loop.hand, solution, conditions)


def forward_statics(
    hand: HandModel, solution: LoopSolution, conditions: Conditions
) -> ForwardResult:
    """The statics of a solved configuration and why it is not feasible (resolved conditions)."""
    position, rotation = solution.position[None], solution.rotation[None]
    contacts = contact_points(hand, position, rotation)
    statics = grasp_statics(hand, solution.joint_angles[None], position, contacts, conditions)
    reasons = limit_reasons(hand, solution.joint_angles, contacts[0], conditions.joint_limits)
    reasons += statics_reasons(hand, statics, 0)
    names = conditions.actuators(hand).names
    return ForwardResult(solution, names, statics, tuple(reasons), conditions)
