"""``parallelgrasp model``: generate a hand variant's URDF from xacro parameters."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import ModelError
from ..files import atomic_write
from ..model import default_model_path, generate_urdf, load_urdf, load_with_yourdfpy
from .options import add_model_arguments, parse_settings, print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "model",
        help="write the URDF of a hand variant",
        description="Expand a xacro model with parameters into URDF; the "
        "result is checked by loading it in Pinocchio and yourdfpy.",
        epilog="example: parallelgrasp model --set palm_diameter=2.4 --set distal_length=0.8 -o "
        "hand.urdf (docs/model.md)",
    )
    add_model_arguments(parser)
    parser.add_argument("-o", "--output", metavar="FILE", help="write here instead of stdout")
    parser.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object (the hand's counts, and the URDF text without --output)",
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Generate, check, write."""
    source = Path(args.model) if args.model else default_model_path()
    if source.is_dir():
        raise ModelError(str(source), "is a folder; expected a *.urdf.xacro file")
    if not source.is_file():
        raise ModelError(str(source), "file not found")
    if not source.name.endswith(".xacro"):
        raise ModelError(str(source), "the model command expands xacro files (*.urdf.xacro)")
    urdf = generate_urdf(source, parse_settings(args.settings))
    hand = load_urdf(urdf, str(source))
    try:
        load_with_yourdfpy(urdf)
    except Exception as e:  # yourdfpy raises many types; any is a broken model
        raise ModelError(str(source), f"yourdfpy cannot load the result: {e}") from e
    summary = {
        "source": str(source),
        "parameters": parse_settings(args.settings),
        "finger_count": hand.finger_count,
        "joint_count": hand.joint_count,
    }
    if args.output is None:
        if args.json:
            print_json({**summary, "output": None, "urdf": urdf})
        else:
            print(urdf, end="")
        return 0
    target = Path(args.output)
    try:
        atomic_write(target, lambda stream: stream.write(urdf.encode()))
    except OSError as e:
        raise ModelError(str(target), f"cannot write: {e.strerror}") from e
    if args.json:
        print_json({**summary, "output": str(target)})
        return 0
    print(f"wrote {target}: {hand.finger_count} fingers, {hand.joint_count} joints")
    return 0
