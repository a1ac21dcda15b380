"""The study's sweeps: palm x object diameter and proximal x distal length, on both slices.

Two sweeps of the paper's hand, each on the orientation and the position slice:

- palm: ``palm_diameter`` x ``object_diameter``; the palm runs from just above the smallest
  object (the model refuses a palm no wider than the object: those cells are invalid) to a
  palm whose fingers barely reach the slice, so an optimum is either inside the sweep or at
  the smallest palm that can be built around the object;
- links: ``proximal_length`` x ``distal_length`` on grids of equal step, so each
  anti-diagonal holds fingers of one total length L, with ratios d / l from well below to
  well above 1 to 1.2.

The position slice uses one box for every geometry, so counts compare as volumes; the
orientation slice is the paper's, at the fixed height p_z = 1.15. All four sweeps run on one
Dask LocalCluster (or an existing cluster), or in this process with ``workers=0``.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from ..cluster import local_cluster
from ..evaluate import Settings
from ..run import synthesize
from ..sweep import Sweep, make_sweep, parse_vary

POSITION_BOX = (-1.6, 1.6, -1.6, 1.6, 0.0, 3.2)  # holds every reachable position of the sweeps
SLICES = ("orientation", "position")
SWEEPS = {"palm": ("palm", "object"), "links": ("proximal", "distal")}
FULL = {
    "resolution": {"orientation": 41, "position": 21},
    "palm": "palm_diameter=0.6:3.6:16",
    "object": "object_diameter=0.5:1:3",
    "proximal": "proximal_length=0.6:1.6:11",
    "distal": "distal_length=0.4:1.4:11",
}
QUICK = {
    "resolution": {"orientation": 9, "position": 7},
    "palm": "palm_diameter=0.8:2.8:5",
    "object": "object_diameter=0.75:0.75:1",
    "proximal": "proximal_length=0.8:1.2:3",
    "distal": "distal_length=0.6:1:3",
}


@dataclass(frozen=True)
class StudySweep:
    """One stored sweep of the study: its slice, name, geometries and Dataset."""

    slice_name: str
    name: str
    sweep: Sweep
    dataset: object


def study_settings(slice_name: str, resolution: int) -> Settings:
    """How every geometry of a sweep on ``slice_name`` is mapped (the model's springs)."""
    options = (("box", POSITION_BOX),) if slice_name == "position" else ()
    return Settings(slice_name=slice_name, resolution=resolution, slice_options=options)


def study_sweeps(quick: bool = False) -> list[tuple[str, str, Sweep, Settings]]:
    """``(slice, name, sweep, settings)`` of the four sweeps."""
    plan = QUICK if quick else FULL
    out = []
    for slice_name in SLICES:
        settings = study_settings(slice_name, plan["resolution"][slice_name])
        for name, axes in SWEEPS.items():
            sweep = make_sweep(None, {}, [parse_vary(plan[a]) for a in axes])
            out.append((slice_name, name, sweep, settings))
    return out


@contextlib.contextmanager
def _scheduler(workers: int | None, scheduler: str | None) -> Iterator[str | None]:
    """The address every sweep uses: one LocalCluster for all four (None: in this process)."""
    if workers == 0 or scheduler is not None:
        yield scheduler
        return
    with local_cluster(workers) as cluster:
        yield cluster.scheduler_address


def run_study(
    folder: Path,
    quick: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    step: Callable[[str, Callable[[], object]], object] | None = None,
) -> list[StudySweep]:
    """Run (or resume) the four sweeps into ``folder``.

    Args:
        folder: output folder; each sweep goes to ``folder/<slice>_<name>/``.
        quick: tiny grids (tests).
        workers: LocalCluster workers for all four sweeps (0: in this process, no Dask).
        scheduler: an existing Dask cluster's address, as :func:`..run.synthesize`.
        step: ``step(label, work)`` runs and reports a piece of work (the report's progress).
    """
    step = step or (lambda label, work: work())
    out = []
    with _scheduler(workers, scheduler) as address:
        for slice_name, name, sweep, settings in study_sweeps(quick):
            target = folder / f"{slice_name}_{name}"
            resume = (target / "synthesis.zarr").exists()

            def work(sweep=sweep, settings=settings, target=target, resume=resume):
                return synthesize(
                    sweep,
                    settings,
                    target,
                    resume=resume,
                    workers=0 if address is None else None,
                    scheduler=address,
                )

            run = step(f"synthesis: {slice_name} slice, {name} sweep ({sweep.size})", work)
            out.append(StudySweep(slice_name, name, sweep, run.store.dataset()))
    return out
