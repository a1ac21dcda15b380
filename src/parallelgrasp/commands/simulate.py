"""``parallelgrasp simulate``: does the object stay? The statics held in frictional contact."""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import InvalidInput, SolverFailure
from ..physics import (
    CONTACT_AXES,
    HoldRun,
    LoadStep,
    check_time_step,
    fastest_rate,
    force_source_stability,
    simulate_hold,
    step_count,
)
from ..physics.run import DRIFT_TOLERANCE, MARGIN_TOLERANCE, SPEED_TOLERANCE
from ..statics import PointContact
from .options import (
    add_model_arguments,
    add_objective_argument,
    add_pose_arguments,
    add_statics_arguments,
    design_from_args,
    finite_float,
    hand_from_args,
    load_from_args,
    method_from_args,
    pose_from_args,
    print_json,
    shared_keys,
)
from .statics import solve_grasp

DEFAULT_DURATION = 0.1
DEFAULT_DT = 1e-3


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "simulate",
        help="hold the grasp in unilateral frictional contact (Pinocchio's NCP): does it stay?",
        epilog="example: parallelgrasp simulate --pose 0 0 1.15 0 0 0 --duration 0.1 "
        "--load-step 0 0 -0.5 0 0 0 0.05 (docs/simulate.md)",
    )
    add_model_arguments(parser)
    add_pose_arguments(parser)
    add_statics_arguments(parser)
    add_objective_argument(parser)
    add_run_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def add_run_arguments(parser: argparse.ArgumentParser, defaults: bool = True) -> None:
    """``--duration``, ``--dt`` and ``--load-step`` (``simulate``, ``view --simulate``).

    ``defaults`` False leaves them None when not given (so that a command where they are
    optional can refuse them given alone; :func:`fill_run_defaults` sets them after).
    """
    parser.add_argument(
        "--duration",
        type=finite_float,
        default=DEFAULT_DURATION if defaults else None,
        metavar="T",
        help=f"simulated time (default {DEFAULT_DURATION:g})",
    )
    parser.add_argument(
        "--dt",
        type=finite_float,
        default=DEFAULT_DT if defaults else None,
        help=f"time step (default {DEFAULT_DT:g})",
    )
    parser.add_argument(
        "--load-step",
        nargs=7,
        type=finite_float,
        metavar=("FX", "FY", "FZ", "MX", "MY", "MZ", "AT"),
        help="from time AT on, add this wrench to the load (in the --load-point reading): the "
        "disturbance a held grasp must survive",
    )


def given_run_options(args: argparse.Namespace) -> list[str]:
    """The run options given on the command line (those left None by ``defaults`` False)."""
    values = {"--duration": args.duration, "--dt": args.dt, "--load-step": args.load_step}
    return [flag for flag, value in values.items() if value is not None]


def fill_run_defaults(args: argparse.Namespace) -> None:
    """Set the defaults of ``--duration`` and ``--dt`` where they were not given."""
    if args.duration is None:
        args.duration = DEFAULT_DURATION
    if args.dt is None:
        args.dt = DEFAULT_DT


def load_step_from_args(args: argparse.Namespace) -> LoadStep | None:
    """``--load-step``, refused when it would come after the run's end."""
    if args.load_step is None:
        return None
    step = LoadStep(np.array(args.load_step[:6]), float(args.load_step[6]))
    if step.time >= args.duration:
        raise InvalidInput(
            "--load-step",
            f"AT = {step.time:g} is not before the end of the run ({args.duration:g}): "
            "the change would never act",
        )
    return step


def check_run_options(args: argparse.Namespace) -> LoadStep | None:
    """Refuse a bad dt, duration, load step, load box or contact model; the load step."""
    step_count(args.duration, args.dt)  # refuse a bad dt or duration before any work
    load_step = load_step_from_args(args)
    if args.load_box is not None:
        raise InvalidInput("--load-box", "simulate holds one load; give a change as --load-step")
    if args.contact == "soft":
        raise InvalidInput("--contact", "simulate has point contacts only")
    return load_step


def hold_grasp(args: argparse.Namespace, hand, design, load, load_step: LoadStep | None):
    """The statics of the pose of ``args`` and its simulated hold: ``(statics, hold)``."""
    ik, statics = solve_grasp(hand, design, load, method_from_args(hand, args), args)
    if not isinstance(statics.contact_model, PointContact):
        model = statics.contact_model.describe()
        raise InvalidInput(
            "--contact", f"simulate has point contacts only ({hand.name}'s: {model})"
        )
    rotation = pose_from_args(args)[1][0]
    check_time_step(args.dt, fastest_rate(hand, statics, ik.joint_angles[0], rotation))
    try:
        hold = simulate_hold(
            hand, statics, design, ik.joint_angles[0], rotation, args.duration, args.dt,
            load_step=load_step,
        )  # fmt: skip
    except SolverFailure as e:  # the engine does not know the flags; the step is this one's
        detail = f"{e.detail}; try a smaller --dt"
        raise SolverFailure(e.solver, e.time, e.iterations, detail) from e
    return statics, hold


