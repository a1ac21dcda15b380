"""``parallelgrasp info``: a summary of a hand, its home grasp and that grasp's statics."""

from __future__ import annotations

import argparse
import contextlib
import io

import numpy as np

from ..errors import InvalidInput, UnreachablePose
from ..kinematics import finger_ranks, grasp_mobility, has_closed_form, rotation_matrices
from ..screws import coordinate_screws
from ..statics import contact_jacobians, limit_text, solve_statics
from ..workspace import grasp_jacobians, home_pose
from .options import (
    add_model_arguments,
    format_matrix,
    hand_from_args,
    model_load,
    print_json,
    shared_keys,
)
from .screws import ROWS, singular_fingers, solve_pose


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "info", help="summary of a hand model and its home grasp",
        epilog="example: parallelgrasp info --model trifinger (docs/commands.md)",
    )
    add_model_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def _describe_hand(hand) -> None:
    print(f"hand {hand.name!r} from {hand.source}")
    if hand.description:
        print(f"  {hand.description}")
    limit = limit_text(hand.torque_limit)
    joints = "+".join(str(s) for s in hand.finger_joint_counts)
    fingers = (
        f"{hand.finger_count} fingers x {hand.uniform_joints} joints"
        if hand.uniform_joints
        else f"{hand.finger_count} fingers ({joints} joints)"
    )
    print(
        f"  {fingers}; mu = {hand.friction:g}; "
        f"{hand.contact_model} contact; torque limit {limit}; "
        f"closed form: {'yes' if has_closed_form(hand) else 'no'}"
    )
    if hand.object_summary:
        print(f"  {hand.object_summary}")
    for finger, contact, normal, pad in zip(
        hand.fingers, hand.surface_points, hand.surface_normals, hand.pads, strict=True
    ):
        print(
            f"  {finger.name}: joints {', '.join(finger.joint_names)}; "
            f"tip frame {finger.tip_frame}; "
            f"contact {np.array2string(contact, precision=4)}, inward normal "
            f"{np.array2string(normal, precision=4)} (object frame)"
            + (f"; pad radius {pad:g}" if pad else "")
        )
    for i, name in enumerate(hand.joint_names):
        print(
            f"    {name}: limits [{hand.lower[i]:.4f}, {hand.upper[i]:.4f}] rad, "
            f"spring K = {hand.stiffness[i]:g}, delta = {hand.rest_angles[i]:g}"
        )
    for actuator in hand.actuators:
        joints = ", ".join(
            f"{hand.joint_names[j]} x {r:g}"
            for j, r in zip(actuator.joint_indices, actuator.reductions, strict=True)
        )
        print(f"  actuator {actuator.name}: {joints}")
    _describe_coordinates(hand)


def _describe_coordinates(hand) -> None:
    """The independent coordinates and the couplings that make them, for a coupled hand."""
    if not hand.couplings:
        return
    names = hand.coordinates.names
    print(
        f"  {len(names)} independent coordinate(s) for {hand.joint_count} joints "
        f"({', '.join(names)}), {len(hand.actuators)} motor(s); position couplings:"
    )
    for c in hand.couplings:
        print(f"    {c.follower} = {c.multiplier:g} x {c.leader} + {c.offset:g}  ({c.origin})")


def run(args: argparse.Namespace) -> int:
    """Print the summary, once all of it is known (a model refused prints nothing of it)."""
    hand = hand_from_args(args)
    if args.json:
        print_json(info_json(hand))
        return 0
    with contextlib.redirect_stdout(io.StringIO()) as summary:
        _describe_hand(hand)
        _print_home_grasp(hand)
    print(summary.getvalue(), end="")
    return 0


def _mobility(hand, jacobians, contacts, position):
    """The grasp's mobility in the hand's independent coordinates (pads: the real contacts)."""
    coordinates = hand.coordinates.matrix if hand.couplings else None
    points, moved = contact_jacobians(hand, position[None], contacts[None], jacobians[None])
    contacts, jacobians = points[0], moved[0]
    return grasp_mobility(jacobians, hand.finger_joint_counts, contacts, position, coordinates)


def _structure_text(hand, mobility) -> str:
    """A structure in words: what it can do and what its statics are."""
    return (
        f"a structure: {mobility.coordinates} coordinate(s) for {3 * hand.finger_count} "
        f"contact constraints (Grubler {mobility.grubler}), the object keeps no DoF with the "
        "contacts held; the hand holds it at the configuration built for it and cannot move "
        "it, and its statics are indeterminate (the couplings' reactions among the unknowns: "
        "the conic solver)"
    )


def _fewer_motors_text(hand, error: InvalidInput) -> str:
    """Why a hand with fewer motors than the grasp's equations has no statics at a given pose."""
    return (
        f"no statics at a given pose: {error.detail}; with {len(hand.actuators)} motors the "
        "object is in equilibrium only where it settles for the motors' inputs"
    )


