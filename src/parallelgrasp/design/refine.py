"""Continuous refinement of the grid winner (``--refine``).

A bounded Nelder-Mead search (scipy) over the parameters whose range is not a single value,
started from the grid winner with a simplex one grid step wide. The objective ranks like the
grid search: more feasible grasps of the sample first, then less overall torque
(``-count + 0.5 t / (t + t0)``, whose torque term stays below one grasp).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..model import HandModel
from ..statics import Load, LoadBox, hand_design
from ..workspace import Grasps
from .affine import box_affine_statics, evaluate_box
from .grid import DesignGrid
from .space import RATIO, DesignSpace

MAX_EVALUATIONS = 300


def sample_score(
    hand: HandModel,
    sample: Grasps,
    parameters: dict[str, float],
    space: DesignSpace,
    friction: float,
    load: Load,
    torque_limit: float | None = None,
    load_box: LoadBox | None = None,
) -> tuple[int, float]:
    """Feasible grasps of the sample and their overall torque under one parameter set."""
    fixed = hand_design(hand, {"mu": friction})
    affines = box_affine_statics(
        hand,
        sample.joint_angles,
        sample.screws,
        sample.positions,
        sample.contact_points,
        parameters[RATIO],
        load,
        fixed,
        load_box,
        space.spring_joints,
    )
    sets = space.spring_values(parameters)[None, :]
    feasible, _, torque = evaluate_box(affines, sets, torque_limit)
    feasible = feasible[:, 0]
    return int(feasible.sum()), float(torque[feasible, 0].sum())


def refine_design(
    hand: HandModel,
    sample: Grasps,
    grid: DesignGrid,
    best: dict[str, float],
    friction: float,
    load: Load,
    whole_percent: Callable[[dict[str, float]], float],
    grid_percent: float,
    torque_limit: float | None = None,
    max_evaluations: int = MAX_EVALUATIONS,
    load_box: LoadBox | None = None,
) -> dict[str, object]:
    """Refine ``best`` inside the grid's ranges; return the refined set and what it gained.

    Args:
        hand: the hand.
        sample: the sampled grasps the grid search counted.
        grid: the grid searched (its ranges bound the refinement).
        best: the grid winner (its parameters and ``feasible_count``).
        whole_percent: maps a parameter set to its feasible percentage on the whole slice.
        friction: mu.
        load: the external wrench.
        grid_percent: the grid winner's percentage on the whole slice.
        torque_limit: per-actuator limit on |actuation torque|; None for none.
        max_evaluations: objective evaluations allowed.
        load_box: a grasp counts only if it holds every load of this box.
    """
    bounds = grid.bounds()
    free = [name for name in grid.names if bounds[name][0] < bounds[name][1]]
    start = {name: float(best[name]) for name in grid.names}
    if not free:
        return {
            "parameters": start,
            "feasible_count": int(best["feasible_count"]),
            "total_torque": float(best["total_torque"]),
            "sample_gain": 0,
            "best_percent": grid_percent,
            "gain_points": 0.0,
            "evaluations": 0,
        }

    def score(parameters: dict[str, float]) -> tuple[int, float]:
        return sample_score(
            hand, sample, parameters, grid.space, friction, load, torque_limit, load_box
        )

    refined, evaluations = _nelder_mead(
        score, grid, bounds, free, start, float(best["total_torque"]), max_evaluations
    )
    count, torque = score(refined)
    if (count, -torque) < (int(best["feasible_count"]), -float(best["total_torque"])):
        refined, count, torque = start, int(best["feasible_count"]), float(best["total_torque"])
    percent = whole_percent(refined)
    return {
        "parameters": refined,
        "feasible_count": count,
        "total_torque": torque,
        "sample_gain": count - int(best["feasible_count"]),
        "best_percent": percent,
        "gain_points": percent - grid_percent,
        "evaluations": evaluations,
    }


def _nelder_mead(
    score: Callable[[dict[str, float]], tuple[int, float]],
    grid: DesignGrid,
    bounds: dict[str, tuple[float, float]],
    free: list[str],
    start: dict[str, float],
    start_torque: float,
    max_evaluations: int,
) -> tuple[dict[str, float], int]:
    """Minimise the ranking objective over the ``free`` parameters from ``start``.

    Args:
        score: a parameter set's feasible count and overall torque on the sample.
        grid: the grid searched (its steps size the initial simplex).
        bounds: ``LO, HI`` per parameter; a value outside is clipped.
        free: the parameters searched (the others keep their ``start`` value).
        start: the grid winner's parameters.
        start_torque: its overall torque (scales the objective's torque term).
        max_evaluations: objective evaluations allowed.

    Returns:
        The parameter set found (clipped to ``bounds``) and the evaluations made.
    """
    from scipy.optimize import minimize

    reference = max(start_torque, 1e-12)

    def parameters_of(x: np.ndarray) -> dict[str, float]:
        out = dict(start)
        for name, value in zip(free, x, strict=True):
            lo, hi = bounds[name]
            out[name] = float(np.clip(value, lo, hi))
        return out

    def objective(x: np.ndarray) -> float:
        count, torque = score(parameters_of(x))
        return -count + 0.5 * torque / (torque + reference)

    x0 = np.array([start[name] for name in free])
    found = minimize(
        objective,
        x0,
        method="Nelder-Mead",
        bounds=[bounds[name] for name in free],
        options={
            "initial_simplex": _initial_simplex(grid, bounds, free, x0),
            "maxfev": int(max_evaluations),
        },
    )
    return parameters_of(found.x), int(found.nfev)


def _initial_simplex(
    grid: DesignGrid, bounds: dict[str, tuple[float, float]], free: list[str], x0: np.ndarray
) -> np.ndarray:
    """``(k + 1, k)`` ``x0`` and, per free parameter, ``x0`` one grid step along it.

    The step goes up, or down where up leaves the bounds, and is clipped to them.
    """
    simplex = [x0]
    for axis, name in enumerate(free):
        values = grid.values[name]
        step = (values[-1] - values[0]) / max(len(values) - 1, 1)
        vertex = x0.copy()
        lo, hi = bounds[name]
        vertex[axis] = x0[axis] + step if x0[axis] + step <= hi else x0[axis] - step
        vertex[axis] = np.clip(vertex[axis], lo, hi)
        simplex.append(vertex)
    return np.array(simplex)
