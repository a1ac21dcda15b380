"""The design exploration of Sec. III.B: search the spring / ratio grid on a sample of a slice.

For every ratio r of the grid the sample's statics are solved once, affinely in the springs
(:mod:`.affine`), and every spring set is counted by the compiled loop (:mod:`.kernel`). The
winner has the most feasible grasps, ties going to the smallest overall torque (the sum of
|actuation torques| over the feasible grasps). The winner and the paper's sets (14)-(16) are
then mapped on the whole slice with :func:`parallelgrasp.workspace.map_workspace`. A torque
limit (per actuator) is honoured by every step: the counts, the whole-slice maps, the
refinement and the checkpoint's identity.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from ..actuation import check_torque_limit
from ..jsonio import jsonable
from ..kinematics import resolve_method
from ..model import HandModel
from ..statics import PAPER_LOAD, Load, hand_design
from ..workspace import Grasps, WorkspaceSlice, make_slice, map_workspace, reachable_grasps
from .affine import affine_statics
from .checkpoint import (
    Checkpoint,
    check_checkpoint_path,
    digest,
    read_checkpoint,
    write_checkpoint,
)
from .grid import PAPER_DESIGNS, PARAMETERS, DesignGrid, design_grid
from .kernel import count_feasible
from .sample import DEFAULT_STRIDE, sample_grasps


@dataclass(frozen=True)
class ExplorationResult:
    """Outcome of a design search.

    Attributes:
        slice_name: ``"orientation"`` or ``"position"``.
        grid: the parameter values searched.
        sample: ``"whole"`` or ``"third"``; ``stride`` the sub-lattice step.
        sample_count: grasps in the sample.
        seconds: wall time of the grid search (summed over resumed runs).
        feasible_counts: ``grid.shape`` feasible grasps of the sample per parameter set.
        total_torques: ``grid.shape`` sum over those grasps of sum |actuation torques|.
        best: the winner, ``K2 K3 delta2 delta3 r feasible_count total_torque``.
        baseline_percent: eq. (14)'s feasible percentage of the whole slice.
        best_percent: the winner's.
        paper_parameter_percents: ``eq14``, ``eq15``, ``eq16`` on the whole slice.
        whole_kinematic_count: grasps in the whole slice's kinematic workspace.
        load, friction, method, joint_limits: what was used.
        torque_limit: the per-actuator limit on |actuation torque|, ``None`` for none.
        refined: the continuous refinement's outcome (``--refine``), else ``None``.
    """

    slice_name: str
    grid: DesignGrid
    sample: str
    stride: int
    sample_count: int
    seconds: float
    feasible_counts: np.ndarray
    total_torques: np.ndarray
    best: dict[str, float]
    baseline_percent: float
    best_percent: float
    paper_parameter_percents: dict[str, float]
    whole_kinematic_count: int
    load: Load
    friction: float
    method: str
    joint_limits: bool
    refined: dict[str, object] | None = field(default=None)
    torque_limit: float | None = None

    @property
    def evaluations(self) -> int:
        """Parameter sets x sampled grasps."""
        return self.grid.parameter_sets * self.sample_count

    @property
    def evaluations_per_second(self) -> float:
        """Evaluations over the search's wall time."""
        return self.evaluations / self.seconds if self.seconds > 0 else float("inf")

    @property
    def gain_percent(self) -> float:
        """``100 (best / baseline - 1)``; NaN (JSON null) when eq. (14) is feasible nowhere."""
        if self.baseline_percent == 0:  # e.g. under a tight torque limit
            return float("nan")
        return 100.0 * (self.best_percent / self.baseline_percent - 1.0)

    def summary(self) -> dict[str, object]:
        """The JSON of ``parallelgrasp explore``."""
        out = {
            "slice": self.slice_name,
            "grid": self.grid.as_lists(),
            "parameter_sets": self.grid.parameter_sets,
            "sample": self.sample,
            "sample_stride": self.stride,
            "sample_count": self.sample_count,
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "evaluations_per_second": self.evaluations_per_second,
            "best": dict(self.best),
            "baseline_percent": self.baseline_percent,
            "best_percent": self.best_percent,
            "gain_percent": self.gain_percent,
            "paper_parameter_percents": dict(self.paper_parameter_percents),
            "kinematic_count": self.whole_kinematic_count,
            "load": [float(v) for v in self.load.wrench],
            "load_point": self.load.point,
            "load_description": self.load.describe(),
            "mu": self.friction,
            "method": self.method,
            "joint_limits": "model" if self.joint_limits else "ignored (paper: real IK only)",
            "torque_limit": self.torque_limit,
        }
        if self.refined is not None:
            out["refined"] = self.refined
        return out