def _home_statics(hand, ik, position, jacobians, screws):
    """The statics of the home grasp under the model's own load, contact and limit."""
    return solve_statics(
        hand, ik.joint_angles, screws, position, ik.contact_points, load=model_load(hand),
        jacobians=jacobians, torque_limit=hand.torque_limit,
    )  # fmt: skip


def _model_json(hand) -> dict[str, object]:
    """What ``info --json`` says of the model itself: joints, springs, contacts, actuators."""
    return {
        "name": hand.name,
        "source": str(hand.source),
        "description": hand.description,
        "finger_joint_counts": list(hand.finger_joint_counts),
        "joint_names": hand.joint_names,
        "lower": hand.lower,
        "upper": hand.upper,
        "stiffness": hand.stiffness,
        "rest_angles": hand.rest_angles,
        "friction": hand.friction,
        "model_contact": hand.contact_model,
        "model_torque_limit": hand.torque_limit,
        "closed_form": has_closed_form(hand),
        "contact_points": hand.contact_points,
        "surface_points": hand.surface_points,
        "contact_normals": hand.surface_normals,
        "pad_radii": hand.pads,
        "object": hand.object_summary,
        "actuators": [
            {"name": a.name, "joints": [hand.joint_names[j] for j in a.joint_indices],
             "reductions": list(a.reductions)}
            for a in hand.actuators
        ],
        "coordinates": list(hand.coordinates.names),
        "coordinate_count": hand.coordinate_count,
        "motors": len(hand.actuators),
        "couplings": [
            {"joint": c.follower, "follows": c.leader, "multiplier": c.multiplier,
             "offset": c.offset, "origin": c.origin}
            for c in hand.couplings
        ],
    }  # fmt: skip


def info_json(hand) -> dict[str, object]:
    """The JSON of ``info``: the hand, its home grasp and that grasp's statics (shared keys)."""
    pose = home_pose(hand)
    out: dict[str, object] = {**_model_json(hand), "home_pose": pose, "reachable": False}
    position = pose[None, :3]
    rotation = rotation_matrices(pose[3:4], pose[4:5], pose[5:6])
    try:
        ik = solve_pose(hand, position, rotation)
    except UnreachablePose as e:
        out["unreachable"] = e.detail
        return out
    jacobians, screws = grasp_jacobians(hand, ik.joint_angles, "pinocchio")
    out["reachable"] = True
    out["joint_angles"] = ik.joint_angles[0]
    out["mobility"] = _mobility_json(hand, jacobians[0], ik.contact_points[0], position[0])
    singular = [] if screws is None else singular_fingers(hand, screws)
    out["singular_fingers"] = singular
    out["screws"] = None if screws is None or singular else screws[0]
    out["coordinate_screws"] = (
        None if screws is None or singular else coordinate_screws(hand, screws)[0]
    )
    if singular and not _all_planar(hand, singular):
        return out
    try:
        statics = _home_statics(hand, ik, position, jacobians, screws)
    except InvalidInput as e:
        if e.name != "grasp problem":
            raise
        out["statics_note"] = _fewer_motors_text(hand, e)
        return out
    out.update(shared_keys(statics.describe()))
    out["actuation_torques"] = statics.actuation_torques[0]
    out["feasible"] = bool(statics.feasible[0])
    out["singular"] = bool(statics.singular[0])
    return out


def _mobility_json(hand, jacobians, contacts, position) -> dict[str, object]:
    """The grasp's mobility (:func:`print_mobility`'s numbers) as JSON."""
    mobility = _mobility(hand, jacobians, contacts, position)
    return {
        "grubler": mobility.grubler,
        "constraint_rank": mobility.constraint_rank,
        "constraint_rows": 3 * hand.finger_count,
        "constraint_columns": mobility.coordinates + 6,
        "coordinates": mobility.coordinates,
        "mobility": mobility.mobility,
        "object_dof": mobility.object_dof,
        "self_motions": mobility.self_motions,
        "structure": mobility.is_structure,
        "summary": _structure_text(hand, mobility) if mobility.is_structure else None,
        "fingers": [
            {"joints": f.joints, "rank": f.rank, "constrained": f.constrained,
             "self_motions": f.self_motions}
            for f in mobility.fingers
        ],
    }  # fmt: skip


