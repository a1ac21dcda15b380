"""``synthesize``: evaluate every geometry of a sweep on Dask and store each as it finishes.

Order of work: check every geometry's xacro arguments (an impossible one is recorded as
invalid, not computed); evaluate the first valid one at a tiny resolution in this process
(it checks every setting at once and fills the compiled-code cache before any worker
starts); create or reopen the store; submit the pending geometries, a few a task; write each
task's results the moment it arrives. A worker lost mid-task makes the scheduler run that task
again elsewhere; results do not depend on where or in what order the geometries run.
"""

from __future__ import annotations

import functools
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..design.checkpoint import digest
from ..errors import InvalidInput, ParallelGraspError
from .cluster import ClusterInfo, dask_client, default_workers, probe_scheduler
from .evaluate import (
    Settings,
    evaluate,
    evaluate_batch,
    evaluate_task,
    load_geometry,
    model_reference,
)
from .store import SweepStore, check_folder
from .sweep import Sweep


class GeometryFailed(ParallelGraspError):
    """A geometry's task failed on the cluster (a bug, or workers lost too often)."""

    def __init__(self, values: dict[str, float], detail: str, batch: int = 1) -> None:
        self.values = values
        self.detail = detail
        text = ", ".join(f"{k}={v:g}" for k, v in values.items())
        also = f" (and the {batch - 1} next in its task)" if batch > 1 else ""
        super().__init__(f"geometry {text}{also} failed on the cluster: {detail}")


@dataclass(frozen=True)
class SynthesisRun:
    """What a call of :func:`synthesize` did.

    Attributes:
        sweep: the geometries; ``settings`` how each was evaluated.
        store: the store holding the results (``store.dataset()`` reads them).
        computed: geometries evaluated by this call (not those found in a resumed store).
        seconds: wall time of this call's evaluations (cluster start included).
        work_seconds: from the first geometry submitted to the last stored (no start-up).
        cluster: where the work ran (None when nothing was pending or it ran in-process).
        model_digest: a digest of the first valid geometry's URDF (identifies the model).
        cpu_seconds: CPU time of this process and of the workers over the work time (the
            load-independent cost: ``cpu_seconds / work_seconds`` cores were used).
    """

    sweep: Sweep
    settings: Settings
    store: SweepStore
    computed: int
    seconds: float
    cluster: ClusterInfo | None
    model_digest: str = field(default="")
    work_seconds: float = 0.0
    cpu_seconds: float = 0.0

    @property
    def geometries_per_second(self) -> float:
        """Geometries computed by this call over its work time (0 when none were)."""
        if not self.computed or self.work_seconds <= 0:
            return 0.0
        return self.computed / self.work_seconds


def _first_valid(sweep: Sweep, reasons: dict[tuple[int, ...], str]) -> tuple[int, ...]:
    for index in sweep.indices():
        if index not in reasons:
            return index
    first = next(iter(reasons.values()))
    raise InvalidInput("--vary", f"every geometry of the sweep is invalid, e.g. {first}")


def _identity(sweep: Sweep, settings: Settings, model_digest: str) -> dict[str, object]:
    return {
        "command": "synthesize",
        "model": model_reference(sweep.model),
        "model URDF (first valid geometry)": model_digest,
        "fixed parameters": dict(sweep.fixed),
        "varied parameters": {v.name: list(v.values) for v in sweep.varied},
        "settings": settings.describe(),
    }


def prepare(
    sweep: Sweep, settings: Settings, out: str | Path, resume: bool
) -> tuple[SweepStore, str, Callable[[], object], Callable[[], None]]:
    """Check everything, warm the compiled loops, check the store to create or resume.

    Returns:
        The store, the model digest, the warm-up callable (for an existing cluster) and a
        callable that creates the store (or reopens it) and records the invalid geometries.

    Raises:
        ParallelGraspError subclasses: a bad setting, every geometry invalid, an existing
            store without ``resume`` (or none with it), a store of another sweep.
    """
    folder = Path(out)
    check_folder(folder, resume)  # the cheap checks first
    reasons = {}
    for index in sweep.indices():
        reason = sweep.invalid_reason(index)
        if reason is not None:
            reasons[index] = reason
    first = _first_valid(sweep, reasons)
    reference = model_reference(sweep.model)
    parameters = sweep.parameters_at(first)
    hand = load_geometry(reference, parameters)
    warm_settings = settings.warm(hand)
    warm = functools.partial(evaluate_task, reference, parameters, warm_settings)
    design_names = None
    if settings.search == "springs":
        from ..design import design_space

        design_names = design_space(hand).names
    store = SweepStore(folder, sweep, design_names)
    model_digest = digest(hand.urdf)
    identity = _identity(sweep, settings, model_digest)
    if resume:  # a store of another sweep, or a damaged one, is refused before the work
        store.open_existing(identity)
    evaluate(reference, parameters, warm_settings)  # raises on a bad setting, fills the cache

    def open_store() -> None:
        if not resume:
            store.create(identity)
        store.mark_invalid_many(reasons)

    return store, model_digest, warm, open_store


