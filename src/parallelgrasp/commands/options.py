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

from ..errors import InvalidInput, InvalidParameter
from ..jsonio import jsonable
from ..kinematics import METHODS, as_batch, check_rotations, resolve_method, rotation_matrices
from ..model import HandModel, load_hand
from ..statics import CONTACT_MODELS, LOAD_POINTS, Design, Load, LoadBox, hand_design
from ..workspace import DEFAULT_RESOLUTION, PAPER_Z, SLICES, WorkspaceSlice, make_slice
from .budget import check_memory, map_bytes

# The largest magnitude a number on the command line may have: the statics square and multiply
# values (norms, cone tests, Jacobian products), and float64 overflows past about 1e308, so
# anything beyond 1e100 would end as inf or NaN in the answer; no hand needs it.
MAX_MAGNITUDE = 1e100
# |R^T R - I| accepted for a typed rotation matrix: entries given to 7 significant digits
# (0.7071068) are orthonormal to about 1e-7; the matrix is then projected onto the nearest
# rotation before use.
ROTATION_TOLERANCE = 1e-6

# ---------------------------------------------------------------------------------------------
# numbers


def finite_float(text: str) -> float:
    """An argparse ``type``: a float of magnitude at most :data:`MAX_MAGNITUDE`.

    NaN and infinities pass: the value's own check names them with what the value must be
    (``torque limit: need a positive number``, ``--pose: contains NaN or infinite values``).
    """
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {text!r}") from None
    if math.isfinite(value) and abs(value) > MAX_MAGNITUDE:
        raise argparse.ArgumentTypeError(
            f"{text} is too large: magnitudes above {MAX_MAGNITUDE:g} overflow the statics"
        )
    return value


# ---------------------------------------------------------------------------------------------
# shared options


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
        try:
            magnitude = abs(float(value))
        except ValueError:
            magnitude = 0.0  # not a number: the model's own check names what it expects
        if math.isfinite(magnitude) and magnitude > MAX_MAGNITUDE:
            raise InvalidParameter(name, value, f"magnitudes above {MAX_MAGNITUDE:g} overflow")
        values[name] = value
    return values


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


def add_statics_arguments(parser: argparse.ArgumentParser) -> None:
    """Design overrides, the load, the computation path."""
    group = parser.add_argument_group("design (defaults: the model's values)")
    for j in range(1, SPRING_JOINTS + 1):
        group.add_argument(f"--K{j}", type=finite_float, help=f"stiffness of joint {j}")
    for j in range(1, SPRING_JOINTS + 1):
        group.add_argument(f"--delta{j}", type=finite_float, help=f"rest angle of joint {j} [rad]")
    group.add_argument(
        "--spring",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        help="a spring override by name (K<j> or delta<j>, joint j of every finger that has "
        "one), repeatable; a name the model has not is refused",
    )
    group.add_argument("--ratio", type=finite_float, help="cable transmission ratio r = r3 / r2")
    group.add_argument("--mu", type=finite_float, help="friction coefficient")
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
        type=_torque_limit,
        metavar="T|T1,...,Ta|none",
        help="limit on |actuation torque|: one for every actuator, or one an actuator "
        "(comma-separated, in the order of the actuators) (default: the model's, from its "
        "sidecar or URDF effort limits; none for the paper's hand)",
    )
    add_contact_arguments(parser)
    add_solver_arguments(parser)


def add_contact_arguments(parser: argparse.ArgumentParser) -> None:
    """``--contact`` and ``--torsional-friction``."""
    parser.add_argument(
        "--contact",
        choices=CONTACT_MODELS,
        help="point: the paper's hard finger (default, or the model's); soft: also a moment "
        "about the normal, |m_n| bounded by the elliptic cone "
        "sqrt(|f_t|^2 + (mu m_n / gamma)^2) <= mu f_n",
    )
    parser.add_argument(
        "--torsional-friction",
        type=finite_float,
        metavar="GAMMA",
        help="torsional friction coefficient of a soft contact, a length (needs --contact soft)",
    )


def _torque_limit(text: str) -> float | tuple[float, ...] | str:
    """``--torque-limit``: a number, numbers separated by commas, or ``none`` for no limit."""
    if text.strip().lower() == "none":
        return "none"
    parts = [part.strip() for part in text.split(",")]
    try:
        [float(part) for part in parts]
    except ValueError as e:
        raise argparse.ArgumentTypeError(
            f"expected a number, numbers separated by commas, or none, got {text!r}"
        ) from e
    values = tuple(finite_float(part) for part in parts)
    return values[0] if len(values) == 1 else values


