"""Options the commands share (model, pose, design, load, method, slice) and their output.

Every command module registers its own sub-parser with these helpers and turns the parsed
options into the API's values; :mod:`parallelgrasp.cli` only assembles the commands.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence

import numpy as np

from ..errors import InvalidInput
from ..jsonio import jsonable
from ..kinematics import METHODS, as_batch, check_rotations, resolve_method, rotation_matrices
from ..model import HandModel, load_hand
from ..statics import CONTACT_MODELS, LOAD_POINTS, Design, Load, hand_design
from ..workspace import DEFAULT_RESOLUTION, PAPER_Z, SLICES, WorkspaceSlice, make_slice

# ---------------------------------------------------------------------------------------------
# shared options


def add_model_arguments(parser: argparse.ArgumentParser) -> None:
    """``--model PATH`` and repeated ``--set name=value``."""
    parser.add_argument(
        "--model", metavar="PATH", help="xacro or URDF file (default: the paper's hand)"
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
    """``["a=1", "b=2"]`` -> ``{"a": "1", "b": "2"}``."""
    values = {}
    for item in settings:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise InvalidInput("--set", f"expected NAME=VALUE, got {item!r}")
        values[name.strip()] = value.strip()
    return values


def hand_from_args(args: argparse.Namespace) -> HandModel:
    """Load the hand named by ``--model`` and ``--set``."""
    return load_hand(args.model, parse_settings(args.settings))


def add_pose_arguments(parser: argparse.ArgumentParser) -> None:
    """``--pose PX PY PZ YAW PITCH ROLL`` or ``--position`` with ``--rotation``."""
    parser.add_argument(
        "--pose",
        nargs=6,
        type=float,
        metavar=("PX", "PY", "PZ", "YAW", "PITCH", "ROLL"),
        help="object pose, palm frame; R = Rz(yaw) Ry(pitch) Rx(roll) [rad]",
    )
    parser.add_argument("--position", nargs=3, type=float, metavar=("PX", "PY", "PZ"))
    parser.add_argument(
        "--rotation",
        nargs=9,
        type=float,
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
    rotation = np.eye(3)[None] if args.rotation is None else np.reshape(args.rotation, (1, 3, 3))
    return position, check_rotations(rotation)


def add_statics_arguments(parser: argparse.ArgumentParser) -> None:
    """Design overrides, the load, the computation path."""
    group = parser.add_argument_group("design (defaults: the model's values)")
    for name, help_text in (
        ("K1", "stiffness of joint 1"),
        ("K2", "stiffness of joint 2"),
        ("K3", "stiffness of joint 3"),
        ("delta1", "rest angle of joint 1 [rad]"),
        ("delta2", "rest angle of joint 2 [rad]"),
        ("delta3", "rest angle of joint 3 [rad]"),
    ):
        group.add_argument(f"--{name}", type=float, help=help_text)
    group.add_argument("--ratio", type=float, help="cable transmission ratio r = r3 / r2")
    group.add_argument("--mu", type=float, help="friction coefficient")
    add_load_arguments(parser)
    parser.add_argument(
        "--actuation",
        choices=("cable", "full"),
        default="cable",
        help="cable: the model's transmissions (default); full: a motor a joint, the "
        "redundant actuation that minimises the largest |torque|",
    )
    parser.add_argument(
        "--torque-limit",
        type=float,
        metavar="T",
        help="per-actuator limit on |actuation torque| (default: none)",
    )
    add_contact_arguments(parser)
    add_solver_arguments(parser)


def add_contact_arguments(parser: argparse.ArgumentParser) -> None:
    """``--contact`` and ``--torsional-friction``."""
    parser.add_argument(
        "--contact",
        choices=CONTACT_MODELS,
        default="point",
        help="point: the paper's hard finger (default); soft: also a moment about the normal, "
        "|m_n| bounded by the elliptic cone sqrt(|f_t|^2 + (mu m_n / gamma)^2) <= mu f_n",
    )
    parser.add_argument(
        "--torsional-friction",
        type=float,
        metavar="GAMMA",
        help="torsional friction coefficient of a soft contact, a length (needs --contact soft)",
    )


def statics_options(args: argparse.Namespace) -> dict[str, object]:
    """``actuation``, ``contact``, ``torsional_friction`` and ``torque_limit`` of the flags."""
    gamma = args.torsional_friction
    if gamma is not None and args.contact != "soft":
        raise InvalidInput("--torsional-friction", "applies to --contact soft only")
    if args.contact == "soft" and gamma is None:
        raise InvalidInput("--contact soft", "needs --torsional-friction GAMMA (a length)")
    return {
        "actuation": args.actuation,
        "contact": args.contact,
        "torsional_friction": 0.0 if gamma is None else gamma,
        "torque_limit": args.torque_limit,
    }


def add_load_arguments(parser: argparse.ArgumentParser) -> None:
    """``--load`` and ``--load-point``."""
    parser.add_argument(
        "--load",
        nargs=6,
        type=float,
        default=[0.0, 0.0, -1.0, 0.0, 0.0, 0.0],
        metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"),
        help="external wrench on the object (default: the paper's 0 0 -1 0 0 0)",
    )
    parser.add_argument(
        "--load-point",
        choices=LOAD_POINTS,
        default="object",
        help="object: force at the object centre (gravity, default); "
        "palm: moment about the palm origin (the paper's literal reading)",
    )


def add_solver_arguments(parser: argparse.ArgumentParser) -> None:
    """``--method`` and ``--joint-limits``."""
    parser.add_argument(
        "--method",
        choices=METHODS,
        default="auto",
        help="closed form (eqs. 9-12) or Pinocchio (numeric IK, frame Jacobians); "
        "auto: closed form where the model has one",
    )
    parser.add_argument(
        "--joint-limits",
        choices=("model", "ignore"),
        default="model",
        help="ignore: the paper's kinematic workspace, every real IK solution",
    )


DESIGN_FLAGS = ("K1", "K2", "K3", "delta1", "delta2", "delta3")


def design_overrides_from_args(args: argparse.Namespace) -> dict[str, float | None]:
    """The design flags as :func:`parallelgrasp.statics.hand_design` overrides (None: unset)."""
    overrides = {name: getattr(args, name) for name in DESIGN_FLAGS}
    overrides.update(r=args.ratio, mu=args.mu)
    return overrides


def design_from_args(hand: HandModel, args: argparse.Namespace) -> Design:
    """The model's design with the command-line overrides."""
    return hand_design(hand, design_overrides_from_args(args))