def _identity(
    hand: HandModel,
    workspace_slice: WorkspaceSlice,
    grid: DesignGrid,
    sample: str,
    stride: int,
    friction: float,
    load: Load,
    method: str,
    joint_limits: bool,
    torque_limit: float | None,
) -> dict[str, object]:
    return {
        "command": "explore",
        "model": digest(hand.urdf),
        "slice": workspace_slice.name,
        "slice poses (resolution, range or box)": digest(workspace_slice.poses),
        "sample": sample,
        "sample stride": int(stride),
        "grid": grid.as_lists(),
        "mu": float(friction),
        "load": [float(v) for v in load.wrench],
        "load point": load.point,
        "method": method,
        "joint limits": bool(joint_limits),
        "torque limit": torque_limit,
    }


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
    progress: bool = False,
    workers: int | None = None,
    torque_limit: float | None = None,
) -> Checkpoint:
    """Count every parameter set on the sample, ratio by ratio, checkpointing after each.

    Returns the completed state; ``state`` is not modified.
    """
    from tqdm import tqdm

    fixed = hand_design(hand, {"mu": friction})
    values = grid.values
    done, counts, torques = state.done.copy(), state.counts.copy(), state.torques.copy()
    seconds = state.seconds
    bar = tqdm(
        total=len(done),
        initial=int(done.sum()),
        desc="ratios",
        unit="r",
        file=sys.stderr,
        disable=not progress,
        leave=False,
    )
    try:
        for index, ratio in enumerate(values["r"]):
            if done[index]:
                continue
            started = time.perf_counter()
            affine = affine_statics(
                hand,
                sample.joint_angles,
                sample.screws,
                sample.positions,
                sample.contact_points,
                float(ratio),
                load,
                fixed,
            )
            ratio_counts, ratio_torques = count_feasible(
                affine,
                values["K2"],
                values["delta2"],
                values["K3"],
                values["delta3"],
                workers,
                torque_limit,
            )  # axes (K2, delta2, K3, delta3) -> PARAMETERS order
            counts[..., index] = ratio_counts.transpose(0, 2, 1, 3)
            torques[..., index] = ratio_torques.transpose(0, 2, 1, 3)
            done[index] = True
            seconds += time.perf_counter() - started
            if save is not None:
                write_checkpoint(save, Checkpoint(state.identity, done, counts, torques, seconds))
            bar.update(1)
    finally:
        bar.close()
    return Checkpoint(state.identity, done, counts, torques, seconds)


