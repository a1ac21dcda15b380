"""``parallelgrasp workspace``: kinematic and feasible workspace of a slice (Sec. III.A)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ..errors import InvalidInput
from ..files import atomic_write
from ..jsonio import jsonable
from ..statics import PointContact, hand_actuation, limit_text
from ..statics.wording import actuation_text
from ..workspace import WorkspaceResult, deficient_mobility, map_workspace
from .confirm import (
    add_confirm_argument,
    check_confirm_options,
    check_json,
    check_text,
    confirm_result,
)
from .motors import add_motor_arguments, check_motor_options, run_motors
from .options import (
    actuator_models_from_args,
    add_actuator_model_arguments,
    add_model_arguments,
    add_objective_argument,
    add_slice_arguments,
    add_statics_arguments,
    design_from_args,
    hand_from_args,
    load_box_from_args,
    load_from_args,
    method_from_args,
    print_json,
    shared_keys,
    slice_from_args,
    statics_options,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "workspace", help="kinematic and feasible workspace of a slice",
        epilog="example: parallelgrasp workspace position --load-point palm --joint-limits ignore "
        "(docs/commands.md)",
    )
    add_slice_arguments(parser, extra=("motors",))
    add_model_arguments(parser)
    add_statics_arguments(parser)
    add_objective_argument(parser)
    add_actuator_model_arguments(parser, scale=False)
    add_motor_arguments(parser)
    add_confirm_argument(parser)
    parser.add_argument("--plot", metavar="FILE.png", help="draw the slice (Figs. 5 and 6)")
    parser.add_argument("--save", metavar="FILE.npz", help="save the per-pose arrays")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def save_result(result: WorkspaceResult, path: str) -> None:
    """Write the per-pose arrays to an npz file (temporary name, then rename).

    Torques are defined where ``solved`` holds (per grasp: an actuation exists); elsewhere the
    file holds 0, never NaN. ``parameters`` is the JSON of how the map was made (design, load
    and its reading, method, joint limits, actuation, contact model, torque limit, solver).
    """
    target = Path(path)
    solved = np.isfinite(result.statics.actuation_torques).all(axis=1)
    if target.suffix != ".npz":
        raise InvalidInput("--save", f"expected a .npz file name, got {path!r}")
    try:
        atomic_write(
            target,
            lambda stream: np.savez_compressed(
                stream,
                poses=result.slice.poses,
                parameters=json.dumps(jsonable(result.parameters())),
                grid_shape=np.array(result.slice.grid_shape),
                kinematic=result.kinematic,
                feasible=result.feasible,
                singular=result.singular,
                max_actuation_torque=np.nan_to_num(result.max_actuation_torque, nan=0.0),
                joint_angles=result.grasps.joint_angles,
                grasp_indices=result.grasps.indices,
                solved=solved,
                actuation_torques=np.where(
                    solved[:, None], np.nan_to_num(result.statics.actuation_torques), 0.0
                ),
            ),
            guard=True,
        )
    except OSError as e:
        raise InvalidInput("--save", f"cannot write {path}: {e.strerror}") from e


def how_made(result: WorkspaceResult) -> str:
    """One line: actuation, contact model, torque limit, solver (objective), limit's toll."""
    limit = result.torque_limit
    text = (
        f"{actuation_text(result.statics)}, {result.statics.contact_model.describe()}, "
        + ("no torque limit" if limit is None else f"torque limit {limit_text(limit)}")
        + f"; {result.statics.solver} solver, objective {result.statics.describe()['objective']}"
    )
    blocked = int(result.statics.limit_blocks.sum())
    if blocked:
        text += f"; {blocked} reachable poses infeasible only because of the torque limit"
    return text


