"""``parallelgrasp statics``: torques, fingertip forces and friction cones of one grasp."""

from __future__ import annotations

import argparse

import numpy as np

from ..kinematics import contact_points
from ..kinematics.pads import anchored_hand
from ..statics import (
    disturbance_margin,
    limit_text,
    robust_feasibility,
    solve_statics,
)
from ..statics.wording import actuation_text, shown_design
from ..workspace import grasp_jacobians
from .options import (
    add_model_arguments,
    add_objective_argument,
    add_pose_arguments,
    add_statics_arguments,
    design_from_args,
    hand_from_args,
    load_box_from_args,
    load_from_args,
    method_from_args,
    pose_from_args,
    print_json,
    shared_keys,
    statics_options,
)
from .screws import solve_pose


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "statics", help="statics of one grasp (eqs. 6-8)",
        epilog="example: parallelgrasp statics --pose 0.1 0 1.0 0 0.2 0 --contact soft "
        "--torsional-friction 0.05 (docs/statics.md)",
    )
    add_model_arguments(parser)
    add_pose_arguments(parser)
    add_statics_arguments(parser)
    add_objective_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Solve and print."""
    hand = hand_from_args(args)
    design = design_from_args(hand, args)
    load = load_from_args(args, hand)
    method = method_from_args(hand, args)
    ik, result = solve_grasp(hand, design, load, method, args)
    box = load_box_from_args(args)
    robust = None if box is None else robust_feasibility(result, box)
    margin = disturbance_margin(result)
    feasible = bool(result.feasible[0] if robust is None else robust.feasible[0])
    if args.json:
        out = _json_entry(hand, design, load, method, ik, result)
        out["feasible"] = feasible
        out["nominal_feasible"] = bool(result.feasible[0])
        out["disturbance_margin"] = margin_json(margin, load)
        if robust is not None:
            out["load_box"] = {
                **robust.describe(load),
                "vertex_feasible": robust.vertex_feasible[0],
                "nominal_feasible": bool(result.feasible[0]),
            }
        print_json(out)
        return 0
    _print_text(hand, design, load, result, feasible if robust is not None else None)
    print(margin_text(margin, load))
    if robust is not None:
        held = int(robust.vertex_feasible[0].sum())
        print(
            f"{box.describe()}: holds {held} of {len(robust.offsets)} vertices, so "
            + ("every load of the box" if robust.feasible[0] else "NOT every load of the box")
        )
    return 0


def margin_json(margin, load) -> dict[str, object]:
    """The JSON of a grasp's disturbance margin, with whether its bounds met their tolerance."""
    return {
        "force": margin.force[0],
        "moment": margin.moment[0],
        "cone_jacobian_index": margin.cone_jacobian[0],
        "load_point": load.point,
        "method": margin.method,
        "relative_tolerance": margin.tolerance,
        "force_upper": margin.force_upper[0],
        "moment_upper": margin.moment_upper[0],
        "force_converged": bool(margin.converged("force")[0]),
        "moment_converged": bool(margin.converged("moment")[0]),
    }


def _bracket_text(lower: float, upper: float, converged: bool) -> str:
    """A margin's value, or its bracket when the bounds did not meet their tolerance."""
    if converged:
        return f"{lower:.6g}"
    return f"between {lower:.6g} and {upper:.6g} (the bounds did not converge)"


def margin_text(margin, load) -> str:
    """The text line of a grasp's disturbance margin (the same numbers as :func:`margin_json`)."""
    force = _bracket_text(margin.force[0], margin.force_upper[0], margin.converged("force")[0])
    moment = _bracket_text(margin.moment[0], margin.moment_upper[0], margin.converged("moment")[0])
    index = margin.cone_jacobian[0]
    index_text = (
        f"cone-Jacobian index {index:.6g}"
        if np.isfinite(index)
        else "no cone-Jacobian index (it needs the square problem of eq. 6)"
    )
    return (
        f"disturbance margin ({margin.method}, {load.point} reading): force {force}, "
        f"moment {moment}; {index_text}"
    )


def solve_grasp(hand, design, load, method: str, args: argparse.Namespace):
    """The IK of the pose and its statics under the command's options."""
    position, rotation = pose_from_args(args)
    ik = solve_pose(hand, position, rotation, joint_limits=args.joint_limits == "model")
    jacobians, screws = grasp_jacobians(hand, ik.joint_angles, method)
    result = solve_statics(
        hand, ik.joint_angles, screws, position, ik.contact_points, design, load,
        jacobians=jacobians, **statics_options(args, hand),
    )  # fmt: skip
    return ik, result


def anchored_grasp(hand, design, load, method: str, args: argparse.Namespace):
    """:func:`solve_grasp` for a motion from the grasp: the hand with its pads anchored there.

    Without pads, the hand and the grasp as they are. With pads, each contact is made a
    point fixed on both bodies at this grasp (:func:`parallelgrasp.kinematics.pads.
    anchored_hand`) and the statics are solved again at the same joint angles: the same
    forces, from a hand whose loop, stiffness and dynamics hold those points.
    """
    ik, result = solve_grasp(hand, design, load, method, args)
    if not np.any(hand.pads):
        return hand, ik, result
    position, rotation = pose_from_args(args)
    anchored = anchored_hand(hand, ik.joint_angles[0], position[0], rotation[0])
    jacobians, screws = grasp_jacobians(anchored, ik.joint_angles, method)
    result = solve_statics(
        anchored, ik.joint_angles, screws, position, contact_points(anchored, position, rotation),
        design, load, jacobians=jacobians, **statics_options(args, anchored),
    )  # fmt: skip
    return anchored, ik, result


