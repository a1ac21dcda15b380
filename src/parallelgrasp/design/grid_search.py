"""The grid search of a design exploration: count every spring / ratio set on a sample.

Pure but for the checkpoint it is handed: no printing, no other files. For every ratio r the
sample's statics are solved once, affinely in the springs (:mod:`.affine`), and every spring
set is counted by the compiled loop (:mod:`.kernel`). The winner has the most feasible grasps,
ties going to the smallest overall torque (the sum of |actuation torques| over the feasible
grasps).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import HandModel
from ..statics import Design, Load, LoadBox, hand_design
from ..workspace import Grasps
from .affine import affine_solution, box_affine_statics
from .checkpoint import Checkpoint, write_checkpoint
from .grid import DesignGrid
from .kernel import count_feasible
from .space import RATIO
from .stable import StabilityRequirement, affine_stiffness
from .stable_kernel import count_stable


@dataclass(frozen=True)
class SearchOutcome:
    """The completed grid search.

    Attributes:
        state: the checkpoint state with every ratio done (counts, torques, seconds).
        best: the winner, its parameters (for the paper's hand ``K2 K3 delta2 delta3 r``),
            ``feasible_count`` and ``total_torque``.
    """

    state: Checkpoint
    best: dict[str, float]


def pick_best(counts: np.ndarray, torques: np.ndarray) -> tuple[int, ...]:
    """Grid index of the most feasible grasps, ties to the least overall torque (then first)."""
    top = counts == counts.max()
    return tuple(
        int(i) for i in np.unravel_index(np.argmin(np.where(top, torques, np.inf)), counts.shape)
    )


def search_grid(
    hand: HandModel,
    sample: Grasps,
    grid: DesignGrid,
    friction: float,
    load: Load,
    state: Checkpoint,
    save: str | os.PathLike[str] | None = None,
    workers: int | None = None,
    torque_limit: float | None = None,
    on_ratio: Callable[[], object] | None = None,
    load_box: LoadBox | None = None,
    stability: StabilityRequirement | None = None,
) -> Checkpoint:
    """Count every parameter set on the sample, ratio by ratio, checkpointing after each.

    Args:
        hand: the hand.
        sample: the sampled grasps.
        grid: the parameter values.
        friction: mu.
        load: the external wrench.
        state: the ratios done so far (not modified).
        save: write the state to this checkpoint after every ratio.
        workers: threads of the counting loop (default: one per CPU).
        torque_limit: per-actuator limit on |actuation torque|; None for none.
        on_ratio: called after every ratio counted (a progress bar's ``update``).
        load_box: count a grasp only if it holds every load of this box around ``load``.
        stability: count a grasp only if it is also stable under these actuator models.

    Returns:
        The completed state.
    """
    fixed = hand_design(hand, {"mu": friction})
    values = grid.values
    done, counts, torques = state.done.copy(), state.counts.copy(), state.torques.copy()
    seconds = state.seconds
    for index, ratio in enumerate(values[RATIO]):
        if done[index]:
            continue
        started = time.perf_counter()
        ratio_counts, ratio_torques = _count_ratio(
            hand, sample, grid, float(ratio), fixed, load, load_box, workers, torque_limit,
            stability,
        )  # fmt: skip
        counts[..., index] = ratio_counts.transpose(0, 2, 1, 3)
        torques[..., index] = ratio_torques.transpose(0, 2, 1, 3)
        done[index] = True
        seconds += time.perf_counter() - started
        if save is not None:
            write_checkpoint(save, Checkpoint(state.identity, done, counts, torques, seconds))
        if on_ratio is not None:
            on_ratio()
    return Checkpoint(state.identity, done, counts, torques, seconds)


def _count_ratio(
    hand: HandModel,
    sample: Grasps,
    grid: DesignGrid,
    ratio: float,
    fixed: Design,
    load: Load,
    load_box: LoadBox | None,
    workers: int | None,
    torque_limit: float | None,
    stability: StabilityRequirement | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Counts and torques ``(K_a, delta_a, K_b, delta_b)`` of every spring set at one ratio."""
    values, space = grid.values, grid.space
    (first_k, second_k), (first_rest, second_rest) = space.stiffness_names, space.rest_names
    springs = (values[first_k], values[first_rest], values[second_k], values[second_rest])
    args = (hand, sample.joint_angles, sample.screws, sample.positions, sample.contact_points)
    if stability is not None:
        affine = affine_solution(
            *args, ratio, load, fixed, space.spring_joints, jacobians=sample.jacobians
        )
        arms = sample.contact_points[:1] - sample.positions[:1, None, :]
        scale = float(np.linalg.norm(arms, axis=2).max(initial=1.0))
        stiffness = affine_stiffness(affine, stability.models, scale)
        return count_stable(affine.statics(), stiffness, *springs, workers, torque_limit)
    affine, *vertices = box_affine_statics(*args, ratio, load, fixed, load_box, space.spring_joints)
    return count_feasible(affine, *springs, workers, torque_limit, vertices)


def search_designs(
    hand: HandModel,
    sample: Grasps,
    grid: DesignGrid,
    friction: float,
    load: Load,
    torque_limit: float | None,
    state: Checkpoint,
    *,
    save: str | os.PathLike[str] | None = None,
    workers: int | None = None,
    on_ratio: Callable[[], object] | None = None,
    load_box: LoadBox | None = None,
    stability: StabilityRequirement | None = None,
) -> SearchOutcome:
    """Count every parameter set of ``grid`` on the sampled grasps and pick the winner.

    Args:
        hand: the hand.
        sample: the sampled grasps (:func:`parallelgrasp.design.sample.sample_grasps`).
        grid: the parameter values.
        friction: mu.
        load: the external wrench, with the point its moment is taken about.
        torque_limit: per-actuator limit on |actuation torque|; None for none.
        state: the ratios done so far (a fresh state or a resumed checkpoint).
        save: the checkpoint to write after every ratio; no other file is written.
        workers: threads of the counting loop (default: one per CPU); results do not depend
            on it.
        on_ratio: called after every ratio counted.
        load_box: count a grasp only if it holds every load of this box around ``load``.
        stability: count a grasp only if it is also stable under these actuator models.
    """
    state = search_grid(
        hand, sample, grid, friction, load, state, save, workers, torque_limit, on_ratio,
        load_box, stability,
    )  # fmt: skip
    index = pick_best(state.counts, state.torques)
    best = grid.point(index)
    best.update(feasible_count=int(state.counts[index]), total_torque=float(state.torques[index]))
    return SearchOutcome(state, best)