def synthesize(
    sweep: Sweep,
    settings: Settings,
    out: str | Path,
    *,
    resume: bool = False,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = False,
    announce: bool = False,
    stream=None,
    on_result: Callable[[tuple[int, ...], dict, object], None] | None = None,
) -> SynthesisRun:
    """Evaluate every geometry of ``sweep`` and store the results in ``out``.

    Args:
        sweep: the geometries.
        settings: how each is mapped (and searched).
        out: the output folder (the store is ``out/synthesis.zarr``).
        resume: continue the sweep stored in ``out``, computing only what it lacks.
        scheduler: address of an existing Dask scheduler; None starts a LocalCluster.
        workers: LocalCluster worker processes (default: one per usable CPU, at most one per
            pending geometry); ``0`` evaluates in this process, without Dask.
        progress: a progress bar on ``stream``.
        announce: print the workers and the dashboard link (or why there is none) there.
        stream: where progress goes (stderr by default).
        on_result: called after each stored geometry with its index, record and the Dask
            client (None in-process); for tests and tools.

    Geometries go to the workers in tasks of a few (:class:`Batcher`), each task's results
    written to the store in one go when it returns.

    Raises:
        ParallelGraspError subclasses: see :func:`prepare`; GeometryFailed when a task fails.
    """
    stream = stream or sys.stderr
    _check_workers(workers, scheduler)
    store, model_digest, warm, open_store = prepare(sweep, settings, out, resume)
    work = _Work(sweep, settings, store, _bar_factory(progress, stream), on_result)
    started = time.perf_counter()
    cluster = None
    if workers == 0 or (resume and not store.pending()):
        open_store()
        work.run(None, 1)
    else:
        pending = store.pending() if resume else list(sweep.indices())  # invalid ones too
        count = default_workers(len(pending)) if workers is None else min(workers, len(pending))
        count = None if scheduler is not None else count  # an existing cluster has its own
        with dask_client(scheduler, count, warm) as (client, cluster):
            open_store()  # only once the cluster is up: a failed start leaves no store
            if announce or progress:
                print(f"dask: {cluster.workers} workers; {cluster.dashboard}", file=stream)
            work.run(client, cluster.threads)
    store.mark_complete()
    seconds = time.perf_counter() - started
    return SynthesisRun(
        sweep, settings, store, work.computed, seconds, cluster, model_digest, work.seconds,
        work.cpu_seconds,
    )  # fmt: skip


def _check_workers(workers: int | None, scheduler: str | None) -> None:
    """A worker count for a LocalCluster only; an existing cluster answers as Dask does."""
    if workers is not None and scheduler is not None:
        raise InvalidInput("--workers", "sizes a LocalCluster; an existing cluster has its own")
    if workers is not None and workers < 0:
        raise InvalidInput("--workers", f"need 0 (in this process) or more, got {workers}")
    if scheduler is not None:  # seconds at most, before the work: a silent or wrong server
        probe_scheduler(scheduler)


TASK_SECONDS = 2.0  # a task's target duration: its round trip and store write are ~2 % of it
MAX_BATCH = 8  # geometries a task at most: what a lost worker or a kill costs a thread
IN_FLIGHT_PER_THREAD = 2  # tasks a worker thread holds: one running, one waiting its turn