def run(args: argparse.Namespace) -> int:
    """Solve the grasp's statics, hold it in frictional contact, print."""
    load_step = check_run_options(args)
    hand = hand_from_args(args)
    design = design_from_args(hand, args)
    load = load_from_args(args, hand)
    statics, hold = hold_grasp(args, hand, design, load, load_step)
    stable = stable_of(statics)
    out = hold_json(hold, None if stable is None else bool(stable))
    out["statics_feasible"] = bool(statics.feasible[0])
    out["load_step"] = None if load_step is None else {
        "wrench": load_step.wrench, "time": load_step.time}  # fmt: skip
    out.update(shared_keys(statics.describe()))
    if args.json:
        print_json(out)
    else:
        _print_text(out)
    return 0


def stable_of(statics) -> bool | None:
    """The stiffness's stability with the actuators as force sources; None where it has none."""
    stability = force_source_stability(statics)
    return None if stability is None else bool(stability.stable[0])


def verdict(hold: HoldRun, stable: bool | None) -> str:
    """One sentence: sticks and holds, sticks but drifts (and why), held on an edge, slides."""
    slip = hold.first_slip
    if slip is not None:
        verb = "slides" if slip.kind == "slip" else "separates"
        return f"{slip.finger} {verb} at t = {slip.time:.6g}: the object does not stay"
    edge = [name for name, e in zip(hold.finger_names, hold.on_edge, strict=True) if e]
    if edge:
        return (
            "no contact slides, but the force of " + ", ".join(edge) + " sits on its cone's "
            "edge: held, not strictly inside"
        )
    if not hold.drifts:
        if stable is False:
            return (
                "every contact sticks and the object stays, at rest; the stiffness says unstable: "
                "a disturbance (--load-step) would grow"
            )
        return "every contact sticks and the object stays"
    why = {
        True: "the stiffness says stable: a motion to a nearby equilibrium or an oscillation",
        False: "the stiffness says unstable: the grasp drifts away although it sticks",
        None: "no stiffness for this grasp or hand to say whether it is stable",
    }[stable]
    return f"every contact sticks, but the object drifts ({why})"


def hold_json(hold: HoldRun, stable: bool | None) -> dict[str, object]:
    """The JSON keys of a hold (``simulate --json``)."""
    position, angle = hold.drift()
    slip = hold.first_slip
    return {
        "sticks": hold.sticks,
        "first_slip": None if slip is None else {
            "time": slip.time, "contact": slip.contact, "finger": slip.finger,
            "kind": slip.kind, "speed": slip.speed},  # fmt: skip
        "max_slip_speed": hold.max_slip_speed,
        "separated": hold.separated,
        "on_cone_edge": hold.on_edge,
        "finger_names": list(hold.finger_names),
        "contact_axes": list(CONTACT_AXES),
        "first_step_contact_forces": hold.contact_forces[0],
        "statics_contact_forces": hold.statics_forces,
        "first_step_relative_difference": hold.first_step_difference(),
        "determinate": hold.undetermined == 0,
        "undetermined_forces": hold.undetermined,
        "first_step_friction_margins": hold.margins[0],
        "object_drift": {"position": position, "angle": angle},
        "drifts": hold.drifts,
        "stable": stable,
        "verdict": verdict(hold, stable),
        "steps": hold.steps,
        "dt": hold.dt,
        "duration": hold.duration,
        "friction": hold.friction,
        "friction_set": hold.frictions,
        "max_loop_gap": float(hold.loop_gaps.max()),
        "max_solver_iterations": int(hold.iterations.max()),
        "tolerances": {
            "friction_margin": MARGIN_TOLERANCE,
            "relative_speed": SPEED_TOLERANCE,
            "drift": DRIFT_TOLERANCE,
        },
        "engine": "Pinocchio point contacts (Coulomb cones), ADMM NCP solver, gravity off",
    }


def _print_text(out: dict) -> None:
    forces = np.asarray(out["first_step_contact_forces"])
    statics = np.asarray(out["statics_contact_forces"])
    print(
        f"{out['steps']} steps of dt = {out['dt']:g} (duration {out['duration']:g}), mu = "
        f"{out['friction']:g} on every contact; statics feasible: {out['statics_feasible']}"
    )
    print("first step's contact forces on the object (t1, t2, n) beside the statics':")
    for name, simulated, solved in zip(out["finger_names"], forces, statics, strict=True):
        print(
            f"  {name}: {np.array2string(simulated, precision=6)}  statics "
            f"{np.array2string(solved, precision=6)}"
        )
    line = f"  relative difference {out['first_step_relative_difference']:.2e}"
    if not out["determinate"]:
        line += (
            f" (a {out['undetermined_forces']}-dimensional family of contact forces no joint and "
            "not the object feels: rigid contacts do not determine it, the statics chose one)"
        )
    print(line)
    drift = out["object_drift"]
    print(
        f"max slip speed {out['max_slip_speed']:.3g}; object drift {drift['position']:.3g} "
        f"(position), {drift['angle']:.3g} rad; sticks: {out['sticks']}"
    )
    print(out["verdict"])
