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

import numpy as np

from ..errors import InvalidInput
from ..jsonio import jsonable
from ..kinematics import resolve_method
from ..model import HandModel
from ..statics import PAPER_LOAD, Load, LoadBox, check_torque_limit, hand_actuation, hand_design
from ..stiffness import actuator_models
from ..workspace import Grasps, WorkspaceSlice, make_slice, reachable_grasps
from .affine import check_fast_path
from .checkpoint import (
    Checkpoint,
    check_checkpoint_path,
    read_checkpoint,
    write_checkpoint,
)
from .grid import PAPER_DESIGNS, DesignGrid, design_grid
from .grid_search import SearchOutcome, search_designs
from .result import Exploration, ExplorationResult
from .sample import DEFAULT_STRIDE, sample_grasps
from .space import design_space
from .stable import REQUIREMENTS, StabilityRequirement, check_stable_search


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
    load_box: LoadBox | None = None,
    stability: StabilityRequirement | None = None,
) -> Exploration:
    """Defaults filled in and every value checked before any work."""
    space = design_space(hand)
    check_fast_path(hand, space.spring_joints)
    grid = grid or design_grid(space=space)
    if grid.space != space:
        raise InvalidInput(
            "grid",
            f"built for the parameters {', '.join(grid.names)}; the model's design space is "
            f"{', '.join(space.names)}",
        )
    method = resolve_method(hand, method)
    torque_limit = check_torque_limit(torque_limit)
    friction = hand.friction if friction is None else float(friction)
    for corner in (0, -1):  # K >= 0, r > 0, delta inside the joint limits, mu > 0
        hand_design(hand, {**{k: v[corner] for k, v in grid.values.items()}, "mu": friction})
    return Exploration(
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
        None if load_box is None or load_box.is_zero else load_box,
        stability,
    )


def _stability_requirement(
    hand: HandModel,
    require: str,
    actuator_model: object,
    load: Load,
    load_box: LoadBox | None,
    refine: bool,
) -> StabilityRequirement | None:
    """``require="stable"``'s actuator models, checked; None for the plain search.

    Raises:
        InvalidInput: another word, actuator models without ``"stable"``, or what the stable
            search does not cover (:func:`.stable.check_stable_search`, a load box, refine).
    """
    if require not in REQUIREMENTS:
        raise InvalidInput("--require", f"expected feasible or stable, got {require!r}")
    if require == "feasible":
        if actuator_model is not None:
            raise InvalidInput(
                "--actuator-model", "changes nothing without --require stable; give both"
            )
        return None
    check_stable_search(hand, load)
    for given, option in ((load_box is not None and not load_box.is_zero, "--load-box"),
                          (refine, "--refine")):  # fmt: skip
        if given:
            raise InvalidInput("--require", f"stable is not searched with {option}")
    models = actuator_models(actuator_model, hand_actuation(hand, "cable", 1.0))
    return StabilityRequirement(models)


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


def _grasps_to_search(settings: Exploration) -> tuple[Grasps, Grasps]:
    """The slice's reachable grasps and the sample of them the grid search counts.

    Raises:
        InvalidInput: the sample holds no reachable grasp (said before any checkpoint is
            written).
    """
    hand, workspace_slice = settings.hand, settings.workspace_slice
    _, whole = reachable_grasps(hand, workspace_slice.poses, settings.method, settings.joint_limits)
    chosen = sample_grasps(hand, workspace_slice, whole, settings.sample, settings.stride)
    if not len(chosen.indices):
        total = workspace_slice.sample_count
        raise InvalidInput(
            "slice",
            f"no grasp to search: the sample of the {workspace_slice.name} slice holds "
            f"no reachable pose ({len(whole.indices)} of the slice's {total} poses are "
            "reachable); choose a slice that holds grasps or a smaller --sample-stride",
        )
    return whole, chosen


def _whole_slice_result(
    settings: Exploration,
    whole: Grasps,
    chosen: Grasps,
    outcome: SearchOutcome,
    refine: bool,
) -> ExplorationResult:
    """The grid search's outcome mapped on the whole slice, refined on request (no files).

    The winner and the paper's sets (14)-(16), where the model's design space is the paper's,
    are mapped on every reachable grasp of the slice; the baseline is eq. (14), else the
    model's own springs and ratio.
    """
    percent = functools.partial(settings.whole_slice_percent, whole)
    paper = {}
    if all(set(values) <= set(settings.grid.names) for values in PAPER_DESIGNS.values()):
        paper = {name: percent(values) for name, values in PAPER_DESIGNS.items()}
    baseline_percent = paper["eq14"] if paper else percent({})
    best_percent = percent({k: outcome.best[k] for k in settings.grid.names})
    refined = None
    if refine:
        from .refine import refine_design

        refined = refine_design(
            settings.hand,
            chosen,
            settings.grid,
            outcome.best,
            settings.friction,
            settings.load,
            percent,
            best_percent,
            settings.torque_limit,
            load_box=settings.load_box,
        )
    sampled, reachable = len(chosen.indices), len(whole.indices)
    return settings.result(
        sampled, reachable, outcome, paper, baseline_percent, best_percent, refined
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
    load_box: LoadBox | None = None,
    require: str = "feasible",
    actuator_model: object = None,
) -> ExplorationResult:
    """Search the design grid on a sample of a slice and map the winner on the whole slice.

    Args:
        hand: the hand: one actuator per object DoF, a cable over two joints of each finger
            (the paper's 3-URS hand or a variant); the searched parameters follow from its
            cables (:func:`.space.design_space`).
        slice_name: ``"orientation"`` or ``"position"`` at the workspace's default resolution.
        workspace_slice: a slice built by the caller (overrides ``slice_name``).
        grid: the parameter values, built on the model's design space (default: the paper's
            ranges, 248,430 sets for a cable over two joints).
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
        load_box: half-widths around ``load`` (in its reading); a grasp counts only if it holds
            every load of the box (the robust design search). None for the nominal load.
        require: ``"feasible"`` (default) or ``"stable"``: count a grasp only if it is also
            stable (:mod:`.stable`; point contacts, three joints a finger, a force at the
            object centre; not with ``load_box`` or ``refine``).
        actuator_model: with ``"stable"``, what the actuators do when the object moves (a
            word, a comma list or models, :func:`parallelgrasp.stiffness.actuator_models`;
            default every actuator a force source).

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
        load_box,
        _stability_requirement(hand, require, actuator_model, load, load_box, refine),
    )
    whole, chosen = _grasps_to_search(settings)
    identity = settings.identity()
    state, save = _starting_state(identity, settings.grid, save, resume)
    with _progress_bar(state, progress) as bar:
        outcome = search_designs(
            hand,
            chosen,
            settings.grid,
            settings.friction,
            settings.load,
            settings.torque_limit,
            state,
            save=save,
            workers=workers,
            on_ratio=bar.update,
            load_box=settings.load_box,
            stability=settings.stability,
        )
    result = _whole_slice_result(settings, whole, chosen, outcome, refine)
    if save is not None:
        summary = jsonable(result.summary())
        write_checkpoint(
            save, dataclasses.replace(outcome.state, identity=identity, result=summary)
        )
    return result
