"""The maps' feasibility confirmed by the engine: the first step of sampled grasps.

A grasp the statics call feasible is in equilibrium with every contact force inside its cone;
one infeasible by friction alone (solved, not singular, every cable pulling, every torque
within its limit) needs a force outside a cone. At the first step from rest the NCP's
sticking solution is the statics' own forces (the unique ones where the problem is square), so
the engine should stick exactly at the first and slide at the second. Near the cone's edge
the two answers may part by the solver's tolerance: the agreement is counted among grasps
whose friction margin is farther than a threshold from 0, and every disagreement is listed
with its margin. A sample whose solver does not converge is counted as unconverged, neither
agreeing nor disagreeing.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..errors import SolverFailure
from ..model import HandModel
from ..statics import Design, StaticsResult, friction_margin
from .hold import simulate_hold

AGREEMENT_THRESHOLD = 1e-6  # |friction margin| beyond which engine and statics must agree


def friction_only_infeasible(statics: StaticsResult) -> np.ndarray:
    """``(N,)`` boolean, per grasp: infeasible by friction alone (the statics' ``friction_blocks``).

    Solved, not singular, every cable pulling, within the torque limit, and some contact force
    outside its cone.
    """
    return statics.friction_blocks


def sample_rows(mask: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """``(min(count, mask.sum()),)`` rows where ``mask`` holds, drawn without replacement.

    Args:
        mask: ``(N,)`` the grasps (e.g. of a slice) to draw from.
        count: the most rows drawn.
        rng: the random generator.
    """
    rows = np.flatnonzero(mask)
    if len(rows) <= count:
        return rows
    return np.sort(rng.choice(rows, size=count, replace=False))


@dataclass(frozen=True)
class FirstStepCheck:
    """The engine's first step at sampled grasps beside the statics' verdict.

    The ``(S,)`` arrays hold one entry per grasp simulated; ``rows`` are their indices into the
    statics' grasps.

    Attributes:
        rows: ``(S,)`` the statics rows simulated.
        expected_stick: ``(S,)`` the statics call the grasp feasible (else: infeasible by
            friction alone).
        sticks: ``(S,)`` every contact stuck at the first step.
        margins: ``(S,)`` the statics' friction margin (min over contacts, signed).
        force_differences: ``(S,)`` ``max |f_sim - f_statics| / max |f_statics|``.
        seconds: ``(S,)`` wall time of each first step (the model's contacts built included).
        dt: the step.
        slip_speeds: ``(S,)`` the largest tangential contact speed after the first step.
        converged: ``(S,)`` the NCP solver converged at the first step (else ``sticks`` is
            False and the difference and speed are NaN).
    """

    rows: np.ndarray
    expected_stick: np.ndarray
    sticks: np.ndarray
    margins: np.ndarray
    force_differences: np.ndarray
    seconds: np.ndarray
    dt: float
    slip_speeds: np.ndarray
    converged: np.ndarray

    @property
    def agrees(self) -> np.ndarray:
        """``(S,)`` converged, and feasible and sticks, or infeasible and slides."""
        return self.converged & (self.sticks == self.expected_stick)

    @property
    def disagrees(self) -> np.ndarray:
        """``(S,)`` converged, and feasible and slides, or infeasible and sticks."""
        return self.converged & (self.sticks != self.expected_stick)

    def max_force_difference(self) -> float | None:
        """The largest first-step force difference over converged feasible samples."""
        rows = self.expected_stick & self.converged
        return float(self.force_differences[rows].max()) if rows.any() else None

    def far(self, threshold: float = AGREEMENT_THRESHOLD) -> np.ndarray:
        """``(S,)`` the friction margin is farther than ``threshold`` from 0."""
        return np.abs(self.margins) > threshold

    def agreement(self, expected: bool, threshold: float = AGREEMENT_THRESHOLD) -> dict:
        """Counts of one class (feasible: ``expected`` True): all, and those far from the edge."""
        own = self.expected_stick == expected
        far = own & self.far(threshold)
        return {
            "sampled": int(own.sum()),
            "agree": int((own & self.agrees).sum()),
            "unconverged": int((own & ~self.converged).sum()),
            "far_from_edge": int(far.sum()),
            "far_agree": int((far & self.agrees).sum()),
            "far_agreement": float((far & self.agrees).sum() / far.sum()) if far.any() else None,
        }


def confirm_first_steps(
    hand: HandModel,
    statics: StaticsResult,
    design: Design,
    joint_angles: np.ndarray,
    rotations: np.ndarray,
    rows: np.ndarray,
    expected_stick: np.ndarray,
    dt: float = 1e-3,
) -> FirstStepCheck:
    """Simulate the first step of each row and compare with the statics.

    Args:
        hand: the hand.
        statics: the statics of the grasps (point contacts).
        design: the springs the statics were solved with.
        joint_angles: ``(N, m)`` every grasp's joint angles [rad] (rows of ``statics``).
        rotations: ``(N, 3, 3)`` every grasp's object orientation, palm from object.
        rows: ``(S,)`` the rows to simulate.
        expected_stick: ``(S,)`` the statics' verdict of each (feasible).
        dt: the step.

    Returns:
        The check; a sample whose solver did not converge is marked so, not raised.
    """
    rows = np.asarray(rows, dtype=int)
    sticks = np.zeros(len(rows), dtype=bool)
    differences = np.full(len(rows), np.nan)
    seconds = np.zeros(len(rows))
    speeds = np.full(len(rows), np.nan)
    converged = np.ones(len(rows), dtype=bool)
    for i, row in enumerate(rows):
        start = time.perf_counter()
        try:
            hold = simulate_hold(hand, statics, design, joint_angles[row], rotations[row], dt,
                                 dt, row=int(row))  # fmt: skip
        except SolverFailure:
            converged[i] = False
            continue
        finally:
            seconds[i] = time.perf_counter() - start
        sticks[i] = hold.sticks
        differences[i] = hold.first_step_difference()
        speeds[i] = hold.max_slip_speed
    margins = friction_margin(statics.contact_wrenches[rows], statics.contact_model,
                              statics.friction)  # fmt: skip
    return FirstStepCheck(rows, np.asarray(expected_stick, dtype=bool), sticks, margins,
                          differences, seconds, float(dt), speeds, converged)  # fmt: skip


def confirm_sampled(
    hand: HandModel,
    statics: StaticsResult,
    design: Design,
    joint_angles: np.ndarray,
    rotations: np.ndarray,
    count: int,
    seed: int = 0,
    dt: float = 1e-3,
) -> FirstStepCheck:
    """The first step of ``count`` feasible grasps and ``count`` infeasible by friction alone.

    Args:
        hand: the hand.
        statics: the statics of N grasps (point contacts).
        design: the springs the statics were solved with.
        joint_angles: ``(N, m)`` [rad]; ``rotations`` ``(N, 3, 3)``, palm from object.
        rotations: ``(N, 3, 3)`` object orientations, palm from object.
        count: grasps drawn from each class (fewer where a class has fewer).
        seed: of the draw (``numpy.random.default_rng``).
        dt: the step.
    """
    rng = np.random.default_rng(seed)
    feasible = sample_rows(statics.feasible, count, rng)
    infeasible = sample_rows(friction_only_infeasible(statics), count, rng)
    rows = np.r_[feasible, infeasible].astype(int)
    expected = np.r_[np.ones(len(feasible), bool), np.zeros(len(infeasible), bool)]
    return confirm_first_steps(hand, statics, design, joint_angles, rotations, rows, expected, dt)
