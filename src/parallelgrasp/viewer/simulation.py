"""A simulated hold (:mod:`parallelgrasp.physics`) as configurations the page plays.

Each played configuration is a step's start: the hand and object where the step began, the
contact forces the NCP gave over the step (arrows, and the panel's table: normal force,
|F_t|/F_n, "inside" while the contact sticks strictly inside its cone), and a label with the
time and each contact's state and slip speed. The statics' efforts, cables and verdict stay
those of the grasp simulated.
"""

from __future__ import annotations

import dataclasses
import html

import numpy as np

from ..kinematics import euler_angles
from ..model import HandModel
from ..physics import STATES, HoldRun
from ..statics import PointContact, StaticsResult, in_cone
from .sequence import GraspSequence


def played_steps(steps: int, max_frames: int) -> np.ndarray:
    """``(K,)`` the steps played: every one, or ``max_frames`` evenly spread, the last kept."""
    if steps <= max_frames:
        return np.arange(steps)
    return np.unique(np.round(np.linspace(0, steps - 1, max_frames)).astype(int))


def simulation_frames(
    hand: HandModel, hold: HoldRun, statics: StaticsResult, row: int = 0, max_frames: int = 400
) -> tuple[GraspSequence, list[str]]:
    """The played configurations of a hold and their panel labels.

    Args:
        hand: the hand simulated.
        hold: the run.
        statics: the statics of the grasp simulated; ``row`` its row.
        row: the statics row.
        max_frames: most configurations played.
    """
    import pinocchio as pin

    steps = played_steps(hold.steps, max_frames)
    placements = [pin.XYZQUATToSE3(hold.object_poses[i]) for i in steps]
    positions = np.array([p.translation for p in placements])
    rotations = np.array([p.rotation for p in placements])
    forces = hold.palm_forces[steps]  # (K, n, 3)
    frames = hold.contact_frames[steps]
    normals = frames[..., :3, 2]
    normal = np.einsum("kni,kni->kn", forces, normals)
    tangential = np.linalg.norm(forces - normal[..., None] * normals, axis=2)
    local = hold.contact_forces[steps]
    repeated = statics.rows(np.full(len(steps), row))
    shown = dataclasses.replace(
        repeated,
        contact_wrenches=local[..., [2, 0, 1]],
        fingertip_forces=forces,
        contact_normals=normals,
        normal_forces=normal,
        tangential_forces=tangential,
        # the statics' one cone test, so a force on the edge is inside as they count it; the
        # engine's own state of each contact (stick, edge, slip, separate) is in the label
        in_friction_cone=in_cone(local[..., [2, 0, 1]], PointContact(), hold.friction),
    )
    sequence = GraspSequence(
        np.hstack([positions, euler_angles(rotations)]),
        positions,
        rotations,
        hold.joint_angles[steps],
        frames[..., :3, 3],
        shown,
        np.full(len(steps), -1),
    )
    return sequence, [_label(hold, i) for i in steps]


def _label(hold: HoldRun, step: int) -> str:
    """``t = 0.012 (step 13 of 100): finger1 stick, slip speed 1e-16; ...``."""
    speeds = hold.slip_speeds[step]
    states = ", ".join(
        f"{html.escape(name)} {STATES[int(state)]} (slip speed {speed:.2g})"
        for name, state, speed in zip(hold.finger_names, hold.states[step], speeds, strict=True)
    )
    return f"t = {step * hold.dt:.4g} (step {step + 1} of {hold.steps}): {states}"


def simulation_title(hold: HoldRun) -> str:
    """The panel's first line: what was simulated and its outcome."""
    slip = hold.first_slip
    if slip is not None:
        verb = "slides" if slip.kind == "slip" else "separates"
        outcome = f"{html.escape(slip.finger)} {verb} at t = {slip.time:.4g}; the run stops there"
    elif hold.sticks:
        outcome = "every contact sticks"
    else:
        outcome = "held, a force on its cone's edge"
    return (
        f"simulated hold, {hold.steps} steps of dt = {hold.dt:g} (frictional point contacts, "
        f"mu = {hold.friction:g}): {outcome}"
    )
