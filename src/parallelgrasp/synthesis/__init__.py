"""Dimensional synthesis: sweep hand geometries on Dask, results in an xarray/zarr store."""

from .evaluate import SEARCHES, Settings, evaluate, evaluate_task
from .run import GeometryFailed, SynthesisRun, synthesize
from .store import STORE_NAME, SweepStore
from .sweep import Sweep, Varied, make_sweep, parse_vary

__all__ = [
    "SEARCHES",
    "STORE_NAME",
    "GeometryFailed",
    "Settings",
    "Sweep",
    "SweepStore",
    "SynthesisRun",
    "Varied",
    "evaluate",
    "evaluate_task",
    "make_sweep",
    "parse_vary",
    "synthesize",
]
