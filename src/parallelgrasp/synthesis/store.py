"""The sweep's results on disk: an xarray Dataset in a zarr store, written cell by cell.

The store is created whole before any work (every variable filled with its "not yet" value),
then each batch of finished geometries is written, every variable first and ``status`` last.
zarr replaces a chunk file by renaming a complete temporary one, so a run killed at any moment
leaves every cell either complete (``status`` set) or pending, and ``--resume`` recomputes
exactly the pending ones. A chunk holds up to :data:`CHUNK_CELLS` neighbouring geometries (in
grid order): a batch's write touches a few small files per variable, not one per geometry.
Why a geometry is invalid goes to ``invalid.json`` beside the store (text does not have a
stable zarr v3 type).
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from ..design import ResumeMismatch
from ..errors import InvalidInput
from ..files import atomic_write
from .sweep import Sweep

STORE_NAME = "synthesis.zarr"
INVALID_NAME = "invalid.json"
FIGURE_PATTERN = "feasible_*.png"  # synthesis.figures.write_heat_maps's names
PENDING, DONE, INVALID = 0, 1, 2
CHUNK_CELLS = 1024  # geometries a chunk: 8 kB a variable, rewritten whole by a write into it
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


def check_folder(folder: Path, resume: bool, outputs: Sequence[str] = ()) -> None:
    """The output folder's checks, cheap and before any work.

    Without ``resume`` the folder must be new, empty of what a sweep writes (the store,
    ``invalid.json``, the figures and ``outputs``: a user's file of such a name would be
    overwritten); with it, it must hold a store (whose contents :meth:`SweepStore.open_existing`
    then checks).

    Raises:
        InvalidInput: a file where the folder should be, a place that cannot be written, a
            folder holding files of those names, or (with ``resume``) no store.
    """
    if folder.exists() and not folder.is_dir():
        raise InvalidInput("--out", f"{folder} is a file, not a folder")
    ancestor = folder
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise InvalidInput("--out", f"cannot write in {ancestor}")
    store = folder / STORE_NAME
    is_store = (store / "zarr.json").is_file()
    if store.exists() and not is_store:
        verb = "cannot resume" if resume else "cannot write"
        raise InvalidInput(
            "--resume" if resume else "--out", f"{verb}: {store} is not a sweep store (it has no "
            "zarr.json); remove it or choose another --out"
        )  # fmt: skip
    if resume:
        if not is_store:
            raise InvalidInput("--resume", f"nothing to resume: {store} does not exist")
        return
    if is_store:
        raise InvalidInput(
            "--out", f"{folder} already holds {STORE_NAME}: add --resume or choose another"
        )
    names = (INVALID_NAME, FIGURE_PATTERN, *outputs)
    found = sorted({p.name for name in names for p in folder.glob(name)}) if folder.is_dir() else []
    if found:
        raise InvalidInput(
            "--out", f"{folder} holds {', '.join(found)}, which the sweep would overwrite; "
            "choose another folder"
        )  # fmt: skip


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


def chunk_shape(shape: Sequence[int], cells: int = CHUNK_CELLS) -> tuple[int, ...]:
    """Chunks of at most ``cells`` geometries, whole trailing axes first (C order)."""
    out = []
    for size in reversed(shape):
        take = max(1, min(size, cells))
        out.append(take)
        cells = cells // take if take == size else 1
    return tuple(reversed(out))


def _blank(kind: str, shape: tuple[int, ...]) -> np.ndarray:
    return np.full(shape, -1, np.int64) if kind == "count" else np.full(shape, np.nan)


def _cells(indices: Sequence[tuple[int, ...]]) -> tuple[np.ndarray, ...]:
    """Grid indices as one index array per axis (zarr's ``vindex``)."""
    return tuple(np.array(axis, dtype=np.int64) for axis in zip(*indices, strict=True))


def _flat(record: dict[str, object]) -> dict[str, object]:
    """A record's values by variable name (``best_design`` spread into ``best_<name>``)."""
    values = dict(record)
    for name, value in (values.pop("best_design", None) or {}).items():
        values[f"best_{name}"] = value
    return values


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
        encoding = {name: {"chunks": chunk_shape(shape)} for name in dataset.data_vars}
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            dataset.to_zarr(self.path, mode="w-", encoding=encoding, consolidated=False)
        except OSError as e:
            raise InvalidInput("--out", f"cannot write {self.path}: {e.strerror or e}") from e
        self._open()

    def open_existing(self, identity: dict[str, object]) -> None:
        """Open a store to resume, after checking it belongs to this sweep and reads whole.

        Every variable is read once (a store is a few bytes a geometry): a damaged one is found
        here, before any work, not after it.

        Raises:
            InvalidInput: no store there, or a damaged one; ResumeMismatch: a store of another
                sweep.
        """
        check_folder(self.folder, resume=True)
        try:
            self._open()
            saved = json.loads(self._group.attrs.get("identity", "{}"))
        except Exception as e:  # zarr and json raise many kinds for a damaged file
            raise self._damaged(e) from e
        if not isinstance(saved, dict):
            raise self._damaged(ValueError("its identity is not a JSON object"))
        for key in sorted(set(identity) | set(saved)):
            if saved.get(key) != identity.get(key):
                raise ResumeMismatch(str(self.path), key, saved.get(key), identity.get(key))
        self._check_arrays()
        invalid = self.folder / INVALID_NAME
        if invalid.is_file():
            try:
                self._invalid = json.loads(invalid.read_text())
            except (OSError, ValueError, RecursionError) as e:
                raise self._damaged(e, invalid) from e
            if not isinstance(self._invalid, dict):
                raise self._damaged(ValueError("not a JSON object"), invalid)

    def _check_arrays(self) -> None:
        """Read every variable: its shape, its type and (status) its values."""
        for name, (kind, _) in {"status": ("status", ""), **self.variables}.items():
            try:
                values = np.asarray(self._group[name][...])
            except Exception as e:  # a chunk garbled, emptied or removed; a variable missing
                raise self._damaged(e) from e
            expected = {"status": "i", "count": "i", "share": "f"}[kind]
            if values.shape != self.sweep.shape or values.dtype.kind != expected:
                raise self._damaged(ValueError(
                    f"{name} is {values.dtype} of shape {values.shape}, expected "
                    f"{self.sweep.shape}"
                ))  # fmt: skip
            if name == "status" and not np.isin(values, (PENDING, DONE, INVALID)).all():
                raise self._damaged(ValueError("status holds values other than 0, 1, 2"))

    def _damaged(self, error: Exception, path: Path | None = None) -> InvalidInput:
        reason = f"{type(error).__name__}: {error}" if str(error) else type(error).__name__
        return InvalidInput(
            "--resume", f"{path or self.path} is damaged ({reason}); remove the folder's "
            "sweep and run again without --resume"
        )  # fmt: skip

    def _open(self) -> None:
        import zarr

        self._group = zarr.open_group(str(self.path), mode="r+", zarr_format=3)

    def status(self) -> np.ndarray:
        """``sweep.shape`` int8: pending, done or invalid per geometry."""
        with self._reading():
            return np.asarray(self._group["status"][...])

    def pending(self) -> list[tuple[int, ...]]:
        """The geometries still to compute, in grid order."""
        return [tuple(int(i) for i in index) for index in np.argwhere(self.status() == PENDING)]

    def write(self, index: tuple[int, ...], record: dict[str, object]) -> None:
        """Store one geometry's record (from :func:`.evaluate.evaluate_task`), status last."""
        self.write_many([index], [record])

    def write_many(
        self, indices: Sequence[tuple[int, ...]], records: Sequence[dict[str, object]]
    ) -> None:
        """Store several geometries' records: each variable in one call, ``status`` last.

        A record with an ``error`` marks its geometry invalid instead.
        """
        failed = {i: str(r["error"]) for i, r in zip(indices, records, strict=True) if "error" in r}
        self.mark_invalid_many(failed)
        done = [(i, _flat(r)) for i, r in zip(indices, records, strict=True) if "error" not in r]
        if not done:
            return
        cells = _cells([index for index, _ in done])
        with self._reading():  # a write reads the chunks it changes part of
            for name in self.variables:
                array = self._group[name]
                array.vindex[cells] = np.array([values[name] for _, values in done], array.dtype)
            self._group["status"].vindex[cells] = np.full(len(done), DONE, np.int8)

    def mark_invalid(self, index: tuple[int, ...], reason: str) -> None:
        """Record an invalid geometry and why (the reason first, then its status)."""
        self.mark_invalid_many({index: reason})

    def mark_invalid_many(self, reasons: dict[tuple[int, ...], str]) -> None:
        """Record invalid geometries and why: every reason first, then their status."""
        if not reasons:
            return
        known = dict(self._invalid)
        self._invalid.update({",".join(map(str, i)): text for i, text in reasons.items()})
        if self._invalid != known:
            text = json.dumps(self._invalid, indent=1, sort_keys=True).encode()
            atomic_write(self.folder / INVALID_NAME, lambda stream: stream.write(text))
        status = np.full(len(reasons), INVALID, np.int8)
        self._group["status"].vindex[_cells(list(reasons))] = status

    def invalid_reasons(self) -> dict[tuple[int, ...], str]:
        """Index -> why, for every invalid geometry."""
        return {tuple(int(i) for i in key.split(",")): text for key, text in self._invalid.items()}

    def mark_complete(self) -> None:
        """Note in the store that every geometry has been computed."""
        self._group.attrs["complete"] = 1

    def dataset(self):
        """The whole store as an in-memory :class:`xarray.Dataset`."""
        import xarray as xr

        with self._reading(), xr.open_zarr(self.path, consolidated=False) as dataset:
            return dataset[["status", *self.variables]].load()

    @contextlib.contextmanager
    def _reading(self) -> Iterator[None]:
        """A store damaged while the sweep runs (a chunk garbled meanwhile) is one line.

        Each cell is written whole or not at all: what the store held stays resumable.
        """
        try:
            yield
        except Exception as e:  # zarr and its codecs raise many kinds for a damaged file
            raise InvalidInput(
                "--out", f"{self.path} was damaged while the sweep ran ({type(e).__name__}: "
                f"{e}); its completed cells stand: remove the damaged part or run again"
            ) from e  # fmt: skip
