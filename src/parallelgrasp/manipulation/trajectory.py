"""Paths as CSV files a controller can read: one row a step, named columns.

Columns: ``step``, the pose ``px py pz yaw pitch roll``, per actuator ``<name>_position``
(its coordinate s [rad]) and ``<name>_effort``, per joint ``<joint>`` [rad],
``friction_margin``, ``max_torque`` and ``feasible`` (0/1). Steps without a grasp hold empty
cells. :func:`read_actuator_csv` reads the ``<name>_position`` columns back (extra columns
are ignored), so a written path can be played with ``manipulate --actuator-path``.
"""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path

import numpy as np

from ..errors import InvalidInput, UnreadableFile
from ..files import atomic_write, parse_float, read_text
from ..model import HandModel
from .evaluate import ManipulationPath

POSE_COLUMNS = ("px", "py", "pz", "yaw", "pitch", "roll")
POSITION_SUFFIX = "_position"
EFFORT_SUFFIX = "_effort"


def path_columns(hand: HandModel, path: ManipulationPath) -> list[str]:
    """The CSV header of a path."""
    return [
        "step",
        *POSE_COLUMNS,
        *(f"{name}{POSITION_SUFFIX}" for name in path.actuator_names),
        *(f"{name}{EFFORT_SUFFIX}" for name in path.actuator_names),
        *hand.joint_names,
        "friction_margin",
        "max_torque",
        "feasible",
    ]


def _cell(value: float) -> str:
    return repr(float(value)) if math.isfinite(value) else ""


def path_csv(hand: HandModel, path: ManipulationPath) -> str:
    """The CSV text of a path (full double precision, empty cells for missing values)."""
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(path_columns(hand, path))
    for step in range(path.count):
        numbers = np.concatenate(
            [
                path.poses[step],
                path.actuator_positions[step],
                path.actuator_efforts[step],
                path.joint_angles[step],
                [path.friction_margin[step], path.max_torque[step]],
            ]
        )
        writer.writerow([step, *(_cell(v) for v in numbers), int(path.feasible[step])])
    return stream.getvalue()


def write_path_csv(hand: HandModel, path: ManipulationPath, target: str | os.PathLike[str]) -> Path:
    """Write :func:`path_csv` atomically (a reader sees the old file or the whole new one).

    Raises:
        InvalidInput: not a ``.csv`` name, or the file cannot be written.
    """
    target = Path(target)
    if target.suffix.lower() != ".csv":
        raise InvalidInput("--out", f"expected a .csv file name, got {str(target)!r}")
    text = path_csv(hand, path).encode()
    try:
        return atomic_write(target, lambda stream: stream.write(text))
    except OSError as e:
        raise InvalidInput("--out", f"cannot write {target}: {e.strerror}") from e


def read_actuator_csv(source: str | os.PathLike[str], names: tuple[str, ...]) -> np.ndarray:
    """``(K, a)`` actuator coordinates of a CSV file with a ``<name>_position`` column each.

    A column named just ``<name>`` is accepted too (not both). Numbers are decimal
    (:func:`parallelgrasp.files.parse_float`: ``1_0`` is refused, not read as 10).

    Raises:
        InvalidInput: a missing, unreadable or non-UTF-8 file; a column missing or named twice;
            a row with more or fewer cells than the header, or a cell that is not a number; no
            rows; NaN or infinite values.
    """
    path = Path(source)
    label = "--actuator-path"
    try:
        text = read_text(path)  # at most files.MAX_TEXT_BYTES
    except UnreadableFile as e:
        raise InvalidInput(label, str(e)) from e
    try:
        rows = list(csv.reader(io.StringIO(text)))
    except csv.Error as e:  # a cell past the csv module's field limit, a NUL byte
        raise InvalidInput(label, f"{path}: not a CSV table ({e})") from e
    if not rows:
        raise InvalidInput(label, f"{path} is empty")
    columns = _actuator_columns(path, [cell.strip() for cell in rows[0]], names)
    values = []
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(rows[0]):
            raise InvalidInput(
                label, f"{path} line {number}: {len(row)} cells, the header has {len(rows[0])}"
            )
        try:
            values.append([parse_float(row[c].strip()) for c in columns])
        except ValueError as e:
            raise InvalidInput(
                label, f"{path} line {number}: expected a decimal number in every actuator column"
            ) from e
    if not values:
        raise InvalidInput(label, f"{path} has no rows of actuator coordinates")
    array = np.array(values)
    if not np.all(np.isfinite(array)):
        raise InvalidInput(label, f"{path}: contains NaN or infinite values")
    return array


def _actuator_columns(path: Path, header: list[str], names: tuple[str, ...]) -> list[int]:
    """The column of each actuator; a name given twice in the header is refused."""
    label = "--actuator-path"
    for i, cell in enumerate(header):
        if cell and header.index(cell) != i:
            raise InvalidInput(
                label, f"{path}: column {cell!r} given twice (columns {header.index(cell) + 1} "
                f"and {i + 1})"
            )  # fmt: skip
    columns = []
    for name in names:
        found = [c for c in (f"{name}{POSITION_SUFFIX}", name) if c in header]
        if not found:
            expected = ", ".join(f"{n}{POSITION_SUFFIX}" for n in names)
            raise InvalidInput(label, f"{path}: no column {name}{POSITION_SUFFIX}; need {expected}")
        if len(found) > 1:
            raise InvalidInput(label, f"{path}: both {found[0]!r} and {found[1]!r}; give one")
        columns.append(header.index(found[0]))
    return columns