def _print_home_grasp(hand) -> None:
    """The home grasp's joint angles, screws and statics, or why there are none."""
    pose = home_pose(hand)
    position = pose[None, :3]
    rotation = rotation_matrices(pose[3:4], pose[4:5], pose[5:6])
    where = f"home grasp (PX PY PZ YAW PITCH ROLL) = ({', '.join(f'{v:g}' for v in pose)})"
    try:
        ik = solve_pose(hand, position, rotation)
    except UnreachablePose as e:
        print(f"\n{where}: out of reach ({e.detail})")
        return
    jacobians, screws = grasp_jacobians(hand, ik.joint_angles, "pinocchio")
    columns = [name.replace("finger", "f").replace("_joint", "j") for name in hand.joint_names]
    print(f"\n{where}; joint angles [rad]:")
    print(
        "  " + "  ".join(f"{c}={v:.4f}" for c, v in zip(columns, ik.joint_angles[0], strict=True))
    )
    print_mobility(hand, jacobians[0], ik.contact_points[0], position[0])
    if screws is None:
        joints = "+".join(str(s) for s in hand.finger_joint_counts)
        print(f"no screw Jacobian (fingers of {joints} joints; a screw a joint needs three)")
    else:
        singular = singular_fingers(hand, screws)
        if singular:
            print(_no_screws_text(hand, singular))
            if not _all_planar(hand, singular):  # a singular pose: no unique statics
                return
        else:
            print("screw Jacobian J^T (Pinocchio; rows: force, moment about the palm origin):")
            print(format_matrix(screws[0], ROWS, columns))
    load = model_load(hand)
    try:
        statics = _home_statics(hand, ik, position, jacobians, screws)
    except InvalidInput as e:
        if e.name != "grasp problem":
            raise
        print(f"{load.describe()}: {_fewer_motors_text(hand, e)}")
        return
    if statics.singular[0]:
        print(f"{load.describe()}: singular grasp (its equilibrium equations), no unique torques")
        return
    print(
        f"{load.describe()}: actuation "
        f"{np.array2string(statics.actuation_torques[0], precision=4)}, "
        f"feasible: {bool(statics.feasible[0])} ({statics.solver} solver)"
    )


def _all_planar(hand, singular: list[str]) -> bool:
    """Every finger without screws has them by design (rank below 3), not by its pose."""
    ranks = dict(zip((f.name for f in hand.fingers), finger_ranks(hand).ranks, strict=True))
    return all(ranks[name] < 3 for name in singular)


def _no_screws_text(hand, singular: list[str]) -> str:
    """Why the home grasp has no screws: planar fingers (by design) or a singular pose."""
    ranks = dict(zip((f.name for f in hand.fingers), finger_ranks(hand).ranks, strict=True))
    planar = [name for name in singular if ranks[name] < 3]
    if _all_planar(hand, singular):
        return (
            f"no screws: {', '.join(planar)} cannot move its fingertip in three directions at "
            "any configuration (parallel joint axes: a planar finger); the statics below are "
            "the general grasp problem's"
        )
    return f"singular grasp: {', '.join(singular)} at a singular configuration; no screws"


def print_mobility(hand, jacobians: np.ndarray, contacts: np.ndarray, position: np.ndarray) -> None:
    """The grasp's mobility: Grubler's count, the constraint rank, what each finger does.

    Args:
        hand: the hand.
        jacobians: ``(n, 6, s)`` fingertip Jacobians at the grasp, palm axes.
        contacts: ``(n, 3)`` contact points, palm frame.
        position: ``(3,)`` the object's centre, palm frame.
    """
    mobility = _mobility(hand, jacobians, contacts, position)
    n, m = hand.finger_count, mobility.coordinates
    counted = f"{m} coordinates" if hand.couplings else f"{m}"
    print(
        f"mobility (point contacts as spherical pairs): Grubler count 6 - 3 x {n} + {counted} = "
        f"{mobility.grubler}; the {3 * n} x {m + 6} constraint system has rank "
        f"{mobility.constraint_rank} here: {mobility.mobility} DoF, the object "
        f"{mobility.object_dof}, finger self-motions {mobility.self_motions}"
    )
    if mobility.is_structure:
        print(f"  {_structure_text(hand, mobility)}")
    if mobility.constraint_rank < 3 * n and not mobility.is_structure:
        print(
            f"  the contact constraints are dependent at this grasp (rank "
            f"{mobility.constraint_rank} < {3 * n}): the object keeps more DoF than the count"
        )
    for finger, part in zip(hand.fingers, mobility.fingers, strict=True):
        text = f"  {finger.name} ({part.joints} joints, Jacobian rank {part.rank}): "
        if len(part.constrained):
            directions = "; ".join(
                np.array2string(np.round(u, 3) + 0.0, precision=3) for u in part.constrained
            )
            text += (
                f"constrains its contact along {directions} (palm frame): a constraint wrench "
                "no motor controls (the structure carries it)"
            )
        elif part.self_motions:
            text += (
                f"redundant, {part.self_motions} self-motion(s) that move no fingertip "
                "(balanced by its motors, springs or a coupling)"
            )
        elif hand.couplings:
            text += "every contact force component reaches its joints (what the motors do not "
            text += "balance, the couplings carry)"
        else:
            text += "every contact force component is balanced by its joints"
        print(text)
