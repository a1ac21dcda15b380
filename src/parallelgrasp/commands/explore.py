"""``parallelgrasp explore``: search springs and cable ratio for a larger workspace (Sec. III.B)."""

from __future__ import annotations

import argparse
import math
import sys

from ..design import (
    DesignGrid,
    ExplorationResult,
    design_grid,
    design_space,
    explore,
    parse_ranges,
    parse_steps,
)
from ..design.sample import DEFAULT_STRIDE, SAMPLES
from ..design.stable import REQUIREMENTS
from ..errors import InvalidInput
from ..model import HandModel
from ..statics import Load
from ..workspace import WorkspaceSlice
from .budget import BYTES_PER_DESIGN, check_memory
from .options import (
    MAX_MAGNITUDE,
    add_actuator_model_arguments,
    add_load_arguments,
    add_model_arguments,
    add_slice_arguments,
    add_solver_arguments,
    finite_float,
    friction_coefficient,
    hand_from_args,
    load_box_from_args,
    load_from_args,
    method_from_args,
    print_json,
    shared_keys,
    slice_from_args,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "explore", help="search springs and transmission ratio for the largest feasible workspace",
        epilog="example: parallelgrasp explore orientation --steps "
        "K2=7,K3=7,delta2=4,delta3=4,r=15 (docs/explore.md)",
    )
    add_slice_arguments(parser)
    add_model_arguments(parser)
    parser.add_argument(
        "--steps",
        metavar="K2=13,K3=13,delta2=7,delta3=7,r=30",
        help="values per parameter (default: the paper's grid, 248,430 sets)",
    )
    parser.add_argument(
        "--ranges",
        metavar="K2=0:3,K3=0:3,delta2=0:1.5708,delta3=0:1.5708,r=0.1:3",
        help="LO:HI per parameter, ends included",
    )
    parser.add_argument(
        "--sample",
        choices=SAMPLES,
        default="whole",
        help="third: finger 1's 120-degree sector only (exact for the position slice)",
    )
    parser.add_argument(
        "--sample-stride",
        type=int,
        metavar="S",
        help=f"sample every S-th pose along each axis of the slice (default {DEFAULT_STRIDE})",
    )
    parser.add_argument(
        "--mu", type=friction_coefficient, help="friction coefficient (default: the model's)"
    )
    parser.add_argument(
        "--torque-limit",
        type=finite_float,
        metavar="T",
        help="per-actuator limit on |actuation torque|; a grasp needing more is not feasible "
        "(default: none)",
    )
    add_load_arguments(parser)
    add_solver_arguments(parser)
    parser.add_argument(
        "--require",
        choices=REQUIREMENTS,
        default="feasible",
        help="stable: count only the feasible grasps that are also stable under "
        "--actuator-model (docs/explore.md)",
    )
    add_actuator_model_arguments(parser, scale=False)
    parser.add_argument(
        "--refine", action="store_true", help="refine the grid winner (bounded Nelder-Mead)"
    )
    parser.add_argument("--save", metavar="FILE.npz", help="checkpoint after every ratio, and save")
    parser.add_argument("--resume", metavar="FILE.npz", help="continue a checkpointed run")
    parser.add_argument("--json", action="store_true", help="print one JSON object, nothing else")
    parser.set_defaults(run=run)


def _grid_from_args(args: argparse.Namespace, hand: HandModel) -> DesignGrid:
    """The design grid of ``--steps`` and ``--ranges`` on the model's design space.

    Raises:
        InvalidInput: a range past :data:`MAX_MAGNITUDE`, or a grid too large for memory.
    """
    space = design_space(hand)
    ranges = parse_ranges(args.ranges, space) if args.ranges else None
    for name, bounds in (ranges or {}).items():
        if max(abs(v) for v in bounds) > MAX_MAGNITUDE:
            raise InvalidInput("--ranges", f"{name}: magnitudes above {MAX_MAGNITUDE:g} overflow")
    grid = design_grid(parse_steps(args.steps, space) if args.steps else None, ranges, space=space)
    check_memory(
        "--steps",
        f"a design grid of {grid.parameter_sets:,} parameter sets",
        grid.parameter_sets * BYTES_PER_DESIGN,
        "give fewer --steps",
    )
    return grid


