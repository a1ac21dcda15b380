"""``parallelgrasp hands``: the bundled real hands, by name, with their fingers and motors."""

from __future__ import annotations

import argparse

from ..model import BUNDLED, HandModel, load_hand
from ..workspace import home_pose
from .options import print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "hands",
        help="list the bundled real hands (use a name with --model)",
        description="The real hands bundled by name: sidecars over the URDF and meshes of the "
        "installed example-robot-data package.",
        epilog="example: parallelgrasp hands (docs/hands.md)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON list")
    parser.set_defaults(run=run)


def describe(name: str, hand: HandModel) -> dict[str, object]:
    """One hand's entry: name, fingers, joints per finger, coordinates, actuators, home pose."""
    return {
        "name": name,
        "fingers": hand.finger_count,
        "finger_names": [f.name for f in hand.fingers],
        "joints": [len(f.joint_names) for f in hand.fingers],
        "coordinates": hand.coordinate_count,
        "actuators": len(hand.actuators),
        "torque_limit": hand.torque_limit,
        "source": hand.description,
        "home_pose": [float(v) for v in home_pose(hand)],
    }


def run(args: argparse.Namespace) -> int:
    """Load each bundled hand and list it."""
    entries = [describe(name, load_hand(name)) for name in BUNDLED]
    if args.json:
        print_json(entries)
        return 0
    for entry in entries:
        joints = "+".join(str(j) for j in entry["joints"])
        pose = " ".join(f"{v:g}" for v in entry["home_pose"])
        print(
            f"{entry['name']:10s} {entry['fingers']} fingers ({joints} joints), "
            f"{entry['coordinates']} coordinates, {entry['actuators']} actuators; home pose {pose}"
        )
        if entry["source"]:
            print(f"{'':10s} {entry['source']}")
    return 0