def explore(
    hand: HandModel,
    slice_name: str = "orientation",
    *,
    workspace_slice: WorkspaceSlice | None = None,
    grid: DesignGrid | None = None,
    sample: str = "whole",
    stride: int = DEFAULT_STRIDE,
    friction: float | None = None,
    load: Load = PAPER_LOAD,
    method: str = "closed_form",
    joint_limits: bool = True,
    refine: bool = False,
    save: str | os.PathLike[str] | None = None,
    resume: str | os.PathLike[str] | None = None,
    progress: bool = False,
    workers: int | None = None,
    torque_limit: float | None = None,
) -> ExplorationResult:
    """Search the design grid on a sample of a slice and map the winner on the whole slice.

    Args:
        hand: the hand (the paper's 3-URS hand or a variant with one cable per finger).
        slice_name: ``"orientation"`` or ``"position"`` at the workspace's default resolution.
        workspace_slice: a slice built by the caller (overrides ``slice_name``).
        grid: the parameter values (default: the paper's ranges, 248,430 sets).
        sample: ``"whole"`` or ``"third"`` (see :mod:`parallelgrasp.design.sample`).
        stride: the sample is every ``stride``-th pose along each axis of the slice's grid.
        friction: mu (default: the model's).
        load: the external wrench, with the point its moment is taken about.
        method: ``"closed_form"``, ``"pinocchio"`` or ``"auto"`` for the IK and screws.
        joint_limits: ``False`` is the paper's kinematic workspace (every real IK solution).
        refine: continue from the grid winner with a bounded continuous search.
        save: write checkpoints (after every ratio) and the final state to this ``.npz``.
        resume: continue the run checkpointed in this file (checkpoints go to ``save`` or, if
            omitted, back to this file). It must come from the same model and settings.
        progress: show a progress bar on stderr.
        workers: threads of the counting loop (default: one per CPU); results do not depend
            on it.
        torque_limit: per-actuator limit on |actuation torque| (positive, finite); a grasp
            that needs more is not feasible. None (default) for no limit.

    Raises:
        ParallelGraspError subclasses: bad parameters, grid values outside the model's limits,
            a resume file from another run (:class:`.checkpoint.ResumeMismatch`).
    """
    grid = grid or design_grid()
    method = resolve_method(hand, method)
    torque_limit = check_torque_limit(torque_limit)
    friction = hand.friction if friction is None else float(friction)
    for corner in (0, -1):  # K >= 0, r > 0, delta inside the joint limits, mu > 0
        hand_design(hand, {**{k: v[corner] for k, v in grid.values.items()}, "mu": friction})
    workspace_slice = workspace_slice or make_slice(hand, slice_name)
    _, whole = reachable_grasps(hand, workspace_slice.poses, method, joint_limits)
    chosen = sample_grasps(hand, workspace_slice, whole, sample, stride)
    identity = _identity(
        hand,
        workspace_slice,
        grid,
        sample,
        stride,
        friction,
        load,
        method,
        joint_limits,
        torque_limit,
    )
    ratios = len(grid.values["r"])
    if save is not None:
        check_checkpoint_path(save)
    if resume is not None:
        state = read_checkpoint(resume, identity)
        save = resume if save is None else save
    else:
        state = Checkpoint(
            identity,
            np.zeros(ratios, bool),
            np.zeros(grid.shape, np.int64),
            np.zeros(grid.shape),
            0.0,
        )
    state = search_grid(
        hand, chosen, grid, friction, load, state, save, progress, workers, torque_limit
    )

    counts, torques = state.counts, state.torques
    index = pick_best(counts, torques)
    best = grid.point(index)
    best.update(feasible_count=int(counts[index]), total_torque=float(torques[index]))

    def percent(parameters: dict[str, float]) -> float:
        design = hand_design(hand, {**parameters, "mu": friction})
        mapped = map_workspace(
            hand,
            workspace_slice,
            design,
            load,
            method,
            grasps=whole,
            joint_limits=joint_limits,
            torque_limit=torque_limit,
        )
        return mapped.feasible_percent

    paper = {name: percent(values) for name, values in PAPER_DESIGNS.items()}
    best_percent = percent({k: best[k] for k in PARAMETERS})
    refined = None
    if refine:
        from .refine import refine_design

        refined = refine_design(
            hand, chosen, grid, best, friction, load, percent, best_percent, torque_limit
        )
    result = ExplorationResult(
        workspace_slice.name,
        grid,
        sample,
        int(stride),
        len(chosen.indices),
        state.seconds,
        counts,
        torques,
        best,
        paper["eq14"],
        best_percent,
        paper,
        len(whole.indices),
        load,
        friction,
        method,
        joint_limits,
        refined,
        torque_limit,
    )
    if save is not None:
        write_checkpoint(
            save,
            Checkpoint(
                identity,
                state.done,
                state.counts,
                state.torques,
                state.seconds,
                jsonable(result.summary()),
            ),
        )
    return result
