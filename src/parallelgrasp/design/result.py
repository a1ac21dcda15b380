"""What a design search found (:class:`ExplorationResult`) and how a run is identified.

:class:`Exploration` holds the checked settings of one run: its identity (what a checkpoint
must match to be resumed) and how it maps a parameter set on the whole slice.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model import HandModel
from ..statics import Load, LoadBox, hand_design
from ..workspace import Grasps, WorkspaceSlice, map_workspace
from .checkpoint import digest
from .grid import DesignGrid
from .grid_search import SearchOutcome
from .stable import StabilityRequirement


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
        best: the winner, its parameters (the grid's names), ``feasible_count`` and
            ``total_torque``.
        baseline_percent: the feasible percentage of the whole slice with the baseline
            design: eq. (14) where the paper's sets apply (the model's design space is the
            paper's), else the model's own springs and ratio.
        best_percent: the winner's.
        paper_parameter_percents: ``eq14``, ``eq15``, ``eq16`` on the whole slice (empty when
            the model's design space is not the paper's).
        whole_kinematic_count: grasps in the whole slice's kinematic workspace.
        load, friction, method, joint_limits: what was used.
        torque_limit: the per-actuator limit on |actuation torque|, ``None`` for none.
        refined: the continuous refinement's outcome (``--refine``), else ``None``.
        load_box: the box of loads every counted grasp holds, None for the nominal load.
        actuator_model: with ``explore --require stable``, one word an actuator: the counts,
            the winner and the percentages are then of the feasible and stable grasps.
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
    load_box: LoadBox | None = None
    actuator_model: tuple[str, ...] | None = None

    @property
    def require(self) -> str:
        """``"feasible"`` or ``"stable"`` (feasible and stable): what a counted grasp is."""
        return "feasible" if self.actuator_model is None else "stable"

    @property
    def evaluations(self) -> int:
        """Parameter sets x sampled grasps."""
        return self.grid.parameter_sets * self.sample_count

    @property
    def evaluations_per_second(self) -> float:
        """Evaluations over the search's wall time."""
        return self.evaluations / self.seconds if self.seconds > 0 else float("inf")

    @property
    def baseline(self) -> str:
        """``"eq14"`` or ``"model"``: the design the gain is measured from."""
        return "eq14" if self.paper_parameter_percents else "model"

    @property
    def gain_percent(self) -> float:
        """``100 (best / baseline - 1)``; NaN (JSON null) when the baseline is feasible nowhere."""
        if self.baseline_percent == 0:  # e.g. under a tight torque limit
            return float("nan")
        return 100.0 * (self.best_percent / self.baseline_percent - 1.0)

    def describe(self) -> dict[str, object]:
        """How the grasps were solved, the shared keys of every command's JSON.

        The design search runs only the affine family of eq. (6), with the model's cables and
        point contacts.
        """
        return {
            "actuation": "cable",
            "contact_model": "point",
            "torsional_friction": 0.0,
            "load": [float(v) for v in self.load.wrench],
            "load_point": self.load.point,
            "torque_limit": self.torque_limit,
            "solver": "square",
            "objective": "min-torque",  # square: one solution, every objective's
        }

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
            "baseline": self.baseline,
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
            "require": self.require,
        }
        if self.actuator_model is not None:
            out["actuator_model"] = list(self.actuator_model)
        if self.load_box is not None:
            out["load_box"] = {
                "half_widths": self.load_box.half_widths,
                "vertex_count": len(self.load_box.signs),
                "load_point": self.load.point,
            }
        if self.refined is not None:
            out["refined"] = self.refined
        return out


@dataclass(frozen=True)
class Exploration:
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
    load_box: LoadBox | None = None
    stability: StabilityRequirement | None = None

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
        } | self._box_identity()

    def _box_identity(self) -> dict[str, object]:
        # a run without a box or a stability requirement keeps the identity it always had
        out: dict[str, object] = {}
        if self.load_box is not None:
            out["load box"] = [float(v) for v in self.load_box.half_widths]
        if self.stability is not None:
            out["require"] = "stable"
            out["actuator model"] = self.stability.describe()
        return out

    def whole_slice_percent(self, whole: Grasps, parameters: dict[str, float]) -> float:
        """The feasible (with stability required: feasible and stable) percentage of the slice."""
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
            load_box=self.load_box,
            actuator_model=None if self.stability is None else self.stability.models,
        )
        return mapped.feasible_percent if self.stability is None else mapped.stable_percent

    def result(
        self,
        sampled: int,
        whole: int,
        outcome: SearchOutcome,
        paper: dict[str, float],
        baseline_percent: float,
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
            baseline_percent,
            best_percent,
            paper,
            whole,
            self.load,
            self.friction,
            self.method,
            self.joint_limits,
            refined,
            self.torque_limit,
            self.load_box,
            None if self.stability is None else tuple(self.stability.describe()),
        )
