"""One geometry's numbers: a pure, picklable ``evaluate`` that a Dask worker runs.

:func:`evaluate` loads the hand with the geometry's xacro arguments, maps the slice with the
model's springs (:func:`parallelgrasp.workspace.map_workspace`, what ``parallelgrasp
workspace`` computes) and, for the spring search, runs :func:`parallelgrasp.design.explore`
(what ``parallelgrasp explore`` computes). It reads no file but the model and writes none.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..design import design_grid, design_space, explore
from ..errors import InvalidInput, ParallelGraspError
from ..jsonio import jsonable
from ..kinematics import resolve_method
from ..model import HandModel, load_hand
from ..model.xacro_source import models_dir
from ..statics import Load, contact_model, hand_design
from ..workspace import make_slice, map_workspace

SEARCHES = ("none", "springs")
WARM_RESOLUTION = 5  # samples per axis of the warm-up map: every compiled loop runs, in ~1 s


@dataclass(frozen=True)
class Settings:
    """How every geometry of a sweep is evaluated (the ``workspace`` and ``explore`` flags).

    Attributes:
        slice_name: ``"orientation"`` or ``"position"``.
        resolution: samples per swept axis (None: the workspace default).
        slice_options: further :func:`parallelgrasp.workspace.make_slice` keywords (``z``,
            ranges, ``box``), as ``(name, value)`` pairs.
        design: design overrides (``K2``, ``r``, ``mu``, ...) of the model's springs.
        load: ``(6,)`` external wrench; ``load_point`` where its moment is taken.
        method, joint_limits, actuation, contact, torsional_friction, torque_limit: as for
            :func:`parallelgrasp.workspace.map_workspace`.
        search: ``"none"`` or ``"springs"`` (also run the spring / ratio search).
        steps, ranges: the search grid (None: explore's defaults), ``(name, value)`` pairs.
        sample, stride: the search's sample of the slice.
    """

    slice_name: str = "orientation"
    resolution: int | None = None
    slice_options: tuple[tuple[str, object], ...] = ()
    design: tuple[tuple[str, float], ...] = ()
    load: tuple[float, ...] = (0.0, 0.0, -1.0, 0.0, 0.0, 0.0)
    load_point: str = "object"
    method: str = "auto"
    joint_limits: bool = True
    actuation: str = "cable"
    contact: str = "point"
    torsional_friction: float = 0.0
    torque_limit: float | None = None
    search: str = "none"
    steps: tuple[tuple[str, int], ...] | None = None
    ranges: tuple[tuple[str, tuple[float, float]], ...] | None = None
    sample: str = "whole"
    stride: int = 3

    def __post_init__(self) -> None:
        if self.search not in SEARCHES:
            raise InvalidInput("--search", f"expected one of {', '.join(SEARCHES)}")
        if self.search == "springs" and (self.actuation, self.contact) != ("cable", "point"):
            raise InvalidInput(
                "--search springs",
                "the spring search counts point contacts under the cables "
                "(no --actuation full, no --contact soft)",
            )
        springs = sorted(name for name, _ in self.design if name != "mu")
        if self.search == "springs" and springs:
            raise InvalidInput(
                "--ratio" if springs[0] == "r" else f"--{springs[0]}",
                "with --search springs the springs and ratio come from the search and the model "
                "(set the model's with --set jointJ_stiffness=...)",
            )

    def describe(self) -> dict[str, object]:
        """Every setting, JSON-compatible (part of what identifies a sweep for ``--resume``)."""
        return jsonable(
            {
                "slice": self.slice_name,
                "resolution": self.resolution,
                "slice_options": dict(self.slice_options),
                "design": dict(self.design),
                "load": list(self.load),
                "load_point": self.load_point,
                "method": self.method,
                "joint_limits": self.joint_limits,
                "actuation": self.actuation,
                "contact": self.contact,
                "torsional_friction": self.torsional_friction,
                "torque_limit": self.torque_limit,
                "search": self.search,
                "steps": None if self.steps is None else dict(self.steps),
                "ranges": None if self.ranges is None else dict(self.ranges),
                "sample": self.sample,
                "sample_stride": self.stride,
            }
        )

    def warm(self, hand: HandModel) -> Settings:
        """The same evaluation on a tiny grid and spring grid (compiles every loop it runs)."""
        resolution = self.resolution or WARM_RESOLUTION
        steps = None
        if self.search == "springs":
            steps = tuple((name, 2) for name in design_space(hand).names)
        return replace(self, resolution=min(resolution, WARM_RESOLUTION), steps=steps, stride=1)


def model_reference(path: str) -> str:
    """A bundled model by its name (found again on any machine), any other by its path."""
    bundled = models_dir().resolve()
    resolved = os.path.realpath(path)
    if os.path.dirname(resolved) == str(bundled):
        return "bundled:" + os.path.basename(resolved)
    return resolved


def model_path(reference: str) -> str:
    """The file a :func:`model_reference` names on this machine."""
    if reference.startswith("bundled:"):
        return str(models_dir() / reference.removeprefix("bundled:"))
    return reference


def load_geometry(reference: str, parameters: Mapping[str, str]) -> HandModel:
    """The hand of one geometry."""
    return load_hand(model_path(reference), dict(parameters))


def evaluate(
    reference: str, parameters: Mapping[str, str], settings: Settings, threads: int = 1
) -> dict[str, object]:
    """The numbers of one geometry.

    Args:
        reference: the model (:func:`model_reference`).
        parameters: its xacro arguments, name -> text.
        settings: how to map and search.
        threads: threads of the spring search's counting loop.

    Returns:
        ``kinematic_count``, ``sample_count``, ``feasible_count``, ``feasible_percent``,
        ``singular_count``; with the spring search also ``best_percent`` (whole slice),
        ``best_design`` (name -> value) and ``best_sample_feasible`` (sampled grasps).

    Raises:
        ParallelGraspError: the geometry cannot be built or mapped (the caller records why).
    """
    hand = load_geometry(reference, parameters)
    workspace_slice = make_slice(
        hand, settings.slice_name, settings.resolution, **dict(settings.slice_options)
    )
    load = Load(np.array(settings.load, dtype=float), settings.load_point)
    method = resolve_method(hand, settings.method)
    mapped = map_workspace(
        hand,
        workspace_slice,
        hand_design(hand, dict(settings.design)),
        load,
        method,
        joint_limits=settings.joint_limits,
        actuation=settings.actuation,
        torque_limit=settings.torque_limit,
        contact=contact_model(settings.contact, settings.torsional_friction or None),
    )
    out: dict[str, object] = {
        "kinematic_count": mapped.kinematic_count,
        "sample_count": workspace_slice.sample_count,
        "feasible_count": mapped.feasible_count,
        "feasible_percent": mapped.feasible_percent,
        "singular_count": int(mapped.singular.sum()),
    }
    if settings.search == "springs":
        out.update(_search(hand, workspace_slice, load, method, settings, threads))
    return out


def _search(hand, workspace_slice, load, method, settings: Settings, threads: int) -> dict:
    """The spring / ratio search of one geometry: what ``parallelgrasp explore`` computes."""
    grid = design_grid(
        None if settings.steps is None else dict(settings.steps),
        None if settings.ranges is None else dict(settings.ranges),
        space=design_space(hand),
    )
    result = explore(
        hand,
        settings.slice_name,
        workspace_slice=workspace_slice,
        grid=grid,
        sample=settings.sample,
        stride=settings.stride,
        friction=dict(settings.design).get("mu"),
        load=load,
        method=method,
        joint_limits=settings.joint_limits,
        workers=threads,
        torque_limit=settings.torque_limit,
    )
    return {
        "best_percent": result.best_percent,
        "best_design": {name: float(result.best[name]) for name in grid.names},
        "best_sample_feasible": int(result.best["feasible_count"]),
    }


def _worker_threads() -> int | None:
    """The threads of the Dask worker running this task (None outside a worker)."""
    try:
        from distributed import get_worker

        return int(get_worker().state.nthreads)
    except (ImportError, ValueError):
        return None


def evaluate_task(
    reference: str, parameters: Mapping[str, str], settings: Settings
) -> dict[str, object]:
    """:func:`evaluate` as a Dask task: one compute thread, a failed geometry as a record.

    A worker with T threads runs up to T tasks at once, so each task's compiled loops (numba's
    pool and the spring search's threads) use one thread: the worker never keeps more than T
    busy. ``threads`` in the record says what the task used and what the worker has,
    ``seconds`` how long the geometry took there.
    """
    import numba

    numba.set_num_threads(1)  # per calling thread: the parallel loops of this task
    threads = {"numba": numba.get_num_threads(), "kernel": 1, "worker": _worker_threads()}
    started = time.perf_counter()
    try:
        record = evaluate(reference, parameters, settings, threads=1)
    except ParallelGraspError as e:
        record = {"error": str(e)}
    record["threads"] = threads
    record["seconds"] = time.perf_counter() - started
    return record


def evaluate_batch(
    reference: str, parameters: Sequence[Mapping[str, str]], settings: Settings
) -> list[dict[str, object]]:
    """:func:`evaluate_task` for several geometries in turn: one Dask task, one round trip.

    A task of a few geometries costs the scheduler, the worker and the client one exchange
    (and the store one write) instead of one each (see :class:`.run.Batcher`).
    """
    return [evaluate_task(reference, p, settings) for p in parameters]
