"""``parallelgrasp stiffness``: will the grasp stay? Stiffness, free motions and stability."""

from __future__ import annotations

import argparse

import numpy as np

from ..dynamics import check_modes, grasp_modes, reflected_inertia
from ..errors import InvalidInput
from ..stiffness import GraspStability, grasp_stability
from .options import (
    actuator_models_from_args,
    add_actuator_model_arguments,
    add_model_arguments,
    add_objective_argument,
    add_pose_arguments,
    add_statics_arguments,
    design_from_args,
    finite_float,
    format_matrix,
    hand_from_args,
    length_scale_from_args,
    load_from_args,
    method_from_args,
    pose_from_args,
    print_json,
    shared_keys,
)
from .statics import anchored_grasp

MAX_SIMULATED = 1e3  # [s]: a longer --simulate is a typo, not a wish (steps are bounded too)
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
    add_objective_argument(parser)
    add_actuator_model_arguments(parser)
    parser.add_argument(
        "--simulate",
        type=finite_float,
        default=None,
        metavar="SECONDS",
        help="release the grasp along its lowest mode for this long (Pinocchio's constrained "
        "dynamics) and measure its frequency or departure rate",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Solve the grasp, then its stiffness; print."""
    hand = hand_from_args(args)
    design = design_from_args(hand, args)
    load = load_from_args(args, hand)
    method = method_from_args(hand, args)
    scale = length_scale_from_args(args)
    duration = _duration(args)
    hand, ik, statics = anchored_grasp(hand, design, load, method, args)
    models = actuator_models_from_args(args, statics.actuation)
    stability = grasp_stability(statics, models, scale)
    out = stability_json(stability, 0)
    rotation = pose_from_args(args)[1][0]
    if out["stable"] is not None:
        inertia = reflected_inertia(
            hand, ik.joint_angles[0], statics.problem.positions[0], rotation
        )
        modes = grasp_modes(stability, 0, inertia)
        out.update(modes_json(modes, inertia))
        if duration is not None:
            check = check_modes(hand, statics, ik.joint_angles[0], rotation, modes, inertia,
                                models, duration)  # fmt: skip
            out["simulation"] = simulation_json(check)
    out.update(shared_keys(statics.describe()))
    out["statics_feasible"] = bool(statics.feasible[0])
    out["actuator_names"] = list(statics.actuation.names)
    if args.json:
        print_json(out)
    else:
        _print_text(statics, stability, out)
    return 0


def _duration(args: argparse.Namespace) -> float | None:
    """``--simulate``: a positive time, at most :data:`MAX_SIMULATED` (checked first)."""
    if args.simulate is None:
        return None
    if not (0 < args.simulate <= MAX_SIMULATED):
        raise InvalidInput(
            "--simulate", f"need a time in (0, {MAX_SIMULATED:g}] seconds, got {args.simulate:g}"
        )
    return float(args.simulate)


def modes_json(modes, inertia: np.ndarray) -> dict[str, object]:
    """Frequencies (null where a mode departs), departure rates and modes."""
    return {
        "inertia_matrix": inertia,
        "frequencies": modes.frequencies,
        "departure_rates": modes.rates,
        "modes": modes.modes,
        "inertia_source": "the model's <inertial> elements (the project's hand models carry "
        "placeholder values: a check of consistency, not a real hand's frequencies)",
    }


def simulation_json(check) -> dict[str, object]:
    """The simulated release along the lowest mode."""
    difference = (
        None if check.measured is None else (check.measured - check.predicted) / check.predicted
    )
    return {
        "kind": check.kind,
        "predicted": check.predicted,
        "measured": check.measured,
        "relative_difference": difference,
        "dt": check.dt,
        "steps": check.steps,
        "max_loop_residual": check.max_loop_residual,
        "times": check.times,
        "displacement": check.displacement,
    }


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
    frequencies = [f"{v:.5g}" for v in out["frequencies"] if np.isfinite(v)]
    rates = [f"{v:.5g}" for v in out["departure_rates"] if np.isfinite(v)]
    print(
        "natural frequencies [rad/s]: "
        + (", ".join(frequencies) or "none")
        + "; departure rates [1/s]: "
        + (", ".join(rates) or "none")
        + " (the model's inertias)"
    )
    if "simulation" in out:
        sim = out["simulation"]
        measured = (
            "not measured (too short a run)"
            if sim["measured"] is None
            else (f"{sim['measured']:.5g} ({100 * sim['relative_difference']:+.2f} %)")
        )
        print(
            f"simulated {sim['steps']} steps of {sim['dt']:.3g} s along the lowest mode: "
            f"{sim['kind']} predicted {sim['predicted']:.5g}, measured {measured}; "
            f"loop gap at most {sim['max_loop_residual']:.2g}"
        )
