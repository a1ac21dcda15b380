"""``parallelgrasp quality``: the grasping literature's quality indices of one grasp."""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import InvalidInput
from ..kinematics import surface_contacts
from ..quality import DEFAULT_CONE_EDGES, grasp_quality
from .options import (
    add_model_arguments,
    add_pose_arguments,
    friction_coefficient,
    hand_from_args,
    integer,
    pose_from_args,
    positive_float,
    print_json,
)
from .screws import solve_pose

# Epsilon L-infinity is the hull of up to (m + 1)^n points (m edges, n contacts), whose cost
# qhull does not let one predict closely: the default 8 edges take about 1 s on three
# contacts (729 points) and 30 s on four (6,561), 16 edges on three (4,913) 26 s. Past the
# default on four contacts the work is refused before it starts.
MAX_MINKOWSKI_POINTS = 9**4
MAX_CONE_EDGES = 10**6  # the integer's own bound; the product above is the real one
# epsilon L1 of every grasp of a map (indices --quality) is a hull of n m points a grasp:
# 10 ms at 24 points (8 edges, 3 contacts), 20 ms at 48, 0.16 s at 96, 2 s at 192.
MAX_MAP_HULL_POINTS = 64
# The torque scale divides the moments: a factor past this from the grasp's own size (the
# largest distance from the object centre to a contact) leaves the forces or the moments
# below round-off in the wrench hull, and epsilon then measures nothing.
TORQUE_SCALE_FACTOR = 1e6


def add_quality_arguments(parser: argparse.ArgumentParser) -> None:
    """``--cone-edges`` and ``--torque-scale``."""
    parser.add_argument(
        "--cone-edges",
        type=integer(3, MAX_CONE_EDGES),
        metavar="M",
        help=f"edges of each linearised friction cone (default {DEFAULT_CONE_EDGES})",
    )
    parser.add_argument(
        "--torque-scale",
        type=positive_float,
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
        epilog="example: parallelgrasp quality --pose 0 0 1.15 0 0.2 0.1 (docs/robust.md)",
    )
    add_model_arguments(parser)
    add_pose_arguments(parser)
    parser.add_argument(
        "--mu", type=friction_coefficient, help="friction coefficient (default: the model's)"
    )
    add_quality_arguments(parser)
    parser.add_argument(
        "--joint-limits", choices=("model", "ignore"), default="model",
        help="ignore: every real IK solution (the paper's kinematic workspace)",
    )  # fmt: skip
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def cone_edges(args: argparse.Namespace) -> int:
    """``--cone-edges``, or the default."""
    return DEFAULT_CONE_EDGES if args.cone_edges is None else args.cone_edges


def check_map_work(args: argparse.Namespace, hand) -> None:
    """``indices``: the quality flags need ``--quality``; its hulls are bounded a grasp."""
    if not args.quality:
        for flag, value in (
            ("--cone-edges", args.cone_edges),
            ("--torque-scale", args.torque_scale),
        ):
            if value is not None:
                raise InvalidInput(flag, "applies with --quality only")
        return
    contacts = hand.finger_count
    points = cone_edges(args) * contacts
    check_torque_scale(args.torque_scale, hand)
    if points > MAX_MAP_HULL_POINTS:
        raise InvalidInput(
            "--cone-edges",
            f"{cone_edges(args)} edges on {contacts} contacts make every grasp's epsilon L1 a "
            f"hull of {points} points, more than {MAX_MAP_HULL_POINTS} (about 50 ms a grasp; "
            "192 points take 2 s); use fewer edges",
        )


def check_work(edges: int, contacts: int) -> None:
    """Refuse cones whose L-infinity hull has more than :data:`MAX_MINKOWSKI_POINTS` points."""
    points = (edges + 1) ** contacts
    if points > MAX_MINKOWSKI_POINTS:
        raise InvalidInput(
            "--cone-edges",
            f"{edges} edges on {contacts} contacts make epsilon L-infinity a hull of up to "
            f"{points:,} points, more than {MAX_MINKOWSKI_POINTS:,} (8 edges on 4 contacts, "
            "about 30 s); use fewer edges",
        )


def check_torque_scale(scale: float | None, hand) -> None:
    """Refuse a torque scale more than :data:`TORQUE_SCALE_FACTOR` from the grasp's size.

    The size is the default scale: the largest distance from the object centre to a contact,
    the same for every grasp of the hand's rigid object.
    """
    if scale is None:
        return
    size = float(np.linalg.norm(np.asarray(hand.contact_points), axis=1).max())
    if not (size / TORQUE_SCALE_FACTOR <= scale <= size * TORQUE_SCALE_FACTOR):
        raise InvalidInput(
            "--torque-scale",
            f"{scale:g} is more than {TORQUE_SCALE_FACTOR:g} times from the grasp's size "
            f"{size:.4g} (the largest centre-to-contact distance): the moments or the forces "
            "would vanish in round-off",
        )


def run(args: argparse.Namespace) -> int:
    """Compute and print."""
    hand = hand_from_args(args)
    edges = cone_edges(args)
    check_work(edges, hand.finger_count)
    check_torque_scale(args.torque_scale, hand)
    position, rotation = pose_from_args(args)
    ik = solve_pose(hand, position, rotation, joint_limits=args.joint_limits == "model")
    friction = hand.friction if args.mu is None else args.mu
    try:
        points, normals = surface_contacts(hand, position, ik.contact_points)
        quality = grasp_quality(
            points, position, friction, edges, args.torque_scale, normals=normals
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
