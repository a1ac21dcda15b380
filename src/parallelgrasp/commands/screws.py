"""``parallelgrasp screws``: the screw Jacobian of one grasp, Pinocchio beside the closed form."""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from ..errors import InvalidInput, UnreachablePose
from ..kinematics import (
    contact_points,
    finger_ranks,
    fingertip_jacobians,
    has_closed_form,
    inverse_kinematics,
    resolve_method,
)
from ..kinematics.pads import anchored_hand
from ..model import HandModel
from ..screws import coordinate_screws, finger_screws, screw_jacobian
from .options import (
    add_model_arguments,
    add_pose_arguments,
    format_matrix,
    hand_from_args,
    pose_from_args,
    print_json,
)

ROWS = ("fx", "fy", "fz", "mx", "my", "mz")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "screws", help="screw Jacobian J^T of a grasp (eq. 3, 12)",
        epilog="example: parallelgrasp screws --pose 0 0 1.15 0 0.2 -0.1 (docs/commands.md)",
    )
    add_model_arguments(parser)
    add_pose_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def solve_pose(
    hand: HandModel, position: np.ndarray, rotation: np.ndarray, joint_limits: bool = True
):
    """IK of one pose (closed form where available), raising for an unreachable pose."""
    method = resolve_method(hand, "auto")
    ik = inverse_kinematics(hand, position, rotation, method=method, joint_limits=joint_limits)
    if not ik.reachable[0]:
        names = tuple(f.name for f in hand.fingers)
        failing = [names[k] for k in np.flatnonzero(ik.finger_status[0])]
        raise UnreachablePose(failing, "; ".join(ik.failures(0, names)))
    return ik


def singular_fingers(hand: HandModel, screws: np.ndarray) -> list[str]:
    """Names of the three-joint fingers whose screws ``(N, 6, m)`` are not finite (singular).

    ``None`` (fingers without a square Jacobian have no screws) names none; fingers of two or
    four joints have no screws and are never named.
    """
    if screws is None:
        return []
    finite = np.isfinite(screws).all(axis=(0, 1))
    return [
        f.name
        for f, columns in zip(hand.fingers, hand.finger_columns, strict=True)
        if len(columns) == 3 and not finite[columns].all()
    ]


def check_screws(hand: HandModel, screws: np.ndarray) -> None:
    """Refuse a grasp whose screws ``(N, 6, m)`` do not exist (a finger Jacobian is singular).

    Raises:
        InvalidInput: naming the singular fingers.
    """
    fingers = singular_fingers(hand, screws)
    if not fingers:
        return
    ranks = finger_ranks(hand).ranks
    named = {f.name: int(r) for f, r in zip(hand.fingers, ranks, strict=True)}
    planar = [name for name in fingers if named[name] < 3]
    if planar:
        raise InvalidInput(
            "--pose",
            f"no screws: {', '.join(planar)} cannot move its fingertip in three directions at "
            f"any configuration (its joints' fingertip Jacobian has rank "
            f"{min(named[name] for name in planar)}: parallel axes, a planar finger), so "
            "J_k^-T and the screws J^T (eq. 6) do not exist for this hand; the statics "
            "solve the general grasp problem (parallelgrasp statics)",
        )
    raise InvalidInput(
        "--pose",
        f"singular grasp: {', '.join(fingers)} at a singular configuration (fully "
        "stretched or folded; the fingertip Jacobian has no inverse), so the screws J^T "
        "(eq. 6) are undefined at this pose",
    )


def run(args: argparse.Namespace) -> int:
    """Compute and print."""
    hand = hand_from_args(args)
    position, rotation = pose_from_args(args)
    ik = solve_pose(hand, position, rotation)
    if np.any(hand.pads):  # the screws of the real contacts: the pads anchored at this grasp
        hand = anchored_hand(hand, ik.joint_angles[0], position[0], rotation[0])
        jacobians = fingertip_jacobians(hand, ik.joint_angles, angular=True, with_tips=False)[0]
        ik = dataclasses.replace(ik, contact_points=contact_points(hand, position, rotation),
                                 jacobians=jacobians)  # fmt: skip
    # A screw a joint exists in a three-joint finger (point contacts); the others' are null.
    if hand.uniform_joints == 3:
        pinocchio = screw_jacobian(hand, ik.joint_angles, "pinocchio")[0]
    else:
        pinocchio = finger_screws(hand, ik.jacobians, ik.contact_points)[0]
    closed = (
        screw_jacobian(hand, ik.joint_angles, "closed_form")[0] if has_closed_form(hand) else None
    )
    check_screws(hand, pinocchio if closed is None else np.concatenate([pinocchio, closed]))
    difference = float(np.abs(pinocchio - closed).max()) if closed is not None else None
    # A column per independent coordinate (J^T E): the joints' own without couplings.
    per_coordinate = None if pinocchio is None else coordinate_screws(hand, pinocchio)
    if args.json:
        print_json(
            {
                "joint_names": hand.joint_names,
                "joint_angles": [ik.joint_angles[0][c] for c in hand.finger_columns],
                "contact_points": ik.contact_points[0],
                "screws_pinocchio": pinocchio[0] if pinocchio is not None else None,
                "screws_closed_form": closed[0] if closed is not None else None,
                "max_abs_difference": difference,
                "coordinate_names": hand.coordinates.names,
                "screws_coordinates": per_coordinate[0] if per_coordinate is not None else None,
            }
        )
        return 0
    columns = [name.replace("finger", "f").replace("_joint", "j") for name in hand.joint_names]
    print(
        "joint angles [rad]: "
        + "  ".join(f"{c}={v:.6f}" for c, v in zip(columns, ik.joint_angles[0], strict=True))
    )
    joints = "+".join(str(s) for s in hand.finger_joint_counts)
    if pinocchio is None:
        print(
            f"\nno screw Jacobian: fingers of {joints} joints (a joint has one screw only in a "
            "three-joint finger; the statics use the general grasp problem)"
        )
        return 0
    print("\nJ^T from Pinocchio frame Jacobians (rows: force, moment about the palm origin)")
    print(format_matrix(pinocchio[0], ROWS, columns))
    others = [f.name for f in hand.fingers if len(f.joint_names) != 3]
    if others:
        print(
            f"no screws (nan) for {', '.join(others)}: fingers of {joints} joints, a screw a "
            "joint only in a three-joint finger (null in --json)"
        )
    if hand.couplings:
        print("\nJ^T E, a column per independent coordinate (unit torques E[:, i] at its joints)")
        print(format_matrix(per_coordinate[0], ROWS, list(hand.coordinates.names)))
    if closed is not None:
        print("\nJ^T in closed form, eq. (12)")
        print(format_matrix(closed[0], ROWS, columns))
        print(f"\nmax |Pinocchio - closed form| = {difference:.3e}")
    return 0
