"""``parallelgrasp settle``: where the object settles for the actuators' inputs; does it stay?"""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import InvalidInput
from ..kinematics import fingertip_positions, poses_to_transforms
from ..manipulation.settle import NoEquilibrium, Settled, settle
from ..statics import hand_actuation
from ..stiffness import ForceSource, PositionHeld, actuator_models
from ..workspace import home_pose
from .options import (
    add_actuator_model_arguments,
    add_model_arguments,
    add_statics_arguments,
    design_from_args,
    finite_float,
    hand_from_args,
    load_from_args,
    print_json,
    shared_keys,
)

INPUT_FLAGS = ("--inputs", "--actuators", "--efforts")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "settle",
        help="the equilibrium the object settles at for the actuators' inputs",
        description="Settle the closed chain (object, fingers, contacts held, springs, load) "
        "for the actuators' inputs: each actuator's coordinate where it is position-held, its "
        "effort where it is a force source, its spring's rest coordinate where series elastic.",
        epilog="example: parallelgrasp settle --set cable_motors=1 --inputs 0 2.0944 -2.0944 "
        "3.0 --actuator-model position,position,position,force (docs/manipulation.md)",
    )
    add_model_arguments(parser)
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--inputs", nargs="+", type=finite_float, metavar="U",
                       help="one input an actuator, as --actuator-model says")  # fmt: skip
    group.add_argument("--actuators", nargs="+", type=finite_float, metavar="S",
                       help="every actuator position-held at these coordinates [rad]")  # fmt: skip
    group.add_argument("--efforts", nargs="+", type=finite_float, metavar="E",
                       help="every actuator a force source with these efforts")  # fmt: skip
    parser.add_argument("--near", nargs=6, type=finite_float,
                        metavar=("PX", "PY", "PZ", "YAW", "PITCH", "ROLL"),
                        help="where Newton starts (default: the home grasp)")  # fmt: skip
    add_actuator_model_arguments(parser, scale=False)
    add_statics_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def models_and_inputs(args: argparse.Namespace, actuation):
    """The actuator models and their inputs of ``--inputs``/``--actuators``/``--efforts``."""
    if args.inputs is not None:
        return actuator_models_from(args, actuation), np.array(args.inputs)
    if args.actuator_model is not None:
        raise InvalidInput(
            "--actuator-model", "goes with --inputs (--actuators and --efforts say the models)"
        )
    if args.actuators is not None:
        return (PositionHeld(),) * actuation.count, np.array(args.actuators)
    return (ForceSource(),) * actuation.count, np.array(args.efforts)


def actuator_models_from(args, actuation):
    """``--actuator-model`` for ``actuation`` (force sources by default)."""
    return actuator_models(args.actuator_model, actuation)


def settle_from_args(args: argparse.Namespace, hand):
    """Solve the command's settle; the result, its models, statics and stability."""
    design = design_from_args(hand, args)
    load = load_from_args(args, hand)
    actuation = hand_actuation(hand, args.actuation, design.ratio)
    models, inputs = models_and_inputs(args, actuation)
    near = np.asarray(args.near if args.near is not None else home_pose(hand), dtype=float)
    position, rotation = poses_to_transforms(near[None])
    try:
        settled = settle(
            hand, inputs, models, (position[0], rotation[0]), design, load, actuation,
            args.method, args.joint_limits == "model",
        )  # fmt: skip
    except NoEquilibrium as e:
        raise InvalidInput("settle", str(e).removeprefix("settle: ")) from e
    except InvalidInput as e:
        if e.name != "inputs":
            raise
        given = next(f for f in ("inputs", "actuators", "efforts") if getattr(args, f) is not None)
        raise InvalidInput(f"--{given}", e.detail) from e
    statics = settled.statics()
    stability = settled.stability()
    return settled, models, statics, stability


def settle_json(hand, settled: Settled, models, statics, stability) -> dict[str, object]:
    """The JSON keys of ``forward --json`` and the settling's own."""
    tips = fingertip_positions(hand, settled.joint_angles[None], "pinocchio")[0]
    contacts = statics.problem.contact_points[0]
    return {
        "pose": settled.pose,
        "position": settled.position,
        "rotation": settled.rotation,
        "joint_names": hand.joint_names,
        "joint_angles": settled.joint_angles,
        "actuator_names": statics.actuation.names,
        "actuator_positions": settled.coordinates,
        "loop_residual": float(np.abs(tips - contacts).max()),
        "feasible": bool(statics.feasible[0]),
        "statics": {
            "fingertip_forces": statics.fingertip_forces[0],
            "normal_forces": statics.normal_forces[0],
            "cable_tension_positive": statics.cable_positive[0],
            "in_friction_cone": statics.in_friction_cone[0],
            "friction_margin": statics.friction_margin[0],
        },
        "actuator_model": [m.describe() for m in models],
        "actuator_efforts": settled.efforts,
        "stable": stability.stable,
        "eigenvalues": stability.eigenvalues,
        "gradient_norm": settled.gradient_norm,
        "input_residual": settled.input_residual,
        "iterations": settled.iterations,
        **shared_keys(statics.describe()),
    }


def run(args: argparse.Namespace) -> int:
    """Settle and print."""
    hand = hand_from_args(args)
    settled, models, statics, stability = settle_from_args(args, hand)
    out = settle_json(hand, settled, models, statics, stability)
    if args.json:
        print_json(out)
        return 0
    p, (yaw, pitch, roll) = settled.position, settled.pose[3:]
    print(f"settled at p = ({p[0]:.6f}, {p[1]:.6f}, {p[2]:.6f}), yaw {yaw:.6f}, pitch "
          f"{pitch:.6f}, roll {roll:.6f} [rad] in {settled.iterations} Newton steps "
          f"(|W| {settled.gradient_norm:.2e})")  # fmt: skip
    efforts = ", ".join(
        f"{name} {model} {effort:.5g}"
        for name, model, effort in zip(
            out["actuator_names"], out["actuator_model"], settled.efforts, strict=True
        )  # fmt: skip
    )
    print(f"actuator efforts: {efforts}")
    held = (
        "feasible"
        if out["feasible"]
        else "not feasible (a cable pushes or a force leaves its cone)"
    )
    stays = "stable" if out["stable"] else "UNSTABLE: it will not stay"
    print(f"{held}; {stays}")
    return 0