def refuse_measure_zero(hand, command: str = "workspace") -> None:
    """Refuse, in one line, a hand whose object has fewer than six DoF at its home grasp.

    Its poses form a manifold of that dimension in the 6-D pose space, which a 2-D slice
    (orientation or position) meets in a set of measure zero: the map would be empty.

    Raises:
        InvalidInput: naming the DoF and what to run instead.
    """
    mobility = deficient_mobility(hand)
    if mobility is not None:
        low = [
            f"{finger.name} (rank {part.rank})"
            for finger, part in zip(hand.fingers, mobility.fingers, strict=True)
            if part.rank < 3
        ]
        why = (
            f"{mobility.coordinates} independent joint coordinate(s), coupled: "
            + ("a structure" if mobility.is_structure else "fewer than its joints")
            if hand.couplings
            else "fingers whose joints move the fingertip in fewer than three directions: "
            + ", ".join(low)
        )
        raise InvalidInput(
            command,
            f"{hand.name} holds its object with {mobility.object_dof} DoF at its home grasp "
            f"({why}): a 2-D slice of the 6-D pose space meets its workspace in a "
            "set of measure zero, so there is no map to draw (see info for its mobility)",
        )


def stability_models(args: argparse.Namespace, hand, design):
    """``--actuator-model`` for the hand's actuators, None when not given (no stability)."""
    if getattr(args, "actuator_model", None) is None:
        return None
    actuation = hand_actuation(hand, args.actuation, design.ratio)
    return actuator_models_from_args(args, actuation)


def run(args: argparse.Namespace) -> int:
    """Map and print."""
    if args.plot:  # refuse a bad target before the map, not after
        from ..plots import check_output_path

        check_output_path(args.plot)
    if args.save and Path(args.save).suffix != ".npz":
        raise InvalidInput("--save", f"expected a .npz file name, got {args.save!r}")
    check_motor_options(args)
    check_confirm_options(args)
    hand = hand_from_args(args)
    if args.slice == "motors":
        return run_motors(args, hand)
    refuse_measure_zero(hand)
    design = design_from_args(hand, args)
    load = load_from_args(args, hand)
    workspace_slice = slice_from_args(hand, args)
    models = stability_models(args, hand, design)  # checked before the map
    result = map_workspace(
        hand,
        workspace_slice,
        design,
        load,
        method_from_args(hand, args),
        joint_limits=args.joint_limits == "model",
        load_box=load_box_from_args(args),
        actuator_model=models,
        **statics_options(args, hand),
    )
    summary = {**result.summary(), **shared_keys(result.statics.describe())}
    if args.confirm:
        check = confirm_result(hand, result, args.confirm)
        summary["confirm"] = check_json(check, result.grasps.indices, result.slice.poses)
    if args.save:
        save_result(result, args.save)
    if args.plot:
        from ..plots import plot_workspace

        plot_workspace(result, args.plot)
    if args.json:
        print_json(summary)
        return 0
    _print_text(result, summary, load)
    if "confirm" in summary:
        print(check_text(summary["confirm"]))
    for name in ("plot", "save"):
        if getattr(args, name):
            print(f"wrote {getattr(args, name)}")
    return 0


def _print_text(result: WorkspaceResult, summary: dict, load) -> None:
    """The map's counts, torques, load and how it was made, as text."""
    torque = summary["max_actuation_torque"]
    print(
        f"{summary['slice']} slice, grid {'x'.join(map(str, summary['grid_shape']))}: "
        f"{summary['kinematic_count']} of {summary['sample_count']} poses reachable, "
        f"{summary['feasible_count']} feasible = {summary['feasible_percent']:.2f} % "
        f"({summary['singular_count']} singular)"
    )
    if torque["min"] is not None:
        print(
            "max actuation torque over the feasible set: "
            f"{torque['min']:.4f} .. {torque['max']:.4f}"
        )
    print(
        f"{load.describe()}; {summary['parameters']['joint_limits']} joint limits; "
        f"{result.method}; {result.seconds:.2f} s"
    )
    plain = result.actuation.name == "cable" and isinstance(result.contact_model, PointContact)
    if not plain or result.torque_limit:
        print(how_made(result))
    if "stable_count" in summary:
        print(
            f"stable and feasible (actuators {', '.join(summary['actuator_model'])}): "
            f"{summary['stable_count']} = {summary['stable_percent']:.2f} % of the reachable"
        )
    if "load_box" in summary:
        box = summary["load_box"]
        print(
            f"{result.load_box.describe()} ({box['method']}): {summary['feasible_count']} hold "
            f"every load of the box, of {box['nominal_feasible_count']} feasible under the "
            "nominal load"
        )