def _check_stride(args: argparse.Namespace, workspace_slice: WorkspaceSlice) -> None:
    """Fill in the default ``--sample-stride``; refuse one above the slice's samples per axis."""
    if args.sample_stride is None:
        args.sample_stride = DEFAULT_STRIDE
    elif args.sample_stride > max(workspace_slice.grid_shape):
        raise InvalidInput(
            "--sample-stride",
            f"{args.sample_stride} is above the slice's {max(workspace_slice.grid_shape)} "
            "samples per axis",
        )


def run(args: argparse.Namespace) -> int:
    """Search and print."""
    hand = hand_from_args(args)
    grid = _grid_from_args(args, hand)
    load = load_from_args(args, hand)
    workspace_slice = slice_from_args(hand, args)
    _check_stride(args, workspace_slice)
    result = explore(
        hand,
        args.slice,
        workspace_slice=workspace_slice,
        grid=grid,
        sample=args.sample,
        stride=args.sample_stride,
        friction=args.mu,
        load=load,
        method=method_from_args(hand, args),
        joint_limits=args.joint_limits == "model",
        refine=args.refine,
        save=args.save,
        resume=args.resume,
        progress=not args.json and sys.stderr.isatty(),
        torque_limit=None if args.torque_limit == "none" else args.torque_limit,
        load_box=load_box_from_args(args),
        require=args.require,
        actuator_model=args.actuator_model,
    )
    summary = {**result.summary(), **shared_keys(result.describe())}
    if args.json:
        print_json(summary)
        return 0
    _print_text(result, summary, load)
    if args.save or args.resume:
        print(f"wrote {args.save or args.resume}")
    return 0


def _print_text(result: ExplorationResult, summary: dict[str, object], load: Load) -> None:
    """The search, its winner, the whole slice's percentages and the settings, as text."""
    best = summary["best"]
    paper = summary["paper_parameter_percents"]
    print(
        f"{summary['slice']} slice: {summary['parameter_sets']:,} parameter sets x "
        f"{summary['sample_count']:,} sampled grasps ({summary['sample']}, stride "
        f"{summary['sample_stride']}) = {summary['evaluations']:,} evaluations in "
        f"{summary['seconds']:.2f} s ({summary['evaluations_per_second']:.3g} /s)"
    )
    print(
        "best: "
        + ", ".join(f"{k}={best[k]:.4g}" for k in result.grid.names)
        + f"; {best['feasible_count']} feasible sampled grasps, "
        f"overall torque {best['total_torque']:.6g}"
    )
    gain = summary["gain_percent"]
    gain_text = "undefined" if math.isnan(gain) else f"{gain:+.2f} %"
    baseline = "eq. (14)" if summary["baseline"] == "eq14" else "the model's springs"
    paper_text = "".join(
        f"; eq. ({name[2:]}) {paper[name]:.2f} %" for name in ("eq15", "eq16") if name in paper
    )
    print(
        f"whole slice ({summary['kinematic_count']:,} kinematic grasps): best "
        f"{summary['best_percent']:.2f} %, {baseline} {summary['baseline_percent']:.2f} %, gain "
        f"{gain_text}{paper_text}"
    )
    if "refined" in summary:
        refined = summary["refined"]
        values = ", ".join(f"{k}={v:.4g}" for k, v in refined["parameters"].items())
        print(
            f"refined: {values}; {refined['feasible_count']} feasible sampled grasps "
            f"({refined['sample_gain']:+d}); whole slice {refined['best_percent']:.2f} % "
            f"({refined['gain_points']:+.2f} points)"
        )
    limit = summary["torque_limit"]
    print(
        f"{load.describe()}; mu {summary['mu']:g}; {summary['joint_limits']} joint limits; "
        + ("no torque limit" if limit is None else f"torque limit {limit:g} per actuator")
    )
    if result.actuator_model is not None:
        print(f"stable search: counted grasps are feasible and stable under actuator model "
              f"{','.join(result.actuator_model)}")  # fmt: skip
    if result.load_box is not None:
        print(f"robust search: every counted grasp holds the {result.load_box.describe()}")
