"""``parallelgrasp stiffness``: will the grasp stay? Stiffness, free motions and stability."""

from __future__ import annotations

import argparse

import numpy as np

from ..stiffness import GraspStability, grasp_stability
from .options import (
    actuator_models_from_args,
    add_actuator_model_arguments,
    add_model_arguments,
    add_pose_arguments,
    add_statics_arguments,
    design_from_args,
    format_matrix,
    hand_from_args,
    length_scale_from_args,
    load_from_args,
    method_from_args,
    print_json,
    shared_keys,
)
from .statics import solve_grasp

AXES = ("dpx", "dpy", "dpz", "dphx", "dphy", "dphz")
WRENCH = ("fx", "fy", "fz", "mx", "my", "mz")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "stiffness",
        help="stiffness and stability of one grasp (K = -dW/dx)",
        epilog="example: parallelgrasp stiffness --pose 0.1 0 1.0 0 0.2 0 "
        "--actuator-model position,force,position,force,position,force "
        "(docs/stiffness.md)",
    )
    add_model_arguments(parser)
    add_pose_arguments(parser)
    add_statics_arguments(parser)
    add_actuator_model_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Solve the grasp, then its stiffness; print."""
    hand = hand_from_args(args)
    design = design_from_args(hand, args)
    load = load_from_args(args, hand)
    method = method_from_args(hand, args)
    scale = length_scale_from_args(args)
    ik, statics = solve_grasp(hand, design, load, method, args)
    models = actuator_models_from_args(args, statics.actuation)
    stability = grasp_stability(statics, models, scale)
    out = stability_json(stability, 0)
    out.update(shared_keys(statics.describe()))
    out["statics_feasible"] = bool(statics.feasible[0])
    out["actuator_names"] = list(statics.actuation.names)
    if args.json:
        print_json(out)
    else:
        _print_text(statics, stability, out)
    return 0


def stability_json(stability: GraspStability, row: int) -> dict[str, object]:
    """The JSON keys of one grasp's stiffness (``stiffness --json``)."""
    free = int(stability.free_dof[row])
    solved = bool(np.isfinite(stability.stiffness_matrix[row]).all())
    return {
        "stiffness_matrix": stability.stiffness_matrix[row],
        "actuator_model": list(stability.actuator_model),
        "length_scale": stability.length_scale,
        "symmetric": bool(stability.symmetric[row]),
        "free_dof": free,
        "free_basis": stability.free_basis[row, :, :free],
        "restricted_stiffness": stability.restricted[row, :free, :free],
        "eigenvalues": stability.eigenvalues[row, :free],
        "eigenvectors": stability.eigenvectors[row, :, :free],
        "stable": bool(stability.stable[row]) if solved else None,
        "rigid": solved and free == 0,
        "stability_test": (
            "the restricted stiffness is positive definite"
            if stability.symmetric[row]
            else "every eigenvalue has a positive real part (divergence only; flutter is not "
            "assessed)"
        ),
    }


def _print_text(statics, stability: GraspStability, out: dict) -> None:
    print(
        f"{statics.problem.load.describe()}; {statics.actuation.describe()}, "
        f"{statics.contact_model.describe()}; statics feasible: {out['statics_feasible']}"
    )
    if out["stable"] is None:
        print("no stiffness: the grasp is singular or has no solution")
        return
    print("K = -dW/dx, every actuator a force source (rows: force, moment about the centre):")
    print(format_matrix(stability.stiffness_matrix[0], WRENCH, AXES))
    print(
        "actuators: "
        + ", ".join(
            f"{name} {model}"
            for name, model in zip(out["actuator_names"], out["actuator_model"], strict=True)
        )
    )
    symmetric = "symmetric" if out["symmetric"] else "not symmetric (a non-potential load)"
    print(f"K is {symmetric}; eigenvalues in (dp / L, dphi), L = {out['length_scale']:.4g}")
    if out["rigid"]:
        print("rigid: the held actuators leave no free motion (free_dof 0); stable")
        return
    values = ", ".join(f"{v:.6g}" for v in out["eigenvalues"])
    print(f"free motions: {out['free_dof']}; eigenvalues (ascending): {values}")
    verdict = "stable" if out["stable"] else "UNSTABLE, not stable"
    margin = out["eigenvalues"][0]
    print(f"{verdict}: the test is that {out['stability_test']}; margin {margin:.6g}")
