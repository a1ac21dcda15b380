"""The grasp's fastest motion, and whether a time step resolves it.

The linearised grasp (its stiffness on the free motions and its inertia through the loop,
:func:`parallelgrasp.dynamics.grasp_modes`) moves with natural frequencies omega and
departure rates s. The semi-implicit Euler step is stable for ``omega dt < 2`` only and
follows a departure ``exp(s t)`` to a fraction ``s dt / 2`` a step: a step with
``dt max(omega, s)`` above :data:`MAX_STEP_FRACTION` does not resolve the motion, and the
run it gives (contact forces, slips) is not the grasp's. The stiffness exists for hands of
three joints a finger; elsewhere nothing is said.
"""

from __future__ import annotations

import numpy as np

from ..dynamics import grasp_modes, reflected_inertia
from ..errors import InvalidInput, ParallelGraspError
from ..model import HandModel
from ..statics import StaticsResult
from ..stiffness import actuator_models, grasp_stability

MAX_STEP_FRACTION = 0.2  # dt x the fastest rate: 20 steps a radian of the fastest oscillation


def force_source_stability(statics: StaticsResult, row: int = 0):
    """The stiffness of a grasp with its actuators as force sources, None where it has none.

    The actuators hold their efforts, as in the simulation; None for a hand the stiffness does
    not treat (not three joints a finger) or a grasp without a finite stiffness.

    Args:
        statics: the solved grasps.
        row: the grasp's row of ``statics``.

    Returns:
        The :class:`~parallelgrasp.stiffness.GraspStability` of that one grasp, or None.
    """
    try:
        stability = grasp_stability(statics.rows(np.array([row])),
                                    actuator_models(None, statics.actuation))  # fmt: skip
    except ParallelGraspError:
        return None
    if not np.isfinite(stability.stiffness_matrix[0]).all():
        return None
    return stability


def fastest_rate(
    hand: HandModel, statics: StaticsResult, joint_angles: object, rotation: object, row: int = 0
) -> float | None:
    """The largest natural frequency or departure rate [1 / time], None where unknown.

    The actuators are force sources (the efforts held), as in the simulation.

    Args:
        hand: the hand.
        statics: the solved grasps.
        joint_angles: ``(m,)`` the grasp's joint angles [rad].
        rotation: ``(3, 3)`` the object's orientation, palm from object.
        row: the grasp's row of ``statics``.
    """
    stability = force_source_stability(statics, row)
    if stability is None:
        return None
    try:
        position = statics.problem.positions[row]
        inertia = reflected_inertia(hand, joint_angles, position, rotation)
        modes = grasp_modes(stability, 0, inertia)
    except ParallelGraspError:  # a hand the loop's inertia does not treat
        return None
    rates = np.r_[modes.frequencies, modes.rates]
    rates = rates[np.isfinite(rates)]
    return float(rates.max()) if rates.size else None


def check_time_step(dt: float, rate: float | None) -> None:
    """Refuse a step that does not resolve the grasp's fastest motion ``rate`` [1 / time].

    Raises:
        InvalidInput: ``dt rate > MAX_STEP_FRACTION``, naming the largest step that does.
    """
    if rate is None or dt * rate <= MAX_STEP_FRACTION:
        return
    raise InvalidInput(
        "--dt",
        f"{dt:g} does not resolve the grasp's fastest motion (rate {rate:.4g} per unit time): "
        f"the time stepping would not converge to the grasp's motion; give --dt at most "
        f"{MAX_STEP_FRACTION / rate:.3g}",
    )