def statics_options(args: argparse.Namespace, hand: HandModel | None = None) -> dict[str, object]:
    """``actuation``, ``contact``, ``torsional_friction`` and ``torque_limit`` of the flags.

    Where the flags give none: the hand's contact model and torque limit.
    """
    contact = args.contact
    gamma = args.torsional_friction
    if contact is None:
        contact = hand.contact_model if hand is not None else "point"
        if contact == "soft" and gamma is None:
            gamma = hand.torsional_friction
    if gamma is not None and contact != "soft":
        raise InvalidInput("--torsional-friction", "applies to --contact soft only")
    if contact == "soft" and gamma is None:
        raise InvalidInput("--contact soft", "needs --torsional-friction GAMMA (a length)")
    return {
        "actuation": args.actuation,
        "contact": contact,
        "torsional_friction": 0.0 if gamma is None else gamma,
        "torque_limit": torque_limit_from_args(args, hand),
    }


def torque_limit_from_args(
    args: argparse.Namespace, hand: HandModel | None
) -> float | tuple[float, ...] | None:
    """``--torque-limit``, else the hand's; a per-actuator list checked against the actuators.

    Raises:
        InvalidInput: a list whose length is not the number of actuators of ``--actuation``.
    """
    limit = args.torque_limit
    given = limit is not None
    if limit is None:
        limit = hand.torque_limit if hand is not None else None
    if limit == "none" or limit is None:
        return None
    if isinstance(limit, tuple) and hand is not None:
        full = getattr(args, "actuation", "cable") == "full"
        count = hand.joint_count if full else len(hand.actuators)
        if len(limit) != count:
            if not given:
                raise InvalidInput(
                    "--torque-limit",
                    f"the model's limits are one an actuator of its transmission "
                    f"({len(limit)}); give --torque-limit for the {count} motors of "
                    "--actuation full",
                )
            raise InvalidInput(
                "--torque-limit",
                f"expected one number or {count} (one an actuator of --actuation "
                f"{args.actuation}), got {len(limit)}",
            )
    return limit


