"""The sweep's results on disk: an xarray Dataset in a zarr store, written cell by cell.

The store is created whole before any work (every variable filled with its "not yet" value,
one chunk a geometry), then each finished geometry is written into its own chunks, its
``status`` last. zarr replaces a chunk file by renaming a complete temporary one, so a run
killed at any moment leaves every cell either complete (``status`` set) or pending, and
``--resume`` recomputes exactly the pending ones. Why a geometry is invalid goes to
``invalid.json`` beside the store (text does not have a stable zarr v3 type).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..design import ResumeMismatch
from ..errors import InvalidInput
from ..files import atomic_write
from .sweep import Sweep

STORE_NAME = "synthesis.zarr"
INVALID_NAME = "invalid.json"
PENDING, DONE, INVALID = 0, 1, 2
STATUS_MEANING = "0 pending, 1 done, 2 invalid geometry (reason in invalid.json)"

# name -> description; counts are int64 (-1 until computed), shares float64 (NaN until then)
COUNTS = {
    "kinematic_count": "poses of the slice in the kinematic workspace",
    "sample_count": "poses of the slice",
    "feasible_count": "poses in the feasible workspace with the model's springs",
    "singular_count": "reachable poses where the actuation is singular",
}
SHARES = {"feasible_percent": "feasible / kinematic x 100 with the model's springs"}
SEARCH_COUNTS = {"best_sample_feasible": "feasible sampled grasps of the search's winner"}
SEARCH_SHARES = {"best_percent": "feasible / kinematic x 100 with the search's winner"}


def _variables(design_names: Sequence[str] | None) -> dict[str, tuple[str, str]]:
    """Every data variable: name -> (kind, description); kind ``count`` or ``share``."""
    out = {name: ("count", text) for name, text in COUNTS.items()}
    out.update({name: ("share", text) for name, text in SHARES.items()})
    if design_names is not None:
        out.update({name: ("count", text) for name, text in SEARCH_COUNTS.items()})
        out.update({name: ("share", text) for name, text in SEARCH_SHARES.items()})
        for name in design_names:
            out[f"best_{name}"] = ("share", f"{name} of the search's winner")
    return out


def _blank(kind: str, shape: tuple[int, ...]) -> np.ndarray:
    return np.full(shape, -1, np.int64) if kind == "count" else np.full(shape, np.nan)


class SweepStore:
    """An open store of one sweep.

    Attributes:
        folder: the output folder; the store is ``folder / STORE_NAME``.
        sweep: the geometries.
        design_names: the searched parameters (None without the spring search).
    """

    def __init__(self, folder: Path, sweep: Sweep, design_names: Sequence[str] | None) -> None:
        self.folder = folder
        self.sweep = sweep
        self.design_names = None if design_names is None else tuple(design_names)
        self._group = None
        self._invalid: dict[str, str] = {}

    @property
    def path(self) -> Path:
        """The zarr store."""
        return self.folder / STORE_NAME

    @property
    def variables(self) -> dict[str, tuple[str, str]]:
        """Every data variable: name -> (kind, description)."""
        return _variables(self.design_names)

    def create(self, identity: dict[str, object]) -> None:
        """Write the empty store (every cell pending).

        Raises:
            InvalidInput: the folder cannot be written.
        """
        import xarray as xr

        shape = self.sweep.shape
        dims = self.sweep.names
        data = {"status": (dims, np.zeros(shape, np.int8), {"meaning": STATUS_MEANING})}
        for name, (kind, text) in self.variables.items():
            data[name] = (dims, _blank(kind, shape), {"description": text})
        coords = {v.name: (v.name, np.array(v.values)) for v in self.sweep.varied}
        attrs = {"identity": json.dumps(identity, sort_keys=True), "complete": 0}
        dataset = xr.Dataset(data, coords=coords, attrs=attrs)
        encoding = {name: {"chunks": (1,) * len(shape)} for name in dataset.data_vars}
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            dataset.to_zarr(self.path, mode="w-", encoding=encoding, consolidated=False)
        except OSError as e:
            raise InvalidInput("--out", f"cannot write {self.path}: {e.strerror or e}") from e
        self._open()

    def open_existing(self, identity: dict[str, object]) -> None:
        """Open a store to resume, after checking it belongs to this sweep.

        Raises:
            InvalidInput: no store there; ResumeMismatch: a store of another sweep.
        """
        if not (self.path / "zarr.json").is_file():
            raise InvalidInput("--resume", f"nothing to resume: {self.path} does not exist")
        self._open()
        saved = json.loads(self._group.attrs.get("identity", "{}"))
        for key in sorted(set(identity) | set(saved)):
            if saved.get(key) != identity.get(key):
                raise ResumeMismatch(str(self.path), key, saved.get(key), identity.get(key))
        invalid = self.folder / INVALID_NAME
        if invalid.is_file():
            self._invalid = json.loads(invalid.read_text())

    def _open(self) -> None:
        import zarr

        self._group = zarr.open_group(str(self.path), mode="r+", zarr_format=3)

    def status(self) -> np.ndarray:
        """``sweep.shape`` int8: pending, done or invalid per geometry."""
        return np.asarray(self._group["status"][...])

    def pending(self) -> list[tuple[int, ...]]:
        """The geometries still to compute, in grid order."""
        return [tuple(int(i) for i in index) for index in np.argwhere(self.status() == PENDING)]

    def write(self, index: tuple[int, ...], record: dict[str, object]) -> None:
        """Store one geometry's record (from :func:`.evaluate.evaluate_task`), status last."""
        if "error" in record:
            self.mark_invalid(index, str(record["error"]))
            return
        values = dict(record)
        for name, value in (values.pop("best_design", None) or {}).items():
            values[f"best_{name}"] = value
        for name in self.variables:
            self._group[name][index] = values[name]
        self._group["status"][index] = DONE

    def mark_invalid(self, index: tuple[int, ...], reason: str) -> None:
        """Record an invalid geometry and why (the reason first, then its status)."""
        key = ",".join(map(str, index))
        if self._invalid.get(key) != reason:
            self._invalid[key] = reason
            text = json.dumps(self._invalid, indent=1, sort_keys=True).encode()
            atomic_write(self.folder / INVALID_NAME, lambda stream: stream.write(text))
        self._group["status"][index] = INVALID

    def invalid_reasons(self) -> dict[tuple[int, ...], str]:
        """Index -> why, for every invalid geometry."""
        return {tuple(int(i) for i in key.split(",")): text for key, text in self._invalid.items()}

    def mark_complete(self) -> None:
        """Note in the store that every geometry has been computed."""
        self._group.attrs["complete"] = 1

    def dataset(self):
        """The whole store as an in-memory :class:`xarray.Dataset`."""
        import xarray as xr

        with xr.open_zarr(self.path, consolidated=False) as dataset:
            return dataset[["status", *self.variables]].load()
