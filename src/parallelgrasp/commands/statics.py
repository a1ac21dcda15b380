"""``parallelgrasp statics``: torques, fingertip forces and friction cones of one grasp."""

from __future__ import annotations

import argparse

import numpy as np

from ..actuation import hand_actuation, solve_actuated
from ..screws import screw_jacobian
from .options import (
    add_model_arguments,
    add_pose_arguments,
    add_statics_arguments,
    design_from_args,
    hand_from_args,
    load_from_args,
    method_from_args,
    pose_from_args,
    print_json,
)
from .screws import solve_pose


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser("statics", help="statics of one grasp (eqs. 6-8)")
    add_model_arguments(parser)
    add_pose_arguments(parser)
    add_statics_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Solve and print."""
    hand = hand_from_args(args)
    design = design_from_args(hand, args)
    load = load_from_args(args)
    position, rotation = pose_from_args(args)
    ik = solve_pose(hand, position, rotation, joint_limits=args.joint_limits == "model")
    method = method_from_args(hand, args)
    screws, _ = screw_jacobian(hand, ik.joint_angles, method)
    result = solve_actuated(
        hand,
        ik.joint_angles,
        screws,
        position,
        ik.contact_points,
        design,
        load,
        args.actuation,
        args.torque_limit,
    )
    actuation = hand_actuation(hand, args.actuation, design.ratio)
    n = hand.finger_count
    out = {
        "joint_names": hand.joint_names,
        "joint_angles": ik.joint_angles[0],
        "actuator_names": actuation.names,
        "actuation_torques": result.actuation_torques[0].reshape(n, -1),
        "joint_torques": result.joint_torques[0],
        "fingertip_forces": result.fingertip_forces[0],
        "normal_forces": result.normal_forces[0],
        "tangential_forces": result.tangential_forces[0],
        "cable_tension_positive": result.cable_positive[0],
        "in_friction_cone": result.in_friction_cone[0],
        "feasible": bool(result.feasible[0]),
        "singular": bool(result.singular[0]),
        "equilibrium_residual": result.equilibrium_residual()[0],
        "det_Ja": result.det_ja[0],
        "parameters": {
            **design.describe(),
            "load": list(load.wrench),
            "load_point": load.point,
            "method": method,
            "actuation": args.actuation,
            "torque_limit": args.torque_limit,
        },
        "load": load.describe(),
    }
    if args.json:
        print_json(out)
        return 0
    print(load.describe())
    print("design: " + ", ".join(f"{k}={v:g}" for k, v in design.describe().items()))
    if result.singular[0]:
        print("singular configuration: det(J_a^T) ~ 0, no unique actuation")
        return 0
    if np.isnan(result.actuation_torques[0]).all():
        print(
            "no actuation holds the object: equilibrium, friction cones, pull-only cables and "
            "the torque limit cannot all be met"
        )
        return 0
    for k, finger in enumerate(hand.fingers):
        torques = result.actuation_torques[0].reshape(n, -1)[k]
        force = result.fingertip_forces[0, k]
        print(
            f"{finger.name}: actuation {np.array2string(torques, precision=4)}  "
            f"F = {np.array2string(force, precision=4)}  F_n = {result.normal_forces[0, k]:.4f}  "
            f"|F_t| = {result.tangential_forces[0, k]:.4f}  "
            f"{'cables pull' if result.cable_positive[0, k] else 'a cable PUSHES'}  "
            f"{'in cone' if result.in_friction_cone[0, k] else 'OUTSIDE cone'}"
        )
    print(
        f"feasible: {bool(result.feasible[0])}   det(J_a^T) = {result.det_ja[0]:.6g}   "
        f"equilibrium residual = {result.equilibrium_residual()[0]:.2e}"
    )
    return 0
