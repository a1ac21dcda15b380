"""``parallelgrasp manipulate``: move the object from one grasp to another, or play motors.

Plans a path of feasible grasps (the straight one when it holds, else a roadmap search in the
six-dimensional pose space, or a search on a workspace map's graph) and reports what the
motors do along it; or plays a CSV of actuator coordinates forward and reports where the
object goes and the first step at which the grasp fails.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import tempfile
from pathlib import Path

import numpy as np

from ..errors import InvalidInput
from ..manipulation import (
    PLANNERS,
    ManipulationPath,
    plan_on_map,
    plan_path,
    play_actuators,
    pose_distance,
    read_actuator_csv,
    write_path_csv,
)
from ..manipulation.planner import DEFAULT_SAMPLES, DEFAULT_STEPS, describe_block
from ..workspace import SLICES, make_slice, map_workspace
from ..workspace.slices import DEFAULT_RESOLUTION
from .budget import check_memory, map_bytes
from .forward import conditions_from_args
from .options import (
    add_model_arguments,
    add_objective_argument,
    add_statics_arguments,
    finite_float,
    hand_from_args,
    integer,
    positive_float,
    print_json,
    shared_keys,
)

POSE = ("PX", "PY", "PZ", "YAW", "PITCH", "ROLL")
# A map whose ends are not connected is refined (2 r - 1 samples per axis) while the finer map
# holds at most this many poses: an orientation slice 61 -> 121 -> 241, a position one about
# 17 -> 33 (a map of this size takes some seconds).
MAP_BUDGET = 60_000
MAX_STEPS = 10**9  # the integers' own bound; the memory estimate is the real one
BIG = "the memory estimate refuses far fewer"


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "manipulate",
        help="a path of feasible grasps between two poses, or play an actuator trajectory",
        description=__doc__.split("\n\n")[1].replace("\n", " "),
        epilog="example: parallelgrasp manipulate --from 0 0 1.15 0 0 0 --to 0.1 0 1.0 0 0.2 0 "
        "--steps 20 (docs/manipulation.md)",
    )
    add_model_arguments(parser)
    parser.add_argument("--from", dest="from_pose", nargs=6, type=finite_float, metavar=POSE,
                        help="start pose, palm frame [rad]")  # fmt: skip
    parser.add_argument("--to", dest="to_pose", nargs=6, type=finite_float, metavar=POSE,
                        help="goal pose")  # fmt: skip
    parser.add_argument(
        "--actuator-path",
        metavar="FILE.csv",
        help="play these actuator coordinates (columns <actuator>_position) instead",
    )
    parser.add_argument("--near", nargs=6, type=finite_float, metavar=POSE,
                        help="with --actuator-path: pose near step 0 (default: home)")  # fmt: skip
    parser.add_argument("--steps", type=integer(1, MAX_STEPS, BIG),
                        help=f"steps of the straight path (default {DEFAULT_STEPS})")  # fmt: skip
    parser.add_argument(
        "--max-step",
        type=positive_float,
        metavar="D",
        help="step bound |dp| + rho theta [model length] (default: the straight path's step)",
    )
    parser.add_argument("--planner", choices=PLANNERS,
                        help="auto: straight, else the roadmap search")  # fmt: skip
    parser.add_argument("--samples", type=integer(1, MAX_STEPS, BIG),
                        help=f"poses the roadmap samples (default {DEFAULT_SAMPLES})")  # fmt: skip
    parser.add_argument("--seed", type=integer(0, 2**63 - 1),
                        help="the roadmap's random seed (0 to 2^63 - 1; default 0)")  # fmt: skip
    parser.add_argument("--no-shortcut", dest="shortcut", action="store_false",
                        help="keep a searched path as found (no shortcutting)")  # fmt: skip
    parser.add_argument("--map", choices=SLICES, help="search this workspace map's graph")
    parser.add_argument("--map-resolution", type=integer(2, 10**6), metavar="N",
                        help="samples per axis of the map (default: the slice's)")  # fmt: skip
    parser.add_argument("--out", metavar="FILE.csv", help="write the path, one row a step")
    parser.add_argument("--figure", metavar="FILE.png",
                        help="plot actuator coordinates and efforts along the path")  # fmt: skip
    parser.add_argument("--export", metavar="FILE.html",
                        help="write the viewer page playing the path")  # fmt: skip
    parser.add_argument("--screenshot", metavar="FILE.png",
                        help="render that page in headless Chromium")  # fmt: skip
    add_statics_arguments(parser)
    add_objective_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def _check_outputs(args: argparse.Namespace) -> None:
    for flag, value, suffixes in (
        ("--out", args.out, (".csv",)),
        ("--figure", args.figure, (".png",)),
        ("--export", args.export, (".html", ".htm")),
        ("--screenshot", args.screenshot, (".png",)),
    ):
        if value is not None and Path(value).suffix.lower() not in suffixes:
            raise InvalidInput(flag, f"expected a {suffixes[0]} file name, got {value!r}")
        if value is not None and not Path(value).resolve().parent.is_dir():
            raise InvalidInput(flag, f"cannot write {value}: its directory does not exist")


def check_flags(args: argparse.Namespace) -> None:
    """Refuse flags that would change nothing; then fill in the defaults."""
    given = [flag for flag, value in (
        ("--steps", args.steps), ("--max-step", args.max_step), ("--planner", args.planner),
        ("--samples", args.samples), ("--seed", args.seed), ("--map", args.map),
        ("--no-shortcut", None if args.shortcut else True), ("--near", args.near),
        ("--map-resolution", args.map_resolution),
    ) if value is not None]  # fmt: skip
    if args.actuator_path is not None:
        unused = [(f, "applies to a path between --from and --to, not to --actuator-path")
                  for f in given if f != "--near"]  # fmt: skip
    else:
        unused = [(f, "applies with --actuator-path only") for f in given if f == "--near"]
        if args.map is not None:
            unused += [
                (f, "does not apply with --map (the path follows the map's graph)")
                for f in ("--steps", "--planner", "--samples", "--seed")
                if f in given
            ]
        elif "--map-resolution" in given:
            unused.append(("--map-resolution", "applies with --map only"))
        if "--steps" in given and "--max-step" in given:
            unused.append(("--steps", "does not apply with --max-step (the steps then are the "
                           "path's length over the bound)"))  # fmt: skip
        if args.planner == "straight":
            unused += [
                (f, "applies to the sampling search, not --planner straight")
                for f in ("--samples", "--seed", "--no-shortcut")
                if f in given
            ]
    if unused:
        raise InvalidInput(*unused[0])
    args.steps = DEFAULT_STEPS if args.steps is None else args.steps
    args.samples = DEFAULT_SAMPLES if args.samples is None else args.samples
    args.seed = 0 if args.seed is None else args.seed
    args.planner = args.planner or "auto"


def _grasp_bytes(hand, args: argparse.Namespace) -> int:
    """Memory a grasp of the path needs (a map's pose: IK, screws and statics)."""
    return map_bytes(args.actuation, args.contact or hand.contact_model)


def check_work(hand, args: argparse.Namespace) -> None:
    """Size the straight path and the roadmap against the memory before any work."""
    per_grasp = _grasp_bytes(hand, args)
    if args.actuator_path is not None or args.from_pose is None or args.to_pose is None:
        return
    if args.map is not None:
        resolution = args.map_resolution or DEFAULT_RESOLUTION[args.map]
        poses = resolution ** (2 if args.map == "orientation" else 3)
        check_memory(
            "--map-resolution",
            f"the {args.map} map at {resolution} samples per axis ({poses:,} poses)",
            poses * per_grasp,
            "use a coarser --map-resolution",
        )
    steps, flag = args.steps, "--steps"
    if args.max_step is not None:
        length = float(pose_distance(hand, args.from_pose, args.to_pose)[0])
        steps, flag = math.ceil(length / args.max_step), "--max-step"
        count = f"{steps:,}" if steps < 10**12 else f"{steps:.3g}"
        what = f"the straight path in steps of at most {args.max_step:g} ({count} steps)"
    else:
        what = f"the straight path in {steps:,} steps"
    check_memory(flag, what, (steps + 1) * per_grasp, f"use a larger {flag}" if flag ==
                 "--max-step" else "use fewer --steps")  # fmt: skip
    if args.planner != "straight" and args.map is None:
        check_memory("--samples", f"a roadmap of {args.samples:,} samples",
                     args.samples * per_grasp, "use fewer --samples")  # fmt: skip


def compute_path(hand, args: argparse.Namespace) -> ManipulationPath:
    """The path the flags ask for."""
    conditions = conditions_from_args(hand, args)
    if args.actuator_path is not None:
        if args.from_pose is not None or args.to_pose is not None:
            raise InvalidInput("--actuator-path", "give either --actuator-path or --from/--to")
        names = conditions.for_hand(hand).actuators(hand).names
        targets = read_actuator_csv(args.actuator_path, names)
        check_memory("--actuator-path", f"a trajectory of {len(targets):,} steps",
                     len(targets) * _grasp_bytes(hand, args),
                     "play a shorter trajectory")  # fmt: skip
        return play_actuators(hand, targets, args.near, conditions)
    if args.from_pose is None or args.to_pose is None:
        raise InvalidInput("--from", "need --from and --to poses (or --actuator-path FILE.csv)")
    if args.map is not None:
        return _plan_on_finer_maps(hand, conditions.for_hand(hand), args)
    return plan_path(
        hand, args.from_pose, args.to_pose, conditions, steps=args.steps,
        max_step=args.max_step, planner=args.planner, samples=args.samples, seed=args.seed,
        shortcut_path=args.shortcut,
    )  # fmt: skip


def _plan_on_finer_maps(hand, resolved, args: argparse.Namespace) -> ManipulationPath:
    """The map's path; where the ends are not connected, again on finer maps within budget.

    A finer map has ``2 r - 1`` samples per axis (every pose of the coarser one, and one
    between each two), tried while it holds at most :data:`MAP_BUDGET` poses.
    """
    workspace_slice = make_slice(hand, args.map, args.map_resolution)
    attempts = []
    while True:
        result = map_workspace(
            hand, workspace_slice, resolved.design, resolved.load, resolved.method,
            joint_limits=resolved.joint_limits, **resolved.statics_options(),
        )  # fmt: skip
        resolution = workspace_slice.grid_shape[0]
        attempts.append({"resolution": resolution, "feasible": int(result.feasible.sum())})
        path = plan_on_map(hand, result, args.from_pose, args.to_pose, args.max_step,
                           shortcut_path=args.shortcut)  # fmt: skip
        finer = make_slice(hand, args.map, 2 * resolution - 1)
        if path.reached or not path.feasible[[0, -1]].all() or finer.sample_count > MAP_BUDGET:
            break
        workspace_slice = finer
    if not path.reached and len(attempts) > 0:
        tried = ", ".join(f"{a['resolution']} ({a['feasible']} feasible)" for a in attempts)
        message = f"{path.blocked_by}; tried maps of {tried} samples per axis (budget: at "
        message += f"most {MAP_BUDGET:,} poses a map)"
        path = dataclasses.replace(path, blocked_by=message)
    return dataclasses.replace(path, search_attempts=tuple(attempts))


def path_json(hand, path: ManipulationPath) -> dict[str, object]:
    """The JSON object of a path."""
    return {
        "poses": path.poses,
        "actuator_positions": path.actuator_positions,
        "actuator_efforts": path.actuator_efforts,
        "feasible": path.feasible,
        "step_count": path.count - 1,
        "grasp_count": path.count,
        "feasible_count": int(path.feasible.sum()),
        "reached": path.reached,
        "actuator_names": path.actuator_names,
        "joint_names": hand.joint_names,
        "joint_angles": path.joint_angles,
        "friction_margin": path.friction_margin,
        "max_torque": path.max_torque,
        "reasons": [list(r) for r in path.reasons],
        "first_failure": path.first_failure,
        "blocked_by": path.blocked_by,
        "planner": path.planner,
        "search_attempts": list(path.search_attempts),
        "step_bound": path.step_bound,
        "largest_step": _largest_step(path),
        "path_length": path.path_length,
        "raw_path_length": path.path_length if path.raw_length is None else path.raw_length,
        "parameters": _parameters(path),
        **shared_keys(_description(path)),
    }


def _description(path: ManipulationPath) -> dict[str, object]:
    """How the path's grasps were solved (the statics' description).

    Where no grasp was solved, the conditions asked for, with no solver.
    """
    if path.statics is not None:
        return path.statics.describe()
    conditions = path.conditions
    return {
        "actuation": conditions.actuation,
        "contact_model": conditions.contact.name,
        "torsional_friction": float(conditions.contact.torsional_friction),
        "load": conditions.load.wrench,
        "load_point": conditions.load.point,
        "torque_limit": conditions.torque_limit,
        "solver": None,
        "objective": conditions.objective.describe(),
    }


def _parameters(path: ManipulationPath) -> dict[str, object]:
    conditions = path.conditions
    return {
        **conditions.design.describe(),
        "load": list(conditions.load.wrench),
        "load_point": conditions.load.point,
        "method": conditions.method,
        "actuation": conditions.actuation,
        "contact_model": conditions.contact.name,
        "torsional_friction": float(conditions.contact.torsional_friction),
        **conditions.contact.parameters(),
        "torque_limit": conditions.torque_limit,
    }


def _largest_step(path: ManipulationPath) -> float | None:
    """The longest step between grasps (|dp| + rho theta); None where no step has two poses."""
    if path.count < 2:
        return 0.0
    lengths = np.asarray(path.step_lengths, dtype=float)
    lengths = lengths[np.isfinite(lengths)]
    return float(lengths.max()) if lengths.size else None


def _step_text(path: ManipulationPath) -> str:
    """The largest step and its bound as text, saying where either is not defined."""
    largest = _largest_step(path)
    largest_text = (
        "not defined (no step between two solved poses)" if largest is None else (f"{largest:.4g}")
    )
    bound = path.step_bound
    bound_text = f"bound {bound:.4g}" if np.isfinite(bound) else "no bound (motors played)"
    return f"largest step {largest_text} ({bound_text}, |dp| + rho theta)"


def _attempts_text(attempts) -> str:
    """The rounds of a search, as text (samples or map resolutions, and feasible counts)."""
    return ", then ".join(
        f"{a['samples']} samples ({a['feasible']} feasible)"
        if "samples" in a
        else f"a map of {a['resolution']} per axis ({a['feasible']} feasible)"
        for a in attempts
    )


def _print_text(path: ManipulationPath) -> None:
    steps = path.count - 1
    print(
        f"{path.planner} path: {steps} steps, {_step_text(path)}, {int(path.feasible.sum())} of "
        f"{path.count} grasps feasible"
    )
    if len(path.search_attempts) > 1 and path.reached:
        print("found after escalating the search: " + _attempts_text(path.search_attempts))
    if path.raw_length is not None:
        print(f"length {path.path_length:.4g} (the search's path before shortcuts "
              f"{path.raw_length:.4g}, |dp| + rho theta)")  # fmt: skip
    if path.planner == "actuators":
        first = path.first_failure
        print(
            "every step holds"
            if first is None
            else f"first failing step {first}: {'; '.join(path.reasons[first])}"
        )
    elif path.reached:
        print("reached the goal, every step feasible")
    else:
        print(f"no path: {path.blocked_by or describe_block(path)}")
    if not np.isfinite(path.max_torque).any():
        print("no grasp of the path was solved: no torques, no friction margins")
        return
    torque = np.nanmax(path.max_torque)
    margin = np.nanmin(path.friction_margin)
    print(f"largest |actuation torque| {torque:.4g}; smallest friction margin {margin:.3g}")


def _write_outputs(hand, path: ManipulationPath, args: argparse.Namespace) -> None:
    if args.out:
        print(f"wrote {write_path_csv(hand, path, args.out)}")
    if args.figure:
        from ..plots import path_figure, save_figure

        print(f"wrote {save_figure(path_figure(path), args.figure)}")
    if args.export or args.screenshot:
        from ..viewer import GraspViewer
        from ..viewer.chromium import screenshot

        with GraspViewer(hand, path.conditions.design, path.conditions.load, serve=False,
                         method=path.conditions.method,
                         **path.conditions.statics_options()) as viewer:  # fmt: skip
            viewer.show_path(path)
            if args.export:
                print(f"wrote {viewer.export(args.export)}")
            if args.screenshot:
                with tempfile.TemporaryDirectory(prefix="parallelgrasp-path-") as folder:
                    page = viewer.export(Path(folder) / "page.html")
                    print(f"wrote {screenshot(page, args.screenshot)}")


def run(args: argparse.Namespace) -> int:
    """Plan or play, print, write what was asked; exit status 1 when the goal is not reached."""
    _check_outputs(args)
    check_flags(args)
    hand = hand_from_args(args)
    check_work(hand, args)
    path = compute_path(hand, args)
    if args.json:
        print_json(path_json(hand, path))
        # outputs after the JSON would break it: write them quietly
        import contextlib
        import io

        with contextlib.redirect_stdout(io.StringIO()):
            _write_outputs(hand, path, args)
    else:
        _print_text(path)
        _write_outputs(hand, path, args)
    return 0 if path.reached else 1
