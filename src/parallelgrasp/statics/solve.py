"""Solve the statics of N grasps: build the grasp problem, pick its solver."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from .conic import solve_conic
from .contact import ContactModel, check_contact, hand_contact
from .load import PAPER_LOAD, Load
from .objectives import DEFAULT_OBJECTIVE, Objective
from .problem import GraspProblem, build_problem, check_screws
from .result import StaticsResult
from .springs import Design, hand_design
from .square import solve_square
from .transmission import Actuation, hand_actuation

SOLVERS = ("auto", "square", "conic")


def solve_problem(problem: GraspProblem, solver: str = "auto") -> StaticsResult:
    """Solve a grasp problem.

    Args:
        problem: the grasps.
        solver: ``"square"`` (eq. 6, needs a square problem with screws), ``"conic"`` (the
            general problem) or ``"auto"`` (square where it applies).
    """
    if solver not in SOLVERS:
        raise InvalidInput("solver", f"expected one of {', '.join(SOLVERS)}, got {solver!r}")
    if solver == "auto":
        solver = "square" if problem.is_square and problem.screws is not None else "conic"
    if solver == "square":
        return solve_square(problem)
    return solve_conic(problem)


def screw_jacobians(screws: np.ndarray, finger_count: int) -> np.ndarray:
    """``(N, n, 6, s)`` fingertip Jacobians of point-contact fingers from their screws.

    The force block of finger k is ``J_k^-T``, so ``J_k = (F_k)^-T``; the angular rows are
    unknown (zero) and unused by point contacts. NaN screws give NaN Jacobians.
    Screws exist only for a hand whose every finger has three joints (``m = 3 n``).
    """
    batch, _, m = screws.shape
    forces = screws[:, :3, :].reshape(batch, 3, finger_count, m // finger_count)
    forces = forces.transpose(0, 2, 1, 3)  # no -1 in the shapes: N = 0 must work too
    finite = np.all(np.isfinite(forces), axis=(2, 3))
    safe = np.where(finite[..., None, None], forces, np.eye(3))
    finite &= np.linalg.cond(safe) < 1e10  # a degenerate force block: no finger Jacobian
    safe = np.where(finite[..., None, None], safe, np.eye(3))
    linear = np.swapaxes(np.linalg.inv(safe), 2, 3)
    linear = np.where(finite[..., None, None], linear, np.nan)
    return np.concatenate([linear, np.zeros_like(linear)], axis=2)


def solve_statics(
    hand: HandModel,
    joint_angles: object,
    screws: np.ndarray | None,
    positions: object,
    contact_points: object,
    design: Design | None = None,
    load: Load = PAPER_LOAD,
    *,
    actuation: str | Actuation = "cable",
    contact: ContactModel | None = None,
    torque_limit: object = None,
    jacobians: np.ndarray | None = None,
    solver: str = "auto",
    objective: Objective = DEFAULT_OBJECTIVE,
) -> StaticsResult:
    """Statics of N grasps: efforts, joint torques, contact wrenches, cones.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` grasp joint angles [rad].
        screws: ``(N, 6, m)`` J^T (:func:`parallelgrasp.screws.screw_jacobian`), for the
            square fast path; None to use ``jacobians`` only.
        positions: ``(N, 3)`` object positions p, palm frame.
        contact_points: ``(N, n, 3)`` contact points c_k, palm frame.
        design: springs, ratio and mu; the model's own when omitted.
        load: the external wrench.
        actuation: ``"cable"`` (the model's transmissions), ``"full"`` (a motor a joint) or
            an :class:`.transmission.Actuation`.
        contact: the contact model; the hand's own (:func:`.contact.hand_contact`) when
            omitted.
        torque_limit: limit on |actuation torque|: a number for every actuator, or a
            sequence one an actuator; None for none.
        jacobians: ``(N, n, 6, s)`` fingertip Jacobians
            (:func:`parallelgrasp.screws.finger_jacobians`); derived from the screws for
            point contacts when omitted.
        solver: ``"auto"``, ``"square"`` or ``"conic"`` (:func:`solve_problem`).
        objective: the member of an indeterminate grasp's family to report
            (:mod:`.objectives`: ``MinTorque()``, ``MaxMargin()``, ``MinForce()``); the three
            coincide where the problem is square.
    """
    design = design or hand_design(hand)
    model = hand_contact(hand) if contact is None else check_contact(contact)
    check_screws(hand, len(np.atleast_2d(joint_angles)), screws)
    if jacobians is None:
        if screws is None or model.transmits_moment:
            raise InvalidInput(
                "jacobians",
                "a soft contact (or a call without screws) needs the fingertip Jacobians",
            )
        jacobians = screw_jacobians(np.asarray(screws, dtype=float), hand.finger_count)
    problem = build_problem(
        hand,
        joint_angles,
        jacobians,
        positions,
        contact_points,
        design,
        load,
        actuation
        if isinstance(actuation, Actuation)
        else hand_actuation(hand, actuation, design.ratio),
        model,
        torque_limit,
        screws,
        objective,
    )
    return solve_problem(problem, solver)
