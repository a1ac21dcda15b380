"""``parallelgrasp view``: browse the grasps of a workspace slice in a meshcat web page."""

from __future__ import annotations

import argparse
import signal
import sys
import tempfile
import threading
from pathlib import Path

from ..errors import InvalidInput
from ..files import owned_prefix, remove_leftovers
from ..kinematics import as_batch, rotation_matrices
from ..workspace import deficient_mobility, home_pose, map_workspace
from .options import (
    add_actuator_model_arguments,
    add_model_arguments,
    add_slice_arguments,
    add_statics_arguments,
    design_from_args,
    finite_float,
    hand_from_args,
    load_box_from_args,
    load_from_args,
    method_from_args,
    print_json,
    shared_keys,
    slice_from_args,
    statics_options,
)
from .screws import solve_pose
from .simulate import (
    add_run_arguments,
    check_run_options,
    fill_run_defaults,
    given_run_options,
    hold_grasp,
    hold_json,
    stable_of,
)
from .workspace import stability_models

# Samples per swept axis when --resolution is not given: the orientation slice at the
# workspace default; the position slice coarser (41^3 = 68921 poses keeps the page ~2.5 MB).
VIEW_RESOLUTION = {"orientation": 181, "position": 41}
PAGE_PREFIX = "parallelgrasp-view-"  # + pid: the page a screenshot renders


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "view",
        help="browse grasps in a meshcat web page (served on 127.0.0.1 only)",
        description="Map a workspace slice and browse its grasps in a meshcat page: the hand, "
        "the object, friction cones, fingertip forces and the slice as a point cloud. "
        "Serves http://127.0.0.1:PORT/static/ until Ctrl-C, or writes a page / screenshot.",
        epilog="example: parallelgrasp view orientation --export page.html (docs/viewer.md)",
    )
    add_slice_arguments(parser, optional=True)
    for action in parser._actions:  # the shared help names the workspace command's default
        if action.dest == "resolution":
            action.help = (
                "samples per swept axis, ends included (default: "
                + ", ".join(f"{k} {v}" for k, v in VIEW_RESOLUTION.items())
                + ")"
            )
    add_model_arguments(parser)
    add_statics_arguments(parser)
    add_actuator_model_arguments(parser, scale=False)
    _add_page_arguments(parser)
    parser.add_argument(
        "--simulate",
        action="store_true",
        help="with --pose: hold that grasp in frictional contact (as the simulate command) and "
        "play the run in the page, its contact forces over time in the panel",
    )
    add_run_arguments(parser, defaults=False)
    parser.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object (the map's summary, what was written or the page's address)",
    )
    parser.set_defaults(run=run)


def _add_page_arguments(parser: argparse.ArgumentParser) -> None:
    """The page's options: where it goes, what it browses, what colours the cloud."""
    from ..viewer.grasp_viewer import COLOURS, DEFAULT_MAX_FRAMES
    from ..viewer.server import DEFAULT_PORT

    parser.add_argument(
        "--port",
        type=int,
        help=f"web port (default {DEFAULT_PORT}); when busy, the next free one is used",
    )
    parser.add_argument(
        "--export",
        metavar="FILE.html",
        help="write a self-contained page (works with no server, no network) and exit",
    )
    parser.add_argument(
        "--screenshot",
        metavar="FILE.png",
        help="render the page in headless Chromium to a PNG and exit",
    )
    parser.add_argument(
        "--frames",
        type=int,
        default=DEFAULT_MAX_FRAMES,
        help=f"most configurations to browse (default {DEFAULT_MAX_FRAMES})",
    )
    parser.add_argument(
        "--start",
        type=int,
        help="index (from 0) of the configuration the page opens at "
        "(default: the feasible one nearest the slice's centre)",
    )
    parser.add_argument(
        "--colour",
        choices=sorted(COLOURS),
        default="torque",
        help="what colours the slice's feasible poses: their max |actuation torque| "
        "(default), their force disturbance margin (then the panel shows each "
        "configuration's force and moment margins; exact and fast on the paper's square "
        "problem, about 0.2 s a grasp otherwise) or, with --actuator-model, their stability "
        "(the stable ones by their stability margin, the unstable ones in their own colour)",
    )
    parser.add_argument(
        "--pose",
        nargs=6,
        type=finite_float,
        metavar=("PX", "PY", "PZ", "YAW", "PITCH", "ROLL"),
        help="show this grasp instead of browsing the slice (the slice's cloud stays)",
    )