def add_load_arguments(parser: argparse.ArgumentParser) -> None:
    """``--load`` and ``--load-point``."""
    parser.add_argument(
        "--load",
        nargs=6,
        type=finite_float,
        metavar=("FX", "FY", "FZ", "MX", "MY", "MZ"),
        help="external wrench on the object (default: the object's weight from the model's "
        "sidecar; the paper's 0 0 -1 0 0 0)",
    )
    parser.add_argument(
        "--load-point",
        choices=LOAD_POINTS,
        default="object",
        help="object: force at the object centre (gravity, default); "
        "palm: moment about the palm origin (the paper's literal reading)",
    )
    parser.add_argument(
        "--load-box",
        nargs=6,
        type=float,
        metavar=("HFX", "HFY", "HFZ", "HMX", "HMY", "HMZ"),
        help="half-widths of a box of loads around --load (in its --load-point reading): "
        "feasible means feasible for every load of the box (default: the load alone)",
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


SPRING_JOINTS = 4  # --K<j>/--delta<j> flags for j up to this (a sidecar finger has 2 to 4)
DESIGN_FLAGS = tuple(f"K{j}" for j in range(1, SPRING_JOINTS + 1)) + tuple(
    f"delta{j}" for j in range(1, SPRING_JOINTS + 1)
)


def design_overrides_from_args(args: argparse.Namespace) -> dict[str, float | None]:
    """The design flags and ``--spring`` as :func:`~parallelgrasp.statics.hand_design` overrides.

    None: unset. A name the model has not is refused by ``hand_design``.

    Raises:
        InvalidInput: a ``--spring`` item that is not NAME=VALUE, or a name given twice.
    """
    overrides = {name: getattr(args, name, None) for name in DESIGN_FLAGS}
    for item in getattr(args, "spring", None) or []:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InvalidInput("--spring", f"expected NAME=VALUE, got {item!r}")
        if overrides.get(name) is not None:
            raise InvalidInput("--spring", f"{name} given twice")
        try:
            overrides[name] = finite_float(text.strip())
        except argparse.ArgumentTypeError as e:
            raise InvalidInput("--spring", f"{name}: {e}") from None
    overrides.update(r=args.ratio, mu=args.mu)
    return overrides


def design_from_args(hand: HandModel, args: argparse.Namespace) -> Design:
    """The model's design with the command-line overrides."""
    return hand_design(hand, design_overrides_from_args(args))


def load_from_args(args: argparse.Namespace, hand: HandModel | None = None) -> Load:
    """The external wrench of ``--load`` / ``--load-point``.

    Without ``--load``: the object's weight the hand declares, else the paper's ``0 0 -1 0 0 0``.
    """
    if args.load is None:
        return Load(model_load(hand).wrench, args.load_point)
    return Load(np.array(args.load, dtype=float), args.load_point)


def load_box_from_args(args: argparse.Namespace) -> LoadBox | None:
    """The box of ``--load-box``, None when it is not given."""
    if args.load_box is None:
        return None
    try:
        return LoadBox(np.array(args.load_box, dtype=float))
    except InvalidInput as e:
        raise InvalidInput("--load-box", e.detail) from e


def model_load(hand: HandModel | None) -> Load:
    """The object's weight the hand declares, at its centre; else the paper's unit load."""
    if hand is not None and hand.weight is not None:
        return Load(np.concatenate([hand.weight, np.zeros(3)]), "object")
    return Load(np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), "object")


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
    defaults = ", ".join(f"{name} {value}" for name, value in DEFAULT_RESOLUTION.items())
    parser.add_argument(
        "--resolution",
        type=int,
        help=f"samples per swept axis, ends included (default: {defaults})",
    )
    parser.add_argument(
        "--z", type=finite_float, help=f"orientation slice: object height (default {PAPER_Z})"
    )
    for axis in ("pitch", "roll"):
        parser.add_argument(
            f"--{axis}-range",
            nargs=2,
            type=finite_float,
            metavar=("LO", "HI"),
            help=f"orientation slice: {axis} swept over [LO, HI] rad (default: -pi/2 pi/2)",
        )
    parser.add_argument(
        "--box",
        nargs=6,
        type=finite_float,
        metavar=("XLO", "XHI", "YLO", "YHI", "ZLO", "ZHI"),
        help="position slice box (default: one holding every reachable position)",
    )


# The options that shape each slice; giving one of another slice is refused, not ignored.
SLICE_OPTIONS = {
    "orientation": {"z": "--z", "pitch_range": "--pitch-range", "roll_range": "--roll-range"},
    "position": {"box": "--box"},
}


def slice_options_from_args(args: argparse.Namespace) -> dict[str, object]:
    """The slice options as :func:`parallelgrasp.workspace.make_slice` keywords (its name too).

    Raises:
        InvalidInput: an option of the other slice.
    """
    options: dict[str, object] = {"name": args.slice}
    for name, options_of in SLICE_OPTIONS.items():
        for dest, flag in options_of.items():
            value = getattr(args, dest, None)
            if value is None:
                continue
            if name != args.slice:
                raise InvalidInput(flag, f"applies to the {name} slice, not the {args.slice} one")
            options[dest] = tuple(value) if isinstance(value, list) else value
    resolution = DEFAULT_RESOLUTION[args.slice] if args.resolution is None else args.resolution
    options["resolution"] = resolution
    return options


def slice_from_args(
    hand: HandModel, args: argparse.Namespace, bytes_per_pose: int | None = None
) -> WorkspaceSlice:
    """The pose grid of the slice options, its memory checked before it is built.

    Args:
        hand: the hand.
        args: the parsed options.
        bytes_per_pose: memory the command needs a pose (default: a map with the statics
            options of ``args``).

    Raises:
        InvalidInput: an option of the other slice, or a grid too large for the memory.
    """
    options = slice_options_from_args(args)
    resolution = options["resolution"]
    poses = resolution ** (2 if args.slice == "orientation" else 3) if resolution > 0 else 0
    if bytes_per_pose is None:
        contact = getattr(args, "contact", None) or hand.contact_model  # the model's by default
        bytes_per_pose = map_bytes(getattr(args, "actuation", None) or "cable", contact)
    check_memory(
        "--resolution",
        f"the {args.slice} slice at {resolution} samples per axis ({poses:,} poses)",
        poses * bytes_per_pose,
        "use a coarser --resolution",
    )
    return make_slice(hand, **options)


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
