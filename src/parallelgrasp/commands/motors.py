"""``parallelgrasp workspace motors``: the object settled over a grid of motor inputs."""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import InvalidInput
from ..jsonio import jsonable
from ..kinematics import poses_to_transforms
from ..manipulation.motors import MAX_POINTS, MotorSweep, sweep_motors
from ..statics import hand_actuation
from ..stiffness import actuator_models
from ..workspace import home_pose
from .options import SLICE_OPTIONS, design_from_args, finite_float, load_from_args, print_json

SWEEP_OPTIONS = ("sweep", "inputs", "near")


def add_motor_arguments(parser: argparse.ArgumentParser) -> None:
    """``--sweep NAME=LO:HI:N`` (repeatable), ``--inputs`` and ``--near`` of the motors slice."""
    parser.add_argument(
        "--sweep",
        action="append",
        metavar="NAME=LO:HI:N",
        help="workspace motors: sweep an actuator's input over N values from LO to HI "
        "(repeat for a grid); its input is its effort or its coordinate, as "
        "--actuator-model says",
    )
    parser.add_argument(
        "--inputs",
        nargs="+",
        type=finite_float,
        metavar="U",
        help="workspace motors: every actuator's input, in the model's order (the swept ones "
        "are replaced)",
    )
    parser.add_argument(
        "--near",
        nargs=6,
        type=finite_float,
        metavar=("PX", "PY", "PZ", "YAW", "PITCH", "ROLL"),
        help="workspace motors: where the first settle starts (default: the home grasp)",
    )


def parse_sweep(text: str) -> tuple[str, np.ndarray]:
    """``NAME=LO:HI:N`` as the name and its N values.

    Raises:
        InvalidInput: another form, N below 2 or above the limit, LO = HI, or a value not
            finite.
    """
    name, _, spec = text.partition("=")
    parts = spec.split(":")
    if not name or len(parts) != 3:
        raise InvalidInput("--sweep", f"expected NAME=LO:HI:N, got {text!r}")
    low, high = (finite_float(p) for p in parts[:2])
    try:
        count = int(parts[2])
    except ValueError:
        raise InvalidInput("--sweep", f"N must be an integer, got {parts[2]!r}") from None
    if not (np.isfinite(low) and np.isfinite(high)) or low == high:
        raise InvalidInput("--sweep", f"need finite LO != HI, got {low:g}:{high:g}")
    if not 2 <= count <= MAX_POINTS:
        raise InvalidInput("--sweep", f"N must be in [2, {MAX_POINTS:,}], got {count}")
    return name.strip(), np.linspace(low, high, count)


def check_motor_options(args: argparse.Namespace) -> None:
    """The motors slice's options only with it, and the pose slices' only with those."""
    motors = args.slice == "motors"
    given = [f"--{o.replace('_', '-')}" for o in SWEEP_OPTIONS if getattr(args, o) is not None]
    if not motors and given:
        raise InvalidInput(given[0], "goes with the motors slice (workspace motors --sweep ...)")
    pose_options = [
        flag
        for options in SLICE_OPTIONS.values()
        for dest, flag in options.items()
        if getattr(args, dest, None) is not None
    ] + (["--resolution"] if args.resolution is not None else [])
    if motors and pose_options:
        raise InvalidInput(pose_options[0], "shapes a pose slice, not the motors sweep")
    for flag in ("save", "load_box"):
        if motors and getattr(args, flag, None):
            raise InvalidInput(f"--{flag.replace('_', '-')}", "is not offered by the motors sweep")
    if motors and not args.sweep:
        raise InvalidInput("workspace motors", "needs --sweep NAME=LO:HI:N")
    if motors and args.inputs is None:
        raise InvalidInput("workspace motors", "needs --inputs U1 ... Ua (every actuator's)")


def run_motors(args: argparse.Namespace, hand) -> int:
    """Sweep, then print or save."""
    sweeps = dict(parse_sweep(text) for text in args.sweep)
    design = design_from_args(hand, args)
    actuation = hand_actuation(hand, args.actuation, design.ratio)
    models = actuator_models(args.actuator_model, actuation)
    if len(args.inputs) != actuation.count:
        raise InvalidInput(
            "--inputs", f"expected {actuation.count} numbers, got {len(args.inputs)}"
        )
    near = np.asarray(args.near if args.near is not None else home_pose(hand), dtype=float)
    position, rotation = poses_to_transforms(near[None])
    result = sweep_motors(
        hand, args.inputs, models, sweeps, (position[0], rotation[0]), design,
        load_from_args(args, hand), actuation, args.method,
    )  # fmt: skip
    if args.plot:
        from ..plots import save_figure
        from ..plots.motors import motor_sweep_figure

        save_figure(motor_sweep_figure(result), args.plot)
    summary = motors_json(result)
    if args.json:
        print_json(summary)
        return 0
    swept = ", ".join(f"{n} {v[0]:g}..{v[-1]:g} ({len(v)})" for n, v in zip(
        result.names, result.values, strict=True))  # fmt: skip
    print(
        f"motors sweep {swept}: {summary['settled_count']} of {summary['point_count']} inputs "
        f"settle, {summary['feasible_count']} feasible, {summary['stable_count']} of them stable"
    )
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


def motors_json(result: MotorSweep) -> dict[str, object]:
    """Counts, and the settled poses, efforts and flags per grid point."""
    return jsonable(
        {
            "slice": "motors",
            **result.summary(),
            "inputs": result.inputs,
            "poses": result.poses,
            "efforts": result.efforts,
            "settled": result.settled,
            "feasible": result.feasible,
            "stable": result.stable,
        }
    )