def wait_for_stop() -> None:
    """Block until Ctrl-C (SIGINT), SIGTERM or SIGHUP."""
    stop = threading.Event()
    handled = [signal.SIGTERM] + ([signal.SIGHUP] if hasattr(signal, "SIGHUP") else [])
    previous = {s: signal.signal(s, lambda *_: stop.set()) for s in handled}
    try:
        while not stop.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def _check_outputs(args: argparse.Namespace) -> bool:
    """Refuse bad output flags; True when the page is to be served."""
    if args.export and Path(args.export).suffix.lower() not in (".html", ".htm"):
        raise InvalidInput("--export", f"expected a .html file name, got {args.export!r}")
    if args.screenshot and Path(args.screenshot).suffix.lower() != ".png":
        raise InvalidInput("--screenshot", f"expected a .png file name, got {args.screenshot!r}")
    if args.frames < 1:
        raise InvalidInput("--frames", f"need at least 1 configuration, got {args.frames}")
    if args.colour == "stability" and args.actuator_model is None:
        raise InvalidInput(
            "--colour", "stability needs --actuator-model (force, position or elastic:K)"
        )
    serve = not (args.export or args.screenshot)
    if args.port is not None and not serve:
        raise InvalidInput(
            "--port", "applies when serving the page, not with --export/--screenshot"
        )
    if args.port is None:
        from ..viewer.server import DEFAULT_PORT

        args.port = DEFAULT_PORT
    return serve


def _check_simulate(args: argparse.Namespace):
    """``--simulate`` needs ``--pose``; its run options checked (the load step returned)."""
    if not args.simulate:
        given = given_run_options(args)
        if given:
            raise InvalidInput(given[0], "applies to the simulated hold only: add --simulate")
        return None
    if args.pose is None:
        raise InvalidInput("--simulate", "needs --pose PX PY PZ YAW PITCH ROLL: the grasp to hold")
    fill_run_defaults(args)
    return check_run_options(args)


def _map(args: argparse.Namespace, hand, design, load, method: str):
    """Check ``--pose`` (an unreachable one is refused, as by screws and statics), map.

    With ``--actuator-model`` the map carries the feasible grasps' stability.
    """
    joint_limits = args.joint_limits == "model"
    if args.resolution is None:
        args.resolution = VIEW_RESOLUTION[args.slice]
    if args.pose is None and deficient_mobility(hand) is not None:  # a slice: measure zero
        args.pose = [float(v) for v in home_pose(hand)]  # so the page shows the home grasp
    if args.pose is not None:
        pose = as_batch(args.pose, "--pose", (6,))
        rotation = rotation_matrices(pose[:, 3], pose[:, 4], pose[:, 5])
        solve_pose(hand, pose[:, :3], rotation, joint_limits=joint_limits)
    models = stability_models(args, hand, design)  # checked before the map
    return map_workspace(
        hand,
        slice_from_args(hand, args),
        design,
        load,
        method,
        joint_limits=joint_limits,
        load_box=load_box_from_args(args),
        actuator_model=models,
        **statics_options(args, hand),
    )


def _write(viewer, args: argparse.Namespace) -> list[str]:
    """Write the page (``--export``) and its screenshot (``--screenshot``); the files."""
    from ..viewer.chromium import screenshot

    written = []
    if args.export:
        written.append(str(viewer.export(args.export)))
    if args.screenshot:
        remove_leftovers(tempfile.gettempdir(), PAGE_PREFIX)  # pages of killed runs
        with tempfile.TemporaryDirectory(prefix=owned_prefix(PAGE_PREFIX)) as folder:
            page = viewer.export(Path(folder) / "page.html")
            written.append(str(screenshot(page, args.screenshot)))
    return written


