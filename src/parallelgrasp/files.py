"""Users' files: text read with its reason for refusal, numbers read strictly, atomic output.

:func:`read_text` and :func:`parse_float` read what a user wrote (a model, a sidecar, a CSV, a
flag's value) and say why it is refused. Output is written to a temporary file in the target's
folder, renamed when complete.

A process killed by SIGKILL cannot clean up after itself. Two things make sure nothing of it
stays: long jobs hand their temporary paths to a small watcher process
(:func:`make_temporary`) that removes them when the job dies, however it dies; and
temporary names carry the writing process's id (``.map.npz.<pid>.<random>.tmp``), so that a
later run can tell the leftovers of a dead process from the work of one still running and
remove only the former (should the watcher have been killed too).
"""

from __future__ import annotations

import atexit
import contextlib
import json
import os
import re
import secrets
import shutil
import subprocess
import sys
import threading
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from .errors import UnreadableFile

# Decimal numbers as people and programs write them. Python's float() accepts more: "1_0" is
# 10, Unicode digits, surrounding whitespace; none of them is meant in a CSV cell or a flag.
_NUMBER = re.compile(
    r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)", re.IGNORECASE
)


def parse_float(text: str) -> float:
    """A number written in decimal (``-1.5e-3``, ``inf``, ``nan``), without ``float``'s extras.

    Raises:
        ValueError: anything else, an underscore (``1_0``) or a non-ASCII digit included.
    """
    if not isinstance(text, str) or not _NUMBER.fullmatch(text):
        raise ValueError(f"not a number: {text!r}")
    return float(text)


# The largest text file a user gives (a URDF, a trajectory): the largest bundled URDF is about
# 100 kB; a file past this is not what was meant, and reading it whole would cost its size.
MAX_TEXT_BYTES = 64_000_000


def read_text(path: str | os.PathLike[str], max_bytes: int | None = MAX_TEXT_BYTES) -> str:
    """The UTF-8 text of a file a user gave (a model, a sidecar, a CSV).

    Args:
        path: the file.
        max_bytes: refuse a larger file (read no further than one byte past it); None: any.

    Raises:
        UnreadableFile: missing, a folder, unreadable, larger than ``max_bytes``, or not UTF-8
            (naming the first byte that is not).
    """
    path = Path(path)
    try:
        with open(path, "rb") as stream:
            data = stream.read() if max_bytes is None else stream.read(max_bytes + 1)
    except FileNotFoundError as e:
        raise UnreadableFile(str(path), "file not found") from e
    except IsADirectoryError as e:
        raise UnreadableFile(str(path), "is a folder, not a file") from e
    except OSError as e:
        raise UnreadableFile(str(path), f"cannot read: {e.strerror or e}") from e
    if max_bytes is not None and len(data) > max_bytes:
        raise UnreadableFile(str(path), f"larger than {max_bytes:,} bytes; is it the right file?")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise UnreadableFile(str(path), f"not a text file (byte {e.start} is not UTF-8)") from e


def _umask() -> int:
    mask = os.umask(0o022)  # reading the umask means setting it; put it straight back
    os.umask(mask)
    return mask


def process_alive(pid: int) -> bool:
    """Whether a process with this id exists (another user's counts as alive)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


def owned_prefix(prefix: str) -> str:
    """``prefix`` with this process's id: ``".map.npz."`` -> ``".map.npz.1234."``."""
    return f"{prefix}{os.getpid()}."


def remove_leftovers(folder: str | os.PathLike[str], prefix: str, suffix: str = "") -> list[Path]:
    """Remove files and folders ``<prefix><pid>.<random><suffix>`` of processes now dead.

    Args:
        folder: where to look (nothing happens if it does not exist).
        prefix: the name before the process id, as given to :func:`owned_prefix`.
        suffix: the name's end after the random part (``".tmp"``).

    Returns:
        The paths removed.
    """
    pattern = re.compile(re.escape(prefix) + r"(\d+)\.[A-Za-z0-9_]+" + re.escape(suffix) + "$")
    removed = []
    try:
        entries = list(Path(folder).iterdir())
    except OSError:
        return removed
    for entry in entries:
        match = pattern.match(entry.name)
        if not match or process_alive(int(match.group(1))):
            continue
        with contextlib.suppress(OSError):
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
            removed.append(entry)
    return removed


