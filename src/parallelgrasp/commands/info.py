"""``parallelgrasp info``: a summary of a hand, its home grasp and that grasp's screws."""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import UnreachablePose
from ..kinematics import has_closed_form, rotation_matrices
from ..screws import screw_jacobian
from ..statics import PAPER_LOAD, solve_statics
from ..workspace import PAPER_Z
from .options import add_model_arguments, format_matrix, hand_from_args
from .screws import ROWS, singular_fingers, solve_pose


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser("info", help="summary of a hand model and its home grasp")
    add_model_arguments(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the summary."""
    hand = hand_from_args(args)
    print(f"hand {hand.name!r} from {hand.source}")
    print(
        f"  {hand.finger_count} fingers x {hand.joints_per_finger} joints; mu = {hand.friction:g}; "
        f"closed form: {'yes' if has_closed_form(hand) else 'no'}"
    )
    for finger, contact in zip(hand.fingers, hand.contact_points, strict=True):
        print(
            f"  {finger.name}: joints {', '.join(finger.joint_names)}; "
            f"tip frame {finger.tip_frame}; "
            f"contact {np.array2string(contact, precision=4)} (object frame)"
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
    _print_home_grasp(hand)
    return 0


def _print_home_grasp(hand) -> None:
    """The home grasp's joint angles, screws and statics, or why there are none."""
    position = np.array([[0.0, 0.0, PAPER_Z]])
    rotation = rotation_matrices([0.0], [0.0], [0.0])
    where = f"home grasp p = (0, 0, {PAPER_Z}), R = I"
    try:
        ik = solve_pose(hand, position, rotation)
    except UnreachablePose as e:
        print(f"\n{where}: out of reach ({e.detail})")
        return
    screws, _ = screw_jacobian(hand, ik.joint_angles, "pinocchio")
    columns = [name.replace("finger", "f").replace("_joint", "j") for name in hand.joint_names]
    print(f"\n{where}; joint angles [rad]:")
    print(
        "  " + "  ".join(f"{c}={v:.4f}" for c, v in zip(columns, ik.joint_angles[0], strict=True))
    )
    singular = singular_fingers(hand, screws)
    if singular:
        print(f"singular grasp: {', '.join(singular)} at a singular configuration; no screws")
        return
    statics = solve_statics(
        hand, ik.joint_angles, screws, position, ik.contact_points, load=PAPER_LOAD
    )
    print("screw Jacobian J^T (Pinocchio; rows: force, moment about the palm origin):")
    print(format_matrix(screws[0], ROWS, columns))
    if statics.singular[0]:
        print(f"{PAPER_LOAD.describe()}: singular actuation (det J_a^T ~ 0), no unique torques")
        return
    print(
        f"{PAPER_LOAD.describe()}: actuation "
        f"{np.array2string(statics.actuation_torques[0], precision=4)}, "
        f"feasible: {bool(statics.feasible[0])}"
    )
