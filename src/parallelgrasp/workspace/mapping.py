"""Mapping a slice: the IK, the statics of every reachable grasp and the load box."""

from __future__ import annotations

import time

import numpy as np

from ..kinematics import (
    resolve_method,
)
from ..model import HandModel
from ..statics import (
    DEFAULT_OBJECTIVE,
    PAPER_LOAD,
    ContactModel,
    Design,
    Load,
    LoadBox,
    Objective,
    RobustFeasibility,
    StaticsResult,
    hand_design,
    robust_feasibility,
)
from ..stiffness import actuator_models, grasp_stability
from .grasps import WARM_MINIMUM, Grasps, reachable_grasps
from .result import WorkspaceResult
from .slices import WorkspaceSlice


def map_workspace(
    hand: HandModel,
    workspace_slice: WorkspaceSlice,
    design: Design | None = None,
    load: Load = PAPER_LOAD,
    method: str = "closed_form",
    grasps: Grasps | None = None,
    joint_limits: bool = True,
    actuation: str = "cable",
    torque_limit: float | None = None,
    contact: ContactModel | None = None,
    load_box: LoadBox | None = None,
    actuator_model: object = None,
    objective: Objective = DEFAULT_OBJECTIVE,
) -> WorkspaceResult:
    """Kinematic and feasible workspace of a slice.

    Args:
        hand: the hand.
        workspace_slice: the pose grid.
        design: springs, ratio, mu (the model's when omitted).
        load: external wrench.
        method: ``"closed_form"`` (eqs. 9-12), ``"pinocchio"`` (numeric IK, frame Jacobians)
            or ``"auto"`` (the closed form where the hand has one); the result holds the
            resolved name.
        grasps: reachable grasps of this slice computed before (re-used, e.g. across designs).
        joint_limits: the kinematic workspace respects the model's joint limits; ``False`` is
            the paper's definition (every real IK solution in the assembly mode).
        actuation: ``"cable"`` (the model's transmissions) or ``"full"`` (a motor a joint).
        torque_limit: per-actuator limit on |actuation torque| [torque]; None for none.
        contact: the contact model (the hand's own when omitted).
        load_box: half-widths around ``load`` (in its reading); a grasp is feasible only if
            it holds every load of the box (:func:`parallelgrasp.statics.robust_feasibility`).
        actuator_model: what the actuators do when the object moves
            (:func:`parallelgrasp.stiffness.actuator_models`: a word, a comma list, models);
            given, the feasible grasps' stability is computed (``stable``, ``stability``).
        objective: which member of an indeterminate grasp's family the statics report
            (:mod:`parallelgrasp.statics.objectives`).
    """
    started = time.perf_counter()
    method = resolve_method(hand, method)
    design = design or hand_design(hand)
    if grasps is None:
        grasps = _slice_grasps(hand, workspace_slice, method, joint_limits)
    statics = grasps.statics(
        hand,
        design,
        load,
        actuation=actuation,
        contact=contact,
        torque_limit=torque_limit,
        objective=objective,
    )
    robust = None if load_box is None else robust_feasibility(statics, load_box)
    kinematic, nominal, feasible, singular, torque = _on_slice(
        workspace_slice.sample_count, grasps.indices, statics, robust
    )
    stability = _stability(
        statics, feasible[grasps.indices], grasps.indices, actuator_model, feasible
    )
    return WorkspaceResult(
        workspace_slice,
        kinematic,
        feasible,
        singular,
        torque,
        grasps,
        statics,
        design,
        load,
        method,
        joint_limits,
        time.perf_counter() - started,
        robust,
        nominal,
        *stability,
    )


def _stability(statics, held, indices, actuator_model, feasible):
    """The feasible grasps' stability, the slice's stable mask and their slice indices."""
    if actuator_model is None:
        return None, None, None
    rows = np.flatnonzero(held)
    stability = grasp_stability(
        statics.rows(rows), actuator_models(actuator_model, statics.actuation)
    )
    stable = np.zeros(len(feasible), dtype=bool)
    stable[indices[rows]] = stability.stable
    return stability, stable, indices[rows]


def _slice_grasps(
    hand: HandModel, workspace_slice: WorkspaceSlice, method: str, joint_limits: bool
) -> Grasps:
    """The slice's reachable grasps, warm-started along the grid when the slice is large."""
    # Warm starts pay once the waves are large; a small grid is solved cold at once.
    large = workspace_slice.sample_count >= WARM_MINIMUM
    _, grasps = reachable_grasps(
        hand, workspace_slice.poses, method, joint_limits,
        workspace_slice.grid_shape if large else None,
    )  # fmt: skip
    return grasps


def _on_slice(
    count: int,
    indices: np.ndarray,
    statics: StaticsResult,
    robust: RobustFeasibility | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The reachable grasps' statics spread over the slice's ``count`` samples.

    Returns:
        ``(count,)`` each: kinematic, nominal feasible, feasible (every load of the box when
        ``robust`` is given, else the nominal), singular, and the largest |actuation torque|
        (NaN where unreachable).
    """
    kinematic = np.zeros(count, dtype=bool)
    kinematic[indices] = True
    nominal = np.zeros(count, dtype=bool)
    nominal[indices] = statics.feasible
    feasible = nominal.copy()
    if robust is not None:
        feasible[indices] = robust.feasible
    singular = np.zeros(count, dtype=bool)
    singular[indices] = statics.singular
    torque = np.full(count, np.nan)
    torque[indices] = statics.max_actuation_torque
    return kinematic, nominal, feasible, singular, torque
