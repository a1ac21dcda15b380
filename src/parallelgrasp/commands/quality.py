"""``parallelgrasp quality``: the grasping literature's quality indices of one grasp."""

from __future__ import annotations

import argparse

from ..errors import InvalidInput
from ..quality import DEFAULT_CONE_EDGES, grasp_quality
from .options import (
    add_model_arguments,
    add_pose_arguments,
    hand_from_args,
    pose_from_args,
    print_json,
)
from .screws import solve_pose


def add_quality_arguments(parser: argparse.ArgumentParser) -> None:
    """``--cone-edges`` and ``--torque-scale``."""
    parser.add_argument(
        "--cone-edges",
        type=int,
        default=DEFAULT_CONE_EDGES,
        metavar="M",
        help=f"edges of each linearised friction cone (default {DEFAULT_CONE_EDGES})",
    )
    parser.add_argument(
        "--torque-scale",
        type=float,
        metavar="L",
        help="characteristic length dividing the moments (default: the largest distance from "
        "the object centre to a contact)",
    )


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "quality",
        help="Ferrari-Canny epsilon (L1, L-infinity), wrench-space volume, sigma_min(G) of a grasp",
        description="Grasp quality indices of the literature from the grasp's contacts: unit "
        "normal force, cones linearised by M edges, moments about the object centre over L.",
    )
    add_model_arguments(parser)
    add_pose_arguments(parser)
    parser.add_argument("--mu", type=float, help="friction coefficient (default: the model's)")
    add_quality_arguments(parser)
    parser.add_argument(
        "--joint-limits", choices=("model", "ignore"), default="model",
        help="ignore: every real IK solution (the paper's kinematic workspace)",
    )  # fmt: skip
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Compute and print."""
    hand = hand_from_args(args)
    position, rotation = pose_from_args(args)
    ik = solve_pose(hand, position, rotation, joint_limits=args.joint_limits == "model")
    friction = hand.friction if args.mu is None else args.mu
    try:
        quality = grasp_quality(
            ik.contact_points, position, friction, args.cone_edges, args.torque_scale
        )
    except InvalidInput as e:
        flag = {"cone edges": "--cone-edges", "torque scale": "--torque-scale", "friction": "--mu"}
        raise InvalidInput(flag.get(e.name, e.name), e.detail) from e
    out = quality.as_dict()
    if args.json:
        print_json(out)
        return 0
    print(
        f"cones linearised by {out['cone_edges']} edges, mu = {out['friction']:g}, unit normal "
        f"force; moments about the object centre / L = {out['torque_scale']:.4g}"
    )
    for key in ("epsilon_l1", "epsilon_linf", "volume_l1", "sigma_min_G", "isotropy_G"):
        print(f"{key:<14}{out[key]:.6g}")
    return 0
