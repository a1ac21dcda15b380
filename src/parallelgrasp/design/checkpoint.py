"""Checkpoints of a design search: npz files written under a temporary name, then renamed.

A checkpoint holds what identifies the run (model, slice, sample, grid, load, ...), the
per-ratio counts and torques computed so far, and, once finished, the result. Resuming a run
checks that every identifying value matches and names the first that does not.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidInput, ParallelGraspError
from ..files import atomic_write

KIND = "parallelgrasp explore checkpoint"
VERSION = 1
# Identity fields added after VERSION 1 files were first written, with the value every such
# earlier run had (a file without the field comes from a run without a torque limit).
ADDED_FIELDS: dict[str, object] = {"torque limit": None}


class ResumeMismatch(ParallelGraspError):
    """A resume file that belongs to another command, model or run."""

    def __init__(self, path: str, field: str, saved: object, current: object) -> None:
        self.path = path
        self.field, self.saved, self.current = first_difference(field, saved, current)
        super().__init__(
            f"resume file {path} is from a different run: {self.field} is {self.saved} there, "
            f"{self.current} here"
        )


def first_difference(field: str, saved: object, current: object) -> tuple[str, str, str]:
    """Where two identity values first differ (``grid.K2``, ``grid.r``), both shown briefly.

    Tables are followed key by key and lists of one length index by index, so that a long
    value cut short in the message still shows what differs; lists of two lengths say so.
    Strings are shown as they are (callers may pass text already formatted).
    """
    while True:
        if isinstance(saved, dict) and isinstance(current, dict):
            keys = sorted(set(saved) | set(current), key=str)
            differing = [k for k in keys if saved.get(k, _ABSENT) != current.get(k, _ABSENT)]
            if not differing:
                break
            key = differing[0]
            if key not in saved or key not in current:
                return (
                    f"{field}.{key}",
                    _brief(saved.get(key, _ABSENT)),
                    _brief(current.get(key, _ABSENT)),
                )
            field, saved, current = f"{field}.{key}", saved[key], current[key]
        elif isinstance(saved, list) and isinstance(current, list) and saved != current:
            if len(saved) != len(current):
                return (
                    field,
                    f"{len(saved)} values {_brief(saved)}",
                    (f"{len(current)} values {_brief(current)}"),
                )
            index = next(i for i, (a, b) in enumerate(zip(saved, current, strict=True)) if a != b)
            field, saved, current = f"{field}[{index}]", saved[index], current[index]
        else:
            break
    return field, _brief(saved), _brief(current)


_ABSENT = object()


def _brief(value: object) -> str:
    if value is _ABSENT:
        return "absent"
    return value if isinstance(value, str) else _show(value)


def digest(*arrays: object) -> str:
    """A short sha256 of texts or arrays (identifies a model or a pose grid)."""
    sha = hashlib.sha256()
    for item in arrays:
        if isinstance(item, str):
            sha.update(item.encode())
        else:
            sha.update(np.ascontiguousarray(item).tobytes())
    return sha.hexdigest()[:16]


@dataclass(frozen=True)
class Checkpoint:
    """State of a design search.

    Attributes:
        identity: what identifies the run, name -> JSON-compatible value.
        done: ``(n_r,)`` the ratios whose counts are complete.
        counts: ``(n_K2, n_K3, n_d2, n_d3, n_r)`` feasible grasps of the sample per set.
        torques: same shape, overall torque over the feasible grasps.
        seconds: search time spent so far (over every run that contributed).
        result: the final JSON summary once the run finished, else ``None``.
    """

    identity: dict[str, object]
    done: np.ndarray
    counts: np.ndarray
    torques: np.ndarray
    seconds: float
    result: dict[str, object] | None = None


def check_checkpoint_path(path: str | os.PathLike[str]) -> Path:
    """The checkpoint path, checked before any work: a ``.npz`` name in an existing folder."""
    target = Path(path)
    if target.suffix != ".npz":
        raise InvalidInput("--save", f"expected a .npz file name, got {str(path)!r}")
    if not target.parent.is_dir():
        raise InvalidInput("--save", f"no folder {str(target.parent)!r} for {str(path)!r}")
    return target


def write_checkpoint(path: str | os.PathLike[str], state: Checkpoint) -> None:
    """Write ``state`` to ``path`` atomically (a temporary file in the same folder, renamed)."""
    target = check_checkpoint_path(path)

    def write(stream) -> None:
        np.savez(
            stream,
            kind=np.array(KIND),
            version=np.array(VERSION),
            identity=np.array(json.dumps(state.identity, sort_keys=True)),
            parameters=np.array(list(state.identity.get("grid", {}))),
            done=state.done,
            feasible_counts=state.counts,
            total_torques=state.torques,
            seconds=np.array(state.seconds),
            result=np.array(json.dumps(state.result) if state.result else ""),
        )

    try:
        atomic_write(target, write, guard=True)
    except OSError as e:
        raise InvalidInput("--save", f"cannot write {path}: {e.strerror or e}") from e


def read_checkpoint(path: str | os.PathLike[str], identity: dict[str, object]) -> Checkpoint:
    """Read a checkpoint and check it belongs to the run described by ``identity``.

    The file is only read: whatever it holds, it is left as it was.

    Raises:
        InvalidInput: the file is missing, unreadable, or not a checkpoint (not an npz
            archive, a field missing or of the wrong type or shape).
        ResumeMismatch: the file is not an explore checkpoint, or a value differs.
    """
    name = str(path)
    contents = _read_archive(path)
    kind = str(contents["kind"]) if "kind" in contents else "none"
    if kind != KIND:
        raise ResumeMismatch(name, "the command", "not 'explore'", "'explore'")
    version = _scalar(contents, "version", name, int)
    if version != VERSION:
        raise ResumeMismatch(name, "the file version", version, VERSION)
    saved = _json_field(contents, "identity", name)
    if not isinstance(saved, dict):
        raise _broken(name, "identity is not a JSON object")
    saved = {**ADDED_FIELDS, **saved}
    for field, value in identity.items():
        if field not in saved or saved[field] != value:
            raise ResumeMismatch(name, field, saved.get(field, _ABSENT), value)
    grid = identity.get("grid", saved.get("grid"))
    shape = tuple(len(values) for values in grid.values()) if isinstance(grid, dict) else None
    done = _array(contents, "done", name, shape[-1:] if shape else None)
    counts = _array(contents, "feasible_counts", name, shape)
    torques = _array(contents, "total_torques", name, shape)
    if not (np.issubdtype(counts.dtype, np.integer) and (counts >= 0).all()):
        raise _broken(name, "feasible_counts are not counts (non-negative integers)")
    if not (np.issubdtype(torques.dtype, np.floating) and np.isfinite(torques).all()):
        raise _broken(name, "total_torques are not finite numbers")
    seconds = _scalar(contents, "seconds", name, float)
    if not (math.isfinite(seconds) and seconds >= 0):
        raise _broken(name, f"seconds is {seconds}")
    result = _json_field(contents, "result", name) if str(contents.get("result", "")) else None
    if result is not None and not isinstance(result, dict):
        raise _broken(name, "result is not a JSON object")
    return Checkpoint(saved, done.astype(bool), counts, torques, seconds, result)


def _broken(name: str, why: str) -> InvalidInput:
    return InvalidInput("--resume", f"{name} is not a checkpoint of explore: {why}")


def _read_archive(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """Every array of an npz file (no pickles), or one clear error."""
    name = str(path)
    target = Path(path)
    if target.is_dir():
        raise InvalidInput("--resume", f"{name} is a folder, not a checkpoint file")
    if not target.exists():
        raise InvalidInput("--resume", f"no such file {name}")
    try:
        if not zipfile.is_zipfile(target):
            raise _broken(name, "not an npz archive")
        _check_declared_sizes(target, name)
        with np.load(target, allow_pickle=False) as data:
            return {key: data[key] for key in data.files}
    except InvalidInput:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error, KeyError) as e:
        raise InvalidInput("--resume", f"cannot read {name}: {e}") from e


def _check_declared_sizes(target: Path, name: str) -> None:
    """Each array's header against its data: a damaged header must not read as a huge array.

    A header declaring 10^11 elements would otherwise be allocated first ("out of memory").
    """
    with zipfile.ZipFile(target) as archive:
        for info in archive.infolist():
            with archive.open(info) as stream:
                version = np.lib.format.read_magic(stream)
                read = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                        else np.lib.format.read_array_header_2_0)  # fmt: skip
                shape, _, dtype = read(stream)
            declared = math.prod(shape) * dtype.itemsize
            if declared > info.file_size:
                raise _broken(name, f"{info.filename} declares {declared:,} bytes of data in "
                              f"{info.file_size:,}: a damaged file")  # fmt: skip


def _field(contents: dict[str, np.ndarray], key: str, name: str) -> np.ndarray:
    if key not in contents:
        raise _broken(name, f"no {key!r} field")
    return contents[key]


def _scalar(contents: dict[str, np.ndarray], key: str, name: str, kind: type):
    value = _field(contents, key, name)
    try:
        if value.shape != ():
            raise ValueError(f"shape {value.shape}")
        return kind(value)
    except (TypeError, ValueError) as e:
        raise _broken(name, f"{key} is not a single number ({e})") from e


def _json_field(contents: dict[str, np.ndarray], key: str, name: str) -> object:
    value = _field(contents, key, name)
    if value.shape != () or value.dtype.kind != "U":
        raise _broken(name, f"{key} is not a text")
    try:
        return json.loads(str(value))
    except json.JSONDecodeError as e:
        raise _broken(name, f"{key} is not JSON ({e.msg})") from e
    except RecursionError as e:  # json recurses into nested lists and objects
        raise _broken(name, f"{key} is nested too deeply to be an identity") from e


def _array(
    contents: dict[str, np.ndarray], key: str, name: str, shape: tuple[int, ...] | None
) -> np.ndarray:
    value = _field(contents, key, name)
    if value.dtype.kind not in "biuf" or (shape is not None and value.shape != shape):
        raise _broken(
            name, f"{key} has shape {value.shape} and type {value.dtype}, expected {shape}"
        )
    return value


def _show(value: object) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