def _stability_json(result) -> dict[str, object]:
    """With ``--actuator-model``: the actuator models and the stable count and share."""
    if result.stability is None:
        return {}
    return {
        "actuator_model": list(result.stability.actuator_model),
        "stable_count": result.stable_count,
        "stable_percent": result.stable_percent,
    }


def _print_stability(result) -> None:
    """With ``--actuator-model``: the stable count and share in words (as ``workspace``)."""
    if result.stability is None:
        return
    print(
        f"stable and feasible (actuators {', '.join(result.stability.actuator_model)}): "
        f"{result.stable_count} = {result.stable_percent:.2f} % of the reachable"
    )


def _view_json(result, frames, **more) -> dict[str, object]:
    """The JSON of ``view``: the slice mapped, what the page browses, the shared keys."""
    return {
        "slice": result.slice.name,
        "feasible_percent": result.feasible_percent,
        "configurations": frames.count,
        **_stability_json(result),
        **shared_keys(result.statics.describe()),
        **more,
    }


def _write_outputs(viewer, args, result, frames, more: dict) -> None:
    """Export or screenshot the page; its JSON or the text (stability, files written)."""
    written = _write(viewer, args)
    if args.json:
        print_json(_view_json(result, frames, written=written, **more))
        return
    _print_stability(result)
    for path in written:
        print(f"wrote {path}")


def _serve(viewer, args, result, frames, more: dict, pose: bool, simulated: bool) -> None:
    """Serve the page on 127.0.0.1 until stopped; say where (JSON or text)."""
    if args.json:
        print_json(_view_json(result, frames, url=viewer.url, serving=True, **more))
        sys.stdout.flush()
        wait_for_stop()
        return
    busy = f" (port {args.port} was busy)" if viewer.server.port != args.port else ""
    what = "the grasp at --pose" if pose else f"{frames.count} configurations to browse"
    if simulated:
        what = f"the simulated hold of the grasp at --pose ({frames.count} configurations)"
    print(
        f"{result.slice.name} slice ({result.feasible_percent:.2f} % of the reachable poses "
        f"feasible): {what}"
    )
    _print_stability(result)
    print(f"open {viewer.url}{busy}")
    print("serving on 127.0.0.1 only; Ctrl-C stops", flush=True)
    wait_for_stop()


def run(args: argparse.Namespace) -> int:
    """Map the slice, then serve, export or screenshot the page."""
    from ..viewer import GraspViewer

    serve = _check_outputs(args)
    load_step = _check_simulate(args)
    hand = hand_from_args(args)
    design = design_from_args(hand, args)
    load = load_from_args(args, hand)
    method = method_from_args(hand, args)
    result = _map(args, hand, design, load, method)
    simulation = None
    if args.simulate:
        grasp_args = argparse.Namespace(**{**vars(args), "position": None, "rotation": None})
        simulation = hold_grasp(grasp_args, hand, design, load, load_step)
    with GraspViewer(
        hand,
        design,
        load,
        method=method,
        joint_limits=args.joint_limits == "model",
        **statics_options(args, hand),
        actuator_model=args.actuator_model,
        serve=serve,
        port=args.port,
        max_frames=args.frames,
    ) as viewer:
        try:
            frames = viewer.show_workspace(result, start=args.start, colour=args.colour)
        except InvalidInput as e:
            if e.name == "start":
                raise InvalidInput("--start", e.detail) from e
            raise
        shown = viewer.show(args.pose) if args.pose is not None else None
        more = {}
        if simulation is not None:
            statics, hold = simulation
            frames = viewer.show_simulation(hold, statics)
            more["simulation"] = hold_json(hold, stable_of(statics))
        if not serve:
            _write_outputs(viewer, args, result, frames, more)
            return 0
        _serve(viewer, args, result, frames, more, shown is not None, simulation is not None)
    print(f"stopped the viewer server (pid {viewer.server.pid})", file=sys.stderr)
    return 0
