"""Checkpoints of a design search: npz files written under a temporary name, then renamed.

A checkpoint holds what identifies the run (model, slice, sample, grid, load, ...), the
per-ratio counts and torques computed so far, and, once finished, the result. Resuming a run
checks that every identifying value matches and names the first that does not.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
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
        self.field = field
        self.saved = saved
        self.current = current
        super().__init__(
            f"resume file {path} is from a different run: {field} is {saved} there, {current} here"
        )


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
        atomic_write(target, write)
    except OSError as e:
        raise InvalidInput("--save", f"cannot write {path}: {e.strerror or e}") from e


def read_checkpoint(path: str | os.PathLike[str], identity: dict[str, object]) -> Checkpoint:
    """Read a checkpoint and check it belongs to the run described by ``identity``.

    Raises:
        InvalidInput: the file is missing or unreadable.
        ResumeMismatch: the file is not an explore checkpoint, or a value differs.
    """
    name = str(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            contents = {key: data[key] for key in data.files}
    except FileNotFoundError as e:
        raise InvalidInput("--resume", f"no such file {name}") from e
    except (OSError, ValueError, zipfile.BadZipFile) as e:
        raise InvalidInput("--resume", f"cannot read {name}: {e}") from e
    kind = str(contents.get("kind", "none"))
    if kind != KIND:
        raise ResumeMismatch(name, "the command", "not 'explore'", "'explore'")
    if int(contents["version"]) != VERSION:
        raise ResumeMismatch(name, "the file version", int(contents["version"]), VERSION)
    saved = {**ADDED_FIELDS, **json.loads(str(contents["identity"]))}
    for field, value in identity.items():
        if field not in saved or saved[field] != value:
            raise ResumeMismatch(name, field, _show(saved.get(field)), _show(value))
    result = str(contents["result"])
    return Checkpoint(
        saved,
        contents["done"].astype(bool),
        contents["feasible_counts"],
        contents["total_torques"],
        float(contents["seconds"]),
        json.loads(result) if result else None,
    )


def _show(value: object) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
