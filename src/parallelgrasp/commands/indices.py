"""``parallelgrasp indices``: performance indices over a slice's feasible workspace (Sec. III.C)."""

from __future__ import annotations

import argparse
import time

from ..indices import INDEX_LABELS, REFERENCE_INDEX, workspace_indices
from ..workspace import map_workspace
from .options import (
    add_actuator_model_arguments,
    add_model_arguments,
    add_objective_argument,
    add_slice_arguments,
    add_statics_arguments,
    design_from_args,
    hand_from_args,
    load_box_from_args,
    load_from_args,
    method_from_args,
    print_json,
    shared_keys,
    slice_from_args,
    statics_options,
)
from .quality import add_quality_arguments, check_map_work, cone_edges
from .statics import design_text
from .workspace import how_made, refuse_measure_zero, stability_models


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "indices",
        help="performance indices (det, condition, torques, friction margin) of a slice",
        description="Per-grasp indices over the feasible workspace of a slice, their summaries "
        "and their Spearman correlation with the mean |actuation torque| (Sec. III.C); with "
        "--actuator-model also the stability margin and the stable count.",
        epilog="example: parallelgrasp indices position --plot fig8.png (docs/figures.md)",
    )
    add_slice_arguments(parser)
    add_model_arguments(parser)
    add_statics_arguments(parser)
    add_objective_argument(parser)
    add_actuator_model_arguments(parser, scale=False)
    parser.add_argument(
        "--plot", metavar="FILE.png", help="draw Fig. 8: mean |actuation torque| vs det(J_a^T)"
    )
    parser.add_argument(
        "--quality",
        action="store_true",
        help="also the literature's quality indices (epsilon L1, L1 volume, sigma_min(G), "
        "isotropy) of every grasp: a 6-D hull each, about 10 ms a grasp",
    )
    add_quality_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


WORKSPACE_KEYS = (
    "slice",
    "grid_shape",
    "sample_count",
    "kinematic_count",
    "feasible_count",
    "feasible_percent",
    "singular_count",
)
STABILITY_KEYS = ("actuator_model", "length_scale", "stable_count", "stable_percent")


def run(args: argparse.Namespace) -> int:
    """Map the slice, compute the indices, print."""
    started = time.perf_counter()
    if args.plot:
        from ..plots import check_output_path

        check_output_path(args.plot)  # fail before the map, not after it
    hand = hand_from_args(args)
    check_map_work(args, hand)
    refuse_measure_zero(hand, "indices")
    design = design_from_args(hand, args)
    load = load_from_args(args, hand)
    models = stability_models(args, hand, design)  # checked before the map
    result = map_workspace(
        hand,
        slice_from_args(hand, args),
        design,
        load,
        method_from_args(hand, args),
        joint_limits=args.joint_limits == "model",
        load_box=load_box_from_args(args),
        actuator_model=models,
        **statics_options(args, hand),
    )
    summary = workspace_indices(
        result, quality=args.quality, cone_edges=cone_edges(args), torque_scale=args.torque_scale
    ).summary()
    if args.plot:
        from ..plots import plot_torque_determinant

        plot_torque_determinant(result, args.plot)
    workspace = result.summary()
    out = {key: workspace[key] for key in WORKSPACE_KEYS}
    out.update(summary)
    if "load_box" in workspace:
        out["load_box"] = workspace["load_box"]
    for key in STABILITY_KEYS:
        if key in workspace:
            out[key] = workspace[key]
    out["parameters"] = workspace["parameters"]
    out.update(shared_keys(result.statics.describe()))
    out["load_description"] = load.describe()
    out["plot"] = args.plot
    out["seconds"] = time.perf_counter() - started
    if args.json:
        print_json(out)
        return 0
    _print_text(out, design, load, result)
    return 0


def _print_text(out: dict, design, load, result) -> None:
    """The summary as a table."""
    print(
        f"{out['slice']} slice, grid {'x'.join(map(str, out['grid_shape']))}: "
        f"{out['feasible_count']} feasible of {out['kinematic_count']} reachable "
        f"({out['feasible_percent']:.2f} %); {load.describe()}"
    )
    print(design_text(design, result.statics))
    print(how_made(result))
    if "disturbance_margin" in out:
        print(f"disturbance margins: {out['disturbance_margin']['method']}")
    print(
        f"{'index over the feasible set':<26}{'min':>11}{'max':>11}{'mean':>11}{'median':>11}"
        f"  Spearman rho with {INDEX_LABELS[REFERENCE_INDEX]}"
    )
    for name in out["indices"]:
        stats = out["indices"][name]
        rho = out["spearman"].get(name, {}).get("rho") if name != REFERENCE_INDEX else None
        cells = "".join(
            f"{stats[key]:>11.4g}" if stats[key] is not None else f"{'-':>11}"
            for key in ("min", "max", "mean", "median")
        )
        correlation = f"{rho:+.3f}" if rho is not None else "-"
        print(f"{INDEX_LABELS[name]:<26}{cells}  {correlation}")
    if "load_box" in out:
        print(f"feasible set: every load of the {out['load_box']['vertex_count']}-vertex load box")
    if "stable_count" in out:
        print(
            f"stable and feasible (actuators {', '.join(out['actuator_model'])}): "
            f"{out['stable_count']} = {out['stable_percent']:.2f} % of the reachable; "
            f"stability margin in (dp / {out['length_scale']:.4g}, dphi)"
        )
    if out["plot"]:
        print(f"wrote {out['plot']}")
