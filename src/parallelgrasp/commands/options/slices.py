"""Options that shape a workspace slice: its name, resolution and ranges."""

from __future__ import annotations

import argparse

from ...errors import InvalidInput
from ...model import HandModel
from ...workspace import DEFAULT_RESOLUTION, PAPER_Z, SLICES, WorkspaceSlice, make_slice
from ..budget import check_memory, map_bytes
from .common import finite_float


def add_slice_arguments(
    parser: argparse.ArgumentParser,
    optional: bool = False,
    flag: bool = False,
    extra: tuple[str, ...] = (),
) -> None:
    """The slice and its grid; ``flag`` names the slice with ``--slice`` (default orientation).

    ``extra``: slice names beyond the pose slices that the command handles itself.
    """
    choices = (*SLICES, *extra)
    if flag:
        parser.add_argument("--slice", choices=choices, default="orientation")
    elif optional:
        parser.add_argument("slice", choices=choices, nargs="?", default="orientation")
    else:
        parser.add_argument("slice", choices=choices)
    defaults = ", ".join(f"{name} {value}" for name, value in DEFAULT_RESOLUTION.items())
    parser.add_argument(
        "--resolution",
        type=int,
        help=f"samples per swept axis, ends included (default: {defaults})",
    )
    parser.add_argument(
        "--z", type=finite_float, help=f"orientation slice: object height (default {PAPER_Z})"
    )
    for axis in ("pitch", "roll"):
        parser.add_argument(
            f"--{axis}-range",
            nargs=2,
            type=finite_float,
            metavar=("LO", "HI"),
            help=f"orientation slice: {axis} swept over [LO, HI] rad (default: -pi/2 pi/2)",
        )
    parser.add_argument(
        "--box",
        nargs=6,
        type=finite_float,
        metavar=("XLO", "XHI", "YLO", "YHI", "ZLO", "ZHI"),
        help="position slice box (default: one holding every reachable position)",
    )


# The options that shape each slice; giving one of another slice is refused, not ignored.
SLICE_OPTIONS = {
    "orientation": {"z": "--z", "pitch_range": "--pitch-range", "roll_range": "--roll-range"},
    "position": {"box": "--box"},
}


def slice_options_from_args(args: argparse.Namespace) -> dict[str, object]:
    """The slice options as :func:`parallelgrasp.workspace.make_slice` keywords (its name too).

    Raises:
        InvalidInput: an option of the other slice.
    """
    options: dict[str, object] = {"name": args.slice}
    for name, options_of in SLICE_OPTIONS.items():
        for dest, flag in options_of.items():
            value = getattr(args, dest, None)
            if value is None:
                continue
            if name != args.slice:
                raise InvalidInput(flag, f"applies to the {name} slice, not the {args.slice} one")
            options[dest] = tuple(value) if isinstance(value, list) else value
    resolution = DEFAULT_RESOLUTION[args.slice] if args.resolution is None else args.resolution
    options["resolution"] = resolution
    return options


def slice_from_args(
    hand: HandModel, args: argparse.Namespace, bytes_per_pose: int | None = None
) -> WorkspaceSlice:
    """The pose grid of the slice options, its memory checked before it is built.

    Args:
        hand: the hand.
        args: the parsed options.
        bytes_per_pose: memory the command needs a pose (default: a map with the statics
            options of ``args``).

    Raises:
        InvalidInput: an option of the other slice, or a grid too large for the memory.
    """
    options = slice_options_from_args(args)
    resolution = options["resolution"]
    poses = resolution ** (2 if args.slice == "orientation" else 3) if resolution > 0 else 0
    if bytes_per_pose is None:
        contact = getattr(args, "contact", None) or hand.contact_model  # the word; the model's
        bytes_per_pose = map_bytes(getattr(args, "actuation", None) or "cable", contact)
    check_memory(
        "--resolution",
        f"the {args.slice} slice at {resolution} samples per axis ({poses:,} poses)",
        poses * bytes_per_pose,
        "use a coarser --resolution",
    )
    return make_slice(hand, **options)