def load_from_args(args: argparse.Namespace) -> Load:
    """The external wrench of ``--load`` / ``--load-point``."""
    return Load(np.array(args.load, dtype=float), args.load_point)


def method_from_args(hand: HandModel, args: argparse.Namespace) -> str:
    """``--method``, with ``auto`` resolved for this hand."""
    return resolve_method(hand, args.method)


def add_slice_arguments(
    parser: argparse.ArgumentParser, optional: bool = False, flag: bool = False
) -> None:
    """The slice and its grid; ``flag`` names the slice with ``--slice`` (default orientation)."""
    if flag:
        parser.add_argument("--slice", choices=SLICES, default="orientation")
    elif optional:
        parser.add_argument("slice", choices=SLICES, nargs="?", default="orientation")
    else:
        parser.add_argument("slice", choices=SLICES)
    parser.add_argument(
        "--resolution",
        type=int,
        help=f"samples per swept axis, ends included (default: {DEFAULT_RESOLUTION})",
    )
    parser.add_argument("--z", type=float, default=PAPER_Z, help="orientation slice height")
    parser.add_argument(
        "--pitch-range",
        nargs=2,
        type=float,
        metavar=("LO", "HI"),
        default=[-0.5 * math.pi, 0.5 * math.pi],
    )
    parser.add_argument(
        "--roll-range",
        nargs=2,
        type=float,
        metavar=("LO", "HI"),
        default=[-0.5 * math.pi, 0.5 * math.pi],
    )
    parser.add_argument(
        "--box",
        nargs=6,
        type=float,
        metavar=("XLO", "XHI", "YLO", "YHI", "ZLO", "ZHI"),
        help="position slice box (default: one holding every reachable position)",
    )


def slice_options_from_args(args: argparse.Namespace) -> dict[str, object]:
    """The slice options as :func:`parallelgrasp.workspace.make_slice` keywords (its name too)."""
    if args.slice == "orientation":
        return {
            "name": "orientation",
            "resolution": args.resolution,
            "z": args.z,
            "pitch_range": tuple(args.pitch_range),
            "roll_range": tuple(args.roll_range),
        }
    box = None if args.box is None else tuple(args.box)
    return {"name": "position", "resolution": args.resolution, "box": box}


def slice_from_args(hand: HandModel, args: argparse.Namespace) -> WorkspaceSlice:
    """The pose grid of the slice options."""
    return make_slice(hand, **slice_options_from_args(args))


# ---------------------------------------------------------------------------------------------
# output


def print_json(value: object) -> None:
    """Print one JSON object."""
    print(json.dumps(jsonable(value), indent=2, allow_nan=False))


def format_matrix(matrix: np.ndarray, row_names: Sequence[str], column_names: Sequence[str]) -> str:
    """A fixed-width table, four decimals (values that round to zero print as 0.0000)."""
    width = max(9, *(len(c) for c in column_names)) + 1
    lines = [" " * 4 + "".join(c.rjust(width) for c in column_names)]
    matrix = np.where(np.abs(matrix) < 5e-5, 0.0, matrix)
    for name, row in zip(row_names, matrix, strict=True):
        lines.append(name.ljust(4) + "".join(f"{v:{width}.4f}" for v in row))
    return "\n".join(lines)
