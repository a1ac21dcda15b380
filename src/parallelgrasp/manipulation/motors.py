"""Workspaces swept by the motors: the object settled over a grid of actuator inputs.

Each input of the grid is settled from its neighbour's answer (the grid walked in a snake
order, so consecutive inputs differ in one axis by one step), which is what makes a sweep
cheap; a point with no equilibrium is recorded as such and the walk continues from the last
answer found.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel
from ..statics import Actuation, Design, Load
from ..stiffness import ActuatorModel
from .settle import NEIGHBOUR_ITERATIONS, NoEquilibrium, Settled, settle, settle_once

MAX_POINTS = 100_000  # a sweep of more settles is a typo in N (each is a few ms)


@dataclass(frozen=True)
class MotorSweep:
    """The settled grasps of a grid of inputs.

    Attributes:
        names: the swept actuators; values: their grid values, one array each; columns:
            their indices among the actuators.
        inputs: ``(G, a)`` every actuator's input at each grid point (grid order).
        poses: ``(G, 6)`` PX PY PZ YAW PITCH ROLL where settled, NaN where not.
        efforts: ``(G, a)`` the actuators' efforts there.
        settled, feasible, stable: ``(G,)``.
        actuator_model: one word an actuator.
    """

    names: tuple[str, ...]
    values: tuple[np.ndarray, ...]
    columns: tuple[int, ...]
    inputs: np.ndarray
    poses: np.ndarray
    efforts: np.ndarray
    settled: np.ndarray
    feasible: np.ndarray
    stable: np.ndarray
    actuator_model: tuple[str, ...]

    def summary(self) -> dict[str, object]:
        """Counts, for JSON and text."""
        return {
            "swept": {n: v for n, v in zip(self.names, self.values, strict=True)},
            "point_count": len(self.settled),
            "settled_count": int(self.settled.sum()),
            "feasible_count": int(self.feasible.sum()),
            "stable_count": int((self.stable & self.feasible).sum()),
            "actuator_model": list(self.actuator_model),
        }


def snake_order(shape: Sequence[int]) -> list[tuple[int, ...]]:
    """Every index of a grid, consecutive ones a step apart along one axis."""
    if len(shape) == 1:
        return [(i,) for i in range(shape[0])]
    order = []
    for i in range(shape[0]):
        inner = snake_order(shape[1:])
        order += [(i, *rest) for rest in (inner if i % 2 == 0 else inner[::-1])]
    return order


def sweep_motors(
    hand: HandModel,
    inputs: object,
    models: Sequence[ActuatorModel],
    sweeps: Mapping[str, np.ndarray],
    start: tuple[np.ndarray, np.ndarray],
    design: Design,
    load: Load,
    actuation: Actuation,
    method: str = "auto",
) -> MotorSweep:
    """Settle the object at every point of a grid of inputs, each from its neighbour.

    Args:
        hand: the hand (as :func:`.settle.settle` takes it).
        inputs: ``(a,)`` every actuator's input; the swept ones are replaced by the grid's.
        models: one actuator model an actuator.
        sweeps: actuator name -> its grid values.
        start: the first point's start pose ``(position, rotation)``.
        design: springs and ratio.
        load: the external load.
        actuation: the actuators.
        method: the IK closing the loop.

    Raises:
        InvalidInput: an unknown actuator, or too many points.
    """
    base = np.array(inputs, dtype=float)
    names = tuple(sweeps)
    columns = [_column(actuation, name) for name in names]
    values = tuple(np.asarray(sweeps[name], dtype=float) for name in names)
    shape = tuple(len(v) for v in values)
    count = int(np.prod(shape))
    if count > MAX_POINTS:
        raise InvalidInput("--sweep", f"{count:,} points; at most {MAX_POINTS:,} settles a sweep")
    flat = {index: k for k, index in enumerate(itertools.product(*map(range, shape)))}
    grid = np.tile(base, (count, 1))
    poses = np.full((count, 6), np.nan)
    efforts = np.full((count, actuation.count), np.nan)
    settled, feasible, stable = (np.zeros(count, dtype=bool) for _ in range(3))
    previous: Settled | tuple = start
    for index in snake_order(shape):
        k = flat[index]
        for column, axis_values, i in zip(columns, values, index, strict=True):
            grid[k, column] = axis_values[i]
        try:
            if isinstance(previous, tuple):  # the first point: continued from the start
                answer = settle(hand, grid[k], models, previous, design, load, actuation, method)
            else:  # a neighbour's answer: Newton alone, a few steps
                answer = settle_once(hand, grid[k], models, previous, design, load, actuation,
                                     method, max_iterations=NEIGHBOUR_ITERATIONS)  # fmt: skip
        except NoEquilibrium:
            continue
        statics = answer.statics()
        poses[k], efforts[k], settled[k] = answer.pose, answer.efforts, True
        feasible[k] = statics.feasible[0]
        stable[k] = answer.stability().stable
        previous = answer
    described = tuple(m.describe() for m in models)
    return MotorSweep(
        names, values, tuple(columns), grid, poses, efforts, settled, feasible, stable, described
    )


def _column(actuation: Actuation, name: str) -> int:
    if name not in actuation.names:
        raise InvalidInput(
            "--sweep", f"unknown actuator {name!r}; the actuators: {', '.join(actuation.names)}"
        )
    return actuation.names.index(name)
