"""The design exploration of Sec. III.B: search the spring / ratio grid on a sample of a slice.

:func:`explore` orchestrates: it samples the slice's grasps, resumes a checkpoint, runs the
grid search (:mod:`.grid_search`, which counts every set on the sample and picks the winner),
maps the winner and the paper's sets (14)-(16) on the whole slice with
:func:`parallelgrasp.workspace.map_workspace`, refines on request and writes the final
checkpoint. A torque limit (per actuator) is honoured by every step: the counts, the
whole-slice maps, the refinement and the checkpoint's identity.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import sys
from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInput
from ..jsonio import jsonable
from ..kinematics import resolve_method
from ..model import HandModel
from ..statics import PAPER_LOAD, Load, check_torque_limit, hand_design
from ..workspace import Grasps, WorkspaceSlice, make_slice, map_workspace, reachable_grasps
from .checkpoint import (
    Checkpoint,
    check_checkpoint_path,
    digest,
    read_checkpoint,
    write_checkpoint,
)
from .grid import PAPER_DESIGNS, PARAMETERS, DesignGrid, design_grid
from .grid_search import SearchOutcome, search_designs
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


@dataclass(frozen=True)
class _Exploration:
    """The checked settings of one exploration: what identifies it and how it maps a design."""

    hand: HandModel
    workspace_slice: WorkspaceSlice
    grid: DesignGrid
    sample: str
    stride: int
    friction: float
    load: Load
    method: str
    joint_limits: bool
    torque_limit: float | None

    def identity(self) -> dict[str, object]:
        """What a checkpoint of this run must match to be resumed."""
        return {
            "command": "explore",
            "model": digest(self.hand.urdf),
            "slice": self.workspace_slice.name,
            "slice poses (resolution, range or box)": digest(self.workspace_slice.poses),
            "sample": self.sample,
            "sample stride": int(self.stride),
            "grid": self.grid.as_lists(),
            "mu": float(self.friction),
            "load": [float(v) for v in self.load.wrench],
            "load point": self.load.point,
            "method": self.method,
            "joint limits": bool(self.joint_limits),
            "torque limit": self.torque_limit,
        }

    def whole_slice_percent(self, whole: Grasps, parameters: dict[str, float]) -> float:
        """The feasible percentage of the whole slice under one parameter set."""
        design = hand_design(self.hand, {**parameters, "mu": self.friction})
        mapped = map_workspace(
            self.hand,
            self.workspace_slice,
            design,
            self.load,
            self.method,
            grasps=whole,
            joint_limits=self.joint_limits,
            torque_limit=self.torque_limit,
        )
        return mapped.feasible_percent

    def result(
        self,
        sampled: int,
        whole: int,
        outcome: SearchOutcome,
        paper: dict[str, float],
        best_percent: float,
        refined: dict[str, object] | None,
    ) -> ExplorationResult:
        """The result, from ``sampled`` and ``whole`` grasp counts and the search's outcome."""
        state = outcome.state
        return ExplorationResult(
            self.workspace_slice.name,
            self.grid,
            self.sample,
            int(self.stride),
            sampled,
            state.seconds,
            state.counts,
            state.torques,
            outcome.best,
            paper["eq14"],
            best_percent,
            paper,
            whole,
            self.load,
            self.friction,
            self.method,
            self.joint_limits,
            refined,
            self.torque_limit,
        )


def _checked_settings(
    hand: HandModel,
    slice_name: str,
    workspace_slice: WorkspaceSlice | None,
    grid: DesignGrid | None,
    sample: str,
    stride: int,
    friction: float | None,
    load: Load,
    method: str,
    joint_limits: bool,
    torque_limit: float | None,
) -> _Exploration:
    """Defaults filled in and every value checked before any work."""
    grid = grid or design_grid()
    method = resolve_method(hand, method)
    torque_limit = check_torque_limit(torque_limit)
    friction = hand.friction if friction is None else float(friction)
    for corner in (0, -1):  # K >= 0, r > 0, delta inside the joint limits, mu > 0
        hand_design(hand, {**{k: v[corner] for k, v in grid.values.items()}, "mu": friction})
    return _Exploration(
        hand,
        workspace_slice or make_slice(hand, slice_name),
        grid,
        sample,
        stride,
        friction,
        load,
        method,
        joint_limits,
        torque_limit,
    )


def _starting_state(
    identity: dict[str, object],
    grid: DesignGrid,
    save: str | os.PathLike[str] | None,
    resume: str | os.PathLike[str] | None,
) -> tuple[Checkpoint, str | os.PathLike[str] | None]:
    """The state to search from and where checkpoints go (back to ``resume`` by default)."""
    if save is not None:
        check_checkpoint_path(save)
    if resume is not None:
        return read_checkpoint(resume, identity), resume if save is None else save
    ratios = len(grid.values["r"])
    fresh = Checkpoint(
        identity,
        np.zeros(ratios, bool),
        np.zeros(grid.shape, np.int64),
        np.zeros(grid.shape),
        0.0,
    )
    return fresh, save


def _progress_bar(state: Checkpoint, progress: bool):
    """A bar on stderr over the ratios, starting at those done (a no-op unless ``progress``)."""
    from tqdm import tqdm

    return tqdm(
        total=len(state.done),
        initial=int(state.done.sum()),
        desc="ratios",
        unit="r",
        file=sys.stderr,
        disable=not progress,
        leave=False,
    )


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
    settings = _checked_settings(
        hand,
        slice_name,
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
    _, whole = reachable_grasps(hand, settings.workspace_slice.poses, settings.method, joint_limits)
    chosen = sample_grasps(hand, settings.workspace_slice, whole, sample, stride)
    if not len(chosen.indices):  # nothing to count: say so before any checkpoint is written
        total = settings.workspace_slice.sample_count
        raise InvalidInput(
            "slice",
            f"no grasp to search: the sample of the {settings.workspace_slice.name} slice holds "
            f"no reachable pose ({len(whole.indices)} of the slice's {total} poses are "
            "reachable); choose a slice that holds grasps or a smaller --sample-stride",
        )
    identity = settings.identity()
    state, save = _starting_state(identity, settings.grid, save, resume)
    with _progress_bar(state, progress) as bar:
        outcome = search_designs(
            hand,
            chosen,
            settings.grid,
            settings.friction,
            load,
            settings.torque_limit,
            state,
            save=save,
            workers=workers,
            on_ratio=bar.update,
        )
    percent = functools.partial(settings.whole_slice_percent, whole)
    paper = {name: percent(values) for name, values in PAPER_DESIGNS.items()}
    best_percent = percent({k: outcome.best[k] for k in PARAMETERS})
    refined = None
    if refine:
        from .refine import refine_design

        refined = refine_design(
            hand,
            chosen,
            settings.grid,
            outcome.best,
            settings.friction,
            load,
            percent,
            best_percent,
            settings.torque_limit,
        )
    sampled, reachable = len(chosen.indices), len(whole.indices)
    result = settings.result(sampled, reachable, outcome, paper, best_percent, refined)
    if save is not None:
        summary = jsonable(result.summary())
        write_checkpoint(
            save, dataclasses.replace(outcome.state, identity=identity, result=summary)
        )
    return result