class Batcher:
    """Cuts the pending geometries, in grid order, into tasks sized as the work goes.

    The first tasks hold one geometry each; once geometries have been timed, a task holds as
    many as take :data:`TASK_SECONDS` (at most :data:`MAX_BATCH`), so cheap geometries share a
    round trip to the scheduler and a store write while costly ones go one a task. Near the
    end a task holds no more than an even share of what is left, so the threads finish
    together.
    """

    def __init__(self, pending: list[tuple[int, ...]], threads: int) -> None:
        self.queue = list(pending)
        self.threads = max(1, threads)
        self.timed = 0
        self.seconds = 0.0

    def measured(self, geometries: int, seconds: float) -> None:
        """Note that ``geometries`` took ``seconds`` (the tasks' own time on their workers)."""
        self.timed += geometries
        self.seconds += seconds

    def size(self) -> int:
        """Geometries of the next task."""
        if not self.timed:
            return 1
        each = self.seconds / self.timed
        wanted = MAX_BATCH if each <= 0 else int(TASK_SECONDS / each)
        share = len(self.queue) // (self.threads * IN_FLIGHT_PER_THREAD)
        return max(1, min(MAX_BATCH, wanted, share))

    def next(self) -> list[tuple[int, ...]]:
        """The next task's geometries (empty when none are left)."""
        count = self.size()
        batch, self.queue = self.queue[:count], self.queue[count:]
        return batch


def _bar_factory(progress: bool, stream):
    def bar(total: int):
        from tqdm import tqdm

        return tqdm(total=total, desc="geometries", unit="g", file=stream, disable=not progress)

    return bar


def _cpu_times(client) -> dict[str, float]:
    """CPU seconds so far of this process (with a LocalCluster's scheduler) and each worker."""
    times = {"client": time.process_time()}
    if client is not None:
        times.update(client.run(time.process_time, on_error="ignore"))
    return times


@dataclass
class _Work:
    """The pending geometries of a sweep, evaluated in batches and stored as each arrives."""

    sweep: Sweep
    settings: Settings
    store: SweepStore
    bar: Callable
    on_result: Callable | None
    computed: int = 0
    seconds: float = 0.0
    cpu_seconds: float = 0.0

    def run(self, client, threads: int) -> None:
        """Evaluate what the store lacks: on the cluster of ``client``, or here when None."""
        pending = self.store.pending()
        before, started = _cpu_times(client), time.perf_counter()
        batcher = Batcher(pending, threads)
        with self.bar(len(pending)) as bar:
            if client is None:
                while batch := batcher.next():
                    records = evaluate_batch(*self._task(batch))
                    batcher.measured(len(batch), sum(r["seconds"] for r in records))
                    self._store(batch, records, None, bar)
            else:
                self._on_cluster(client, batcher, bar)
        self.seconds = time.perf_counter() - started
        after = _cpu_times(client)
        self.cpu_seconds = sum(after[k] - before[k] for k in before.keys() & after.keys())
        self.computed = len(pending)

    def _task(self, batch):
        reference = model_reference(self.sweep.model)
        return reference, [self.sweep.parameters_at(index) for index in batch], self.settings

    def _store(self, batch, records, client, bar) -> None:
        self.store.write_many(batch, records)
        bar.update(len(batch))
        if self.on_result is not None:
            for index, record in zip(batch, records, strict=True):
                self.on_result(index, record, client)

    def _on_cluster(self, client, batcher: Batcher, bar) -> None:
        from distributed import as_completed

        token = digest(repr((model_reference(self.sweep.model), self.sweep, self.settings)))
        running = as_completed()
        batch_of: dict[str, list[tuple[int, ...]]] = {}

        def submit() -> None:
            if batch := batcher.next():
                key = f"parallelgrasp-geometries-{token}-{'-'.join(map(str, batch[0]))}"
                future = client.submit(evaluate_batch, *self._task(batch), key=key, pure=False)
                batch_of[future.key] = batch
                running.add(future)

        for _ in range(batcher.threads * IN_FLIGHT_PER_THREAD):
            submit()
        for future in running:
            batch = batch_of.pop(future.key)
            try:
                records = future.result()
            except Exception as e:  # KilledWorker, a bug in a worker: name the geometries
                raise GeometryFailed(
                    self.sweep.values_at(batch[0]), f"{type(e).__name__}: {e}", len(batch)
                ) from e
            batcher.measured(len(batch), sum(r["seconds"] for r in records))
            submit()  # before storing: the workers are never left without a task
            self._store(batch, records, client, bar)
