"""The JSON of ``parallelgrasp synthesize`` and the best geometry, from the stored Dataset."""

from __future__ import annotations

import numpy as np

from .run import SynthesisRun
from .store import DONE


def _nested(values: np.ndarray, valid: np.ndarray, kind: type) -> list:
    """Nested lists shaped like the grid; None where a geometry has no value."""
    pairs = zip(values.reshape(-1), valid.reshape(-1), strict=True)
    flat = [kind(v) if ok else None for v, ok in pairs]
    return np.array(flat, dtype=object).reshape(values.shape).tolist()


def best_index(dataset, variable: str) -> tuple[int, ...] | None:
    """The grid index of the largest ``variable`` among computed geometries (first if tied)."""
    done = dataset["status"].values == DONE
    if not done.any():
        return None
    values = np.where(done, dataset[variable].values, -np.inf)
    return tuple(int(i) for i in np.unravel_index(int(np.argmax(values)), values.shape))


def best_geometry(run: SynthesisRun, dataset) -> dict[str, object] | None:
    """The geometry with the largest feasible share (with the search's winner, if searched)."""
    variable = "best_percent" if run.settings.search == "springs" else "feasible_percent"
    index = best_index(dataset, variable)
    if index is None:
        return None
    cell = dataset.isel({name: i for name, i in zip(run.sweep.names, index, strict=True)})
    out = {
        "index": list(index),
        "values": run.sweep.values_at(index),
        "parameters": run.sweep.parameters_at(index),
        "kinematic_count": int(cell["kinematic_count"]),
        "feasible_percent": float(cell["feasible_percent"]),
    }
    if run.store.design_names is not None:
        out["best_percent"] = float(cell["best_percent"])
        out["best_design"] = {n: float(cell[f"best_{n}"]) for n in run.store.design_names}
    return out


def sweep_summary(run: SynthesisRun, dataset) -> dict[str, object]:
    """The JSON object: names, values, the grids of counts and shares, and how they were made.

    ``kinematic_count``, ``feasible_percent`` (and with the spring search ``best_percent`` and
    ``best_design``) are nested lists shaped like the grid (first parameter outermost), None
    for an invalid geometry.
    """
    done = dataset["status"].values == DONE
    out: dict[str, object] = {
        "parameters": list(run.sweep.names),
        "values": [list(v.values) for v in run.sweep.varied],
        "kinematic_count": _nested(dataset["kinematic_count"].values, done, int),
        "feasible_count": _nested(dataset["feasible_count"].values, done, int),
        "sample_count": _nested(dataset["sample_count"].values, done, int),
        "feasible_percent": _nested(dataset["feasible_percent"].values, done, float),
    }
    if run.store.design_names is not None:
        out["best_percent"] = _nested(dataset["best_percent"].values, done, float)
        designs = np.empty(done.shape, dtype=object)
        for index in np.ndindex(done.shape):
            designs[index] = (
                {n: float(dataset[f"best_{n}"].values[index]) for n in run.store.design_names}
                if done[index]
                else None
            )
        out["best_design"] = designs.tolist()
    reasons = run.store.invalid_reasons()
    out.update(
        {
            "geometries": run.sweep.size,
            "computed": run.computed,
            "invalid": [
                {"values": run.sweep.values_at(index), "reason": reasons[index]}
                for index in sorted(reasons)
            ],
            "best_geometry": best_geometry(run, dataset),
            "model": run.sweep.model,
            "fixed_parameters": dict(run.sweep.fixed),
            "settings": run.settings.describe(),
            "store": str(run.store.path),
            "seconds": run.seconds,
            "work_seconds": run.work_seconds,
            "cpu_seconds": run.cpu_seconds,
            "geometries_per_second": run.geometries_per_second,
            "workers": None if run.cluster is None else run.cluster.workers,
            "scheduler": None if run.cluster is None else run.cluster.scheduler,
            "dashboard": None if run.cluster is None else run.cluster.dashboard,
        }
    )
    return out
