"""Options that choose the hand and the pose: --model, --set, --pose, --rotation."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence

import numpy as np

from ...errors import InvalidInput, InvalidParameter
from ...files import parse_float
from ...kinematics import as_batch, check_rotations, rotation_matrices
from ...model import HandModel, load_hand
from .common import MAX_MAGNITUDE, ROTATION_TOLERANCE, finite_float


def add_model_arguments(parser: argparse.ArgumentParser) -> None:
    """``--model PATH`` and repeated ``--set name=value``."""
    parser.add_argument(
        "--model",
        metavar="PATH|NAME",
        help="xacro or URDF file, a sidecar (.yaml/.toml, docs/sidecar.md), or a bundled real "
        "hand (parallelgrasp hands); default: the paper's hand",
    )
    parser.add_argument(
        "--set",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        dest="settings",
        help="xacro parameter of the model, repeatable",
    )


def parse_settings(settings: Sequence[str]) -> dict[str, str]:
    """``["a=1", "b=2"]`` -> ``{"a": "1", "b": "2"}``; a name given twice is refused."""
    values = {}
    for item in settings:
        name, sep, value = item.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name:
            raise InvalidInput("--set", f"expected NAME=VALUE, got {item!r}")
        if name in values:
            raise InvalidInput("--set", f"{name} given twice ({values[name]!r} and {value!r})")
        check_parameter_number(name, value)
        values[name] = value
    return values


def check_parameter_number(name: str, value: object) -> None:
    """A model parameter's value (``--set``, ``--vary``) within :data:`MAX_MAGNITUDE`, decimal.

    Text that is no number at all is left to the model's own check (it names what it
    expects); text Python reads as a number but people do not (``1_0``) is refused here.

    Raises:
        InvalidParameter: too large, or a number with underscores or non-ASCII digits.
    """
    text = str(value).strip()
    try:
        magnitude = abs(parse_float(text))
    except ValueError:
        try:
            float(text)
        except ValueError:
            return  # not a number: the model's own check names what it expects
        raise InvalidParameter(name, value, "write the number in plain decimals") from None
    if math.isfinite(magnitude) and magnitude > MAX_MAGNITUDE:
        raise InvalidParameter(name, value, f"magnitudes above {MAX_MAGNITUDE:g} overflow")


def hand_from_args(args: argparse.Namespace) -> HandModel:
    """Load the hand named by ``--model`` and ``--set``."""
    return load_hand(args.model, parse_settings(args.settings))


def add_pose_arguments(parser: argparse.ArgumentParser) -> None:
    """``--pose PX PY PZ YAW PITCH ROLL`` or ``--position`` with ``--rotation``."""
    parser.add_argument(
        "--pose",
        nargs=6,
        type=finite_float,
        metavar=("PX", "PY", "PZ", "YAW", "PITCH", "ROLL"),
        help="object pose, palm frame; R = Rz(yaw) Ry(pitch) Rx(roll) [rad]",
    )
    parser.add_argument("--position", nargs=3, type=finite_float, metavar=("PX", "PY", "PZ"))
    parser.add_argument(
        "--rotation",
        nargs=9,
        type=finite_float,
        metavar="R",
        help="row-major rotation matrix, with --position",
    )


def pose_from_args(args: argparse.Namespace) -> tuple[np.ndarray, np.ndarray]:
    """Position ``(1, 3)`` and rotation ``(1, 3, 3)`` from the pose options."""
    if args.pose is not None:
        if args.position is not None or args.rotation is not None:
            raise InvalidInput("--pose", "give either --pose or --position/--rotation")
        pose = as_batch(args.pose, "--pose", (6,))
        return pose[:, :3], rotation_matrices(pose[:, 3], pose[:, 4], pose[:, 5])
    if args.position is None:
        raise InvalidInput("--pose", "an object pose is required (--pose PX PY PZ YAW PITCH ROLL)")
    position = as_batch(args.position, "--position", (3,))
    if args.rotation is None:
        return position, np.eye(3)[None]
    return position, check_rotations(typed_rotation(args.rotation)[None])


def typed_rotation(values: Sequence[float]) -> np.ndarray:
    """A row-major rotation typed by a person, ``(3, 3)``, projected onto the nearest rotation.

    Raises:
        InvalidInput: not orthonormal to :data:`ROTATION_TOLERANCE`, or a reflection.
    """
    matrix = as_batch(values, "--rotation", (9,)).reshape(3, 3)
    error = float(np.abs(matrix.T @ matrix - np.eye(3)).max())
    if error > ROTATION_TOLERANCE:
        raise InvalidInput(
            "--rotation",
            f"not a proper rotation: |R^T R - I| = {error:.2e}, above {ROTATION_TOLERANCE:g} "
            "(rows must be orthonormal)",
        )
    det = float(np.linalg.det(matrix))
    if det < 0:
        raise InvalidInput(
            "--rotation", f"not a proper rotation: det R = {det:.6g}, a reflection (need +1)"
        )
    u, _, vt = np.linalg.svd(matrix)
    return u @ vt