# The watcher: reads ["+", path] / ["-", path] lines (and ["k+", mark] / ["k-", mark] of
# lifeline.py) until its stdin closes, which happens when this process ends, normally or
# killed; it then removes the paths still registered and SIGKILLs every process whose initial
# environment holds a mark still registered (/proc/<pid>/environ: what the process inherited,
# whatever it did since).
_WATCHER = """
import json, os, shutil, signal, sys
signal.signal(signal.SIGINT, signal.SIG_IGN)
paths, marks = set(), set()
for line in sys.stdin:
    try:
        op, value = json.loads(line)
    except ValueError:
        continue
    group = marks if op.startswith("k") else paths
    (group.add if op.endswith("+") else group.discard)(value)
for path in paths:
    if os.path.isdir(path) and not os.path.islink(path):
        shutil.rmtree(path, ignore_errors=True)
    elif os.path.lexists(path):
        try:
            os.unlink(path)
        except OSError:
            pass
marks = {mark.encode() for mark in marks}
rounds = 3 if marks and os.path.isdir("/proc") else 0  # Linux: /proc/<pid>/environ
for _ in range(rounds):  # again: a process may have started one as it died
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/environ", "rb") as stream:
                found = set(stream.read().split(b"\\0")) & marks
            if found and int(pid) != os.getpid():
                os.kill(int(pid), signal.SIGKILL)
        except (OSError, ValueError):
            pass
"""
_watcher: subprocess.Popen | None = None
_watcher_lock = threading.Lock()


def _tell_watcher(op: str, path: str) -> None:
    global _watcher
    with _watcher_lock:
        if _watcher is None or _watcher.poll() is not None:
            try:  # its own session: a signal to our process group does not reach it
                _watcher = subprocess.Popen(
                    [sys.executable, "-I", "-S", "-c", _WATCHER],
                    stdin=subprocess.PIPE,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                    start_new_session=True,
                )
            except OSError:
                _watcher = None
                return  # no watcher: the pid in the name still lets a later run clean up
        try:
            _watcher.stdin.write((json.dumps([op, path]) + "\n").encode())
            _watcher.stdin.flush()
        except (OSError, ValueError):
            pass


@atexit.register
def _stop_watcher() -> None:
    """At a normal exit, close the watcher's pipe and let it finish (it removes nothing then)."""
    if _watcher is not None and _watcher.poll() is None:
        with contextlib.suppress(OSError, ValueError):
            _watcher.stdin.close()
        with contextlib.suppress(subprocess.TimeoutExpired):
            _watcher.wait(timeout=2.0)


def watch(op: str, value: str) -> None:
    """Tell the watcher something to undo when this process ends (see :func:`make_temporary`).

    Args:
        op: ``"+"``/``"-"`` a path to remove, ``"k+"``/``"k-"`` a process mark
            (:mod:`parallelgrasp.lifeline`).
        value: the absolute path, or the mark (``NAME=VALUE`` as in ``/proc/<pid>/environ``).
    """
    _tell_watcher(op, value)


def make_temporary(
    folder: str | os.PathLike[str],
    prefix: str,
    suffix: str = "",
    directory: bool = False,
    guard: bool = False,
) -> tuple[int | None, Path]:
    """Create ``<folder>/<prefix><pid>.<random><suffix>``, a file (mode 0600) or a folder (0700).

    Args:
        folder: where.
        prefix: the name before this process's id (and a random part).
        suffix: the name's end after the random part.
        directory: a folder instead of a file.
        guard: hand the path to the watcher first, so that it is removed should this process
            die before :func:`release` (even by SIGKILL, even right after the creation).

    Returns:
        The open file descriptor (None for a folder) and the path.
    """
    for _ in range(100):
        path = Path(folder) / f"{owned_prefix(prefix)}{secrets.token_hex(4)}{suffix}"
        if guard:
            _tell_watcher("+", os.path.abspath(path))
        try:
            if directory:
                os.mkdir(path, 0o700)
                return None, path
            return os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), path
        except FileExistsError:
            if guard:
                release(path)
        except BaseException:
            if guard:
                release(path)
            raise
    raise FileExistsError(f"no free temporary name in {folder}")


def release(path: str | os.PathLike[str]) -> None:
    """Take a path of :func:`make_temporary` off the watcher's list (it is done with)."""
    _tell_watcher("-", os.path.abspath(path))


def atomic_write(
    path: str | os.PathLike[str], write: Callable[[BinaryIO], None], guard: bool = False
) -> Path:
    """Write a file so that readers see the old one or the complete new one, never a part.

    Args:
        path: the target file.
        write: fills the binary stream it is given.
        guard: hand the temporary file to the watcher of :func:`make_temporary` (for long
            jobs: nothing stays behind even after a SIGKILL).

    Returns:
        The target path.

    Raises:
        OSError: the folder is missing or not writable, or the write failed; any earlier file
            at ``path`` is then untouched and no temporary file is left behind. Temporary
            files of earlier writers of ``path`` that were killed are removed first.
    """
    target = Path(path)
    remove_leftovers(target.parent, f".{target.name}.", ".tmp")
    handle, temporary = make_temporary(target.parent, f".{target.name}.", ".tmp", guard=guard)
    try:
        with os.fdopen(handle, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o666 & ~_umask())  # make_temporary makes 0600; outputs are shared
        os.replace(temporary, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise
    finally:
        if guard:
            release(temporary)
    return target
