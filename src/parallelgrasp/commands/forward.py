"""``parallelgrasp forward``: the object pose that given actuator coordinates hold it at."""

from __future__ import annotations

import argparse

import numpy as np

from ..manipulation import Conditions, forward
from ..manipulation.forward import ForwardResult
from .options import (
    add_model_arguments,
    add_statics_arguments,
    design_from_args,
    finite_float,
    hand_from_args,
    load_from_args,
    print_json,
    shared_keys,
    statics_options,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "forward",
        help="object pose from actuator coordinates (the closed loop's forward problem)",
        description="Solve the loop equations and the actuator equations s = T^T theta with "
        "Pinocchio for the object pose, on the branch of the --near grasp, and the statics "
        "there. Paper's hand: per finger theta_k1 and the cable coordinate "
        "theta_k2 + r theta_k3; --actuation full: the joint angles.",
        epilog="example: parallelgrasp forward --actuators 0 2.95 2.0944 2.95 -2.0944 2.95 "
        "(docs/manipulation.md)",
    )
    add_model_arguments(parser)
    parser.add_argument(
        "--actuators",
        nargs="+",
        type=PrintedFloat.parse,
        required=True,
        metavar="S",
        help="actuator coordinates s = T^T theta [rad], in the model's actuator order; "
        "each known to half a unit of its last digit (values printed to 6 decimals, say)",
    )
    parser.add_argument(
        "--near",
        nargs=6,
        type=finite_float,
        metavar=("PX", "PY", "PZ", "YAW", "PITCH", "ROLL"),
        help="a pose near the solution; its grasp starts the solve (default: the home grasp)",
    )
    add_statics_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


class PrintedFloat(float):
    """A number typed as text, with the precision its digits give it.

    Attributes:
        rounding: half a unit of the last digit written (``1.545950`` -> 5e-7), what rounding
            a value to those digits can change; 0 for an integer (taken as exact).
    """

    rounding: float = 0.0

    @classmethod
    def parse(cls, text: str) -> PrintedFloat:
        """An argparse ``type``: :func:`.options.finite_float`'s number, with its precision."""
        value = cls(finite_float(text))
        mantissa, _, exponent = text.strip().lower().partition("e")
        if "." in mantissa or exponent:
            decimals = len(mantissa.partition(".")[2])
            try:
                value.rounding = 0.5 * 10.0 ** (int(exponent or 0) - decimals)
            except (ValueError, OverflowError):
                value.rounding = 0.0
        return value


def conditions_from_args(hand, args: argparse.Namespace) -> Conditions:
    """The manipulation conditions of the shared statics flags."""
    return Conditions(
        design=design_from_args(hand, args),
        load=load_from_args(args, hand),
        method=args.method,
        joint_limits=args.joint_limits == "model",
        **statics_options(args, hand),
    )


def forward_json(hand, result: ForwardResult) -> dict[str, object]:
    """The JSON object of a forward solution."""
    solution, statics = result.solution, result.statics
    return {
        "position": solution.position,
        "rotation": solution.rotation,
        "pose": solution.pose,
        "joint_angles": solution.joint_angles,
        "joint_names": hand.joint_names,
        "loop_residual": solution.loop_residual,
        "actuator_residual": solution.actuator_residual,
        "feasible": result.feasible,
        "reasons": list(result.reasons),
        "actuator_names": result.actuator_names,
        "actuator_positions": solution.actuator_positions,
        "newton_iterations": solution.iterations,
        "continuation_stages": solution.stages,
        "statics": {
            "actuator_efforts": statics.efforts[0],
            "actuation_torques": statics.actuation_torques[0],
            "joint_torques": statics.joint_torques[0],
            "fingertip_forces": statics.fingertip_forces[0],
            "normal_forces": statics.normal_forces[0],
            "friction_margin": statics.friction_margin[0],
            "max_actuation_torque": statics.max_actuation_torque[0],
            "cable_tension_positive": statics.cable_positive[0],
            "in_friction_cone": statics.in_friction_cone[0],
            "singular": bool(statics.singular[0]),
            "equilibrium_residual": statics.equilibrium_residual()[0],
        },
        "parameters": {
            **result.conditions.design.describe(),
            "method": result.conditions.method,
            **statics.describe(),
        },
        **shared_keys(statics.describe()),
    }


def run(args: argparse.Namespace) -> int:
    """Solve and print."""
    hand = hand_from_args(args)
    conditions = conditions_from_args(hand, args)
    rounding = max((value.rounding for value in args.actuators), default=0.0)
    result = forward(hand, args.actuators, args.near, conditions, rounding=rounding)
    if args.json:
        print_json(forward_json(hand, result))
        return 0
    solution, statics = result.solution, result.statics
    p, (yaw, pitch, roll) = solution.position, solution.pose[3:]
    print(
        f"object pose: p = ({p[0]:.6f}, {p[1]:.6f}, {p[2]:.6f}), yaw {yaw:.6f}, "
        f"pitch {pitch:.6f}, roll {roll:.6f} [rad]"
    )
    angles = "  ".join(
        f"{name}={value:.6f}"
        for name, value in zip(hand.joint_names, solution.joint_angles, strict=True)
    )
    print(f"joint angles [rad]: {angles}")
    print(
        f"loop residual {solution.loop_residual:.2e}, actuator residual "
        f"{solution.actuator_residual:.2e} ({solution.iterations} Newton steps, "
        f"{solution.stages} stage{'s' if solution.stages > 1 else ''})"
    )
    efforts = np.array2string(statics.efforts[0], precision=4)
    print(f"actuator efforts {efforts}; max |actuation torque| "
          f"{statics.max_actuation_torque[0]:.4g}; friction margin "
          f"{statics.friction_margin[0]:.3g}")  # fmt: skip
    print("feasible" if result.feasible else "not feasible: " + "; ".join(result.reasons))
    return 0