def _json_entry(hand, design, load, method: str, ik, result) -> dict:
    """The JSON object of one grasp's statics (without margin and load box)."""
    actuation = result.actuation
    return {
        "joint_names": hand.joint_names,
        "joint_angles": ik.joint_angles[0],
        "actuator_names": actuation.names,
        "actuation_torques": _per_finger(result.actuation_torques[0], actuation.owner),
        "joint_torques": result.joint_torques[0],
        "contact_wrenches": result.contact_wrenches[0],
        "fingertip_forces": result.fingertip_forces[0],
        "normal_forces": result.normal_forces[0],
        "tangential_forces": result.tangential_forces[0],
        "cable_tension_positive": result.cable_positive[0],
        "in_friction_cone": result.in_friction_cone[0],
        # the smallest over contacts, as the indices define it: what --objective max-margin raises
        "friction_margin": result.friction_margin[0],
        "within_torque_limit": bool(result.within_limit[0]),
        "feasible": bool(result.feasible[0]),
        "singular": bool(result.singular[0]),
        "torque_limit_blocks": bool(result.limit_blocks[0]),
        "equilibrium_residual": result.equilibrium_residual()[0],
        "det_Ja": result.det_ja[0],
        "parameters": {**design.describe(), "method": method, **result.describe()},
        **shared_keys(result.describe()),
        "load_description": load.describe(),
    }


def _per_finger(values: np.ndarray, owner: np.ndarray) -> list[np.ndarray]:
    """Per finger, the values of its actuators."""
    return [values[owner == k] for k in range(int(owner.max()) + 1)]


def _limit_blocks_text(hand, result) -> str:
    """Why the torque limit makes the grasp infeasible, naming the actuators over theirs."""
    if result.solver != "square":
        return "infeasible because of the torque limit: without it the grasp is feasible"
    names = result.actuation.names
    limits = result.problem.limits
    over = result.over_limit()[0]
    torques = np.abs(result.actuation_torques[0])
    parts = [f"{names[i]} {torques[i]:.4g} above {limits[i]:g}" for i in np.flatnonzero(over > 0)]
    return "infeasible because of the torque limit: the grasp needs " + ", ".join(parts)


def design_text(design, result) -> str:
    """The design line: springs, and the cable ratio r only where the hand has cables."""
    values = shown_design(design.describe(), result)
    return "design: " + ", ".join(f"{k}={v:g}" for k, v in values.items())


def _finger_line(result, finger, k: int, torques) -> str:
    """One finger's actuation, force, cone and (where it has any) cable state."""
    force = result.fingertip_forces[0, k]
    moment = ""
    if result.contact_model.transmits_moment:
        moment = f"  m_n = {result.contact_wrenches[0, k, 3]:.4f}"
    actuation = result.problem.actuation
    cables = ""
    if actuation.pull_only[actuation.owner == k].any():
        cables = "  cables pull" if result.cable_positive[0, k] else "  a cable PUSHES"
    return (
        f"{finger.name}: actuation {np.array2string(torques[k], precision=4)}  "
        f"F = {np.array2string(force, precision=4)}  F_n = {result.normal_forces[0, k]:.4f}  "
        f"|F_t| = {result.tangential_forces[0, k]:.4f}{moment}{cables}  "
        f"{'in cone' if result.in_friction_cone[0, k] else 'OUTSIDE cone'}"
    )


def _print_text(hand, design, load, result, box_feasible: bool | None = None) -> None:
    """The grasp's statics as text; ``box_feasible``: feasible for every load of a load box."""
    print(load.describe())
    print(design_text(design, result))
    how = result.describe()
    limit = how["torque_limit"]
    print(
        f"{actuation_text(result)}, {result.contact_model.describe()}, "
        + ("no torque limit" if limit is None else f"torque limit {limit_text(limit)}")
        + f"; {how['solver']} solver, objective {how['objective']}"
    )
    if result.singular[0]:
        print(
            "singular configuration: the equilibrium equations are singular "
            "(cond_2 above 1e6), no unique actuation"
        )
        return
    if result.limit_blocks[0]:
        print(_limit_blocks_text(hand, result))
    if np.isnan(result.actuation_torques[0]).all():
        print(
            "no actuation holds the object: equilibrium, friction cones, pull-only cables and "
            "the torque limit cannot all be met"
        )
        return
    owner = result.actuation.owner
    torques = _per_finger(result.actuation_torques[0], owner)
    for k, finger in enumerate(hand.fingers):
        print(_finger_line(result, finger, k, torques))
    det = result.det_ja[0]
    if np.isfinite(det):
        det_text = f"{det:.6g}"
    elif result.problem.is_square:
        det_text = "n/a (no screw Jacobian: a finger's J_k is singular)"
    else:
        det_text = "n/a (J_a^T is not square)"
    nominal = bool(result.feasible[0])
    feasible = (
        f"feasible: {nominal}"
        if box_feasible is None
        else f"feasible for every load of the box: {box_feasible} (the nominal load alone: "
        f"{nominal})"
    )
    residual = result.equilibrium_residual()[0]
    residual_text = f"{residual:.2e}" if np.isfinite(residual) else "n/a (not solved)"
    print(f"{feasible}   det(J_a^T) = {det_text}   equilibrium residual = {residual_text}")
