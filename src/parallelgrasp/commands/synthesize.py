"""``parallelgrasp synthesize``: sweep hand geometries on Dask (dimensional synthesis)."""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
from pathlib import Path

from ..design import design_space, parse_ranges, parse_steps
from ..design.kernel import worker_count
from ..design.sample import DEFAULT_STRIDE, SAMPLES
from ..errors import InvalidInput, InvalidParameter
from ..files import atomic_write
from ..jsonio import jsonable
from ..model import load_hand
from ..synthesis import SEARCHES, Settings, make_sweep, parse_vary, synthesize
from ..synthesis.cluster import check_address
from ..synthesis.figures import write_heat_maps
from ..synthesis.store import check_folder
from ..synthesis.summary import sweep_summary
from ..synthesis.sweep import Varied
from ..workspace import PAPER_Z
from .budget import check_memory
from .options import (
    add_model_arguments,
    add_slice_arguments,
    add_statics_arguments,
    check_parameter_number,
    check_ratio,
    design_overrides_from_args,
    integer,
    load_from_args,
    parse_settings,
    print_json,
    shared_keys,
    slice_options_from_args,
    statics_options,
)

SUMMARY_NAME = "summary.json"
MAX_WORKERS_PER_CPU = 4  # more processes than that only share the same cores
# A worker process with the toolkit, numba's loops and Pinocchio loaded, at work on a geometry
# (a peak resident size of 330 MB measured on the paper's hand, orientation slice at 41 with
# the spring search; rounded up for larger grids and hands).
WORKER_BYTES = 500 * 1024**2


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "synthesize",
        help="sweep hand geometries (xacro parameters) on Dask: workspace and best springs",
        description="Every combination of the varied xacro parameters: its kinematic workspace, "
        "its feasible share with the model's springs and, with --search springs, the best "
        "springs and ratio. Results go to DIR/synthesis.zarr as geometries finish.",
        epilog="example: parallelgrasp synthesize --vary palm_diameter=1.6:3.2:5 --out out/sweep "
        "(docs/synthesize.md)",
    )
    parser.add_argument(
        "--vary",
        metavar="NAME=LO:HI:N",
        action="append",
        default=[],
        help="a xacro parameter and N values from LO to HI, ends included; repeatable",
    )
    add_slice_arguments(parser, flag=True)
    add_model_arguments(parser)
    add_statics_arguments(parser)
    search = parser.add_argument_group("spring search (--search springs, as explore)")
    search.add_argument("--search", choices=SEARCHES, default="none")
    search.add_argument(
        "--steps", metavar="K2=13,K3=13,delta2=7,delta3=7,r=30", help="values per parameter"
    )
    search.add_argument("--ranges", metavar="K2=0:3,...", help="LO:HI per parameter")
    search.add_argument("--sample", choices=SAMPLES, help="the search's sample (default whole)")
    search.add_argument("--sample-stride", type=integer(1, 10**6), metavar="S",
                        help=f"the sample's stride (default {DEFAULT_STRIDE})")  # fmt: skip
    cluster = parser.add_argument_group("where the work runs")
    cluster.add_argument(
        "--scheduler", metavar="ADDRESS", help="an existing Dask cluster, tcp://host:8786"
    )
    cluster.add_argument(
        "--workers",
        type=integer(0, MAX_WORKERS_PER_CPU * worker_count(), f"{MAX_WORKERS_PER_CPU} a CPU"),
        metavar="N",
        help="LocalCluster worker processes, one thread each (default: one per CPU; never "
        "more than there are geometries); 0: in this process, without Dask",
    )
    parser.add_argument("--out", metavar="DIR", required=True, help="output folder")
    parser.add_argument("--resume", action="store_true", help="continue the sweep in DIR")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(run=run)


def settings_from_args(args: argparse.Namespace, sweep) -> Settings:
    """The evaluation settings of the flags (the search grid checked on the model)."""
    options = slice_options_from_args(args)
    name, resolution = options.pop("name"), options.pop("resolution")
    design = {k: float(v) for k, v in design_overrides_from_args(args).items() if v is not None}
    steps = ranges = None
    first = next((i for i in sweep.indices() if sweep.invalid_reason(i) is None), None)
    # the model's defaults (its declared load, contact and torque limit) from a valid geometry
    hand = None if first is None else load_hand(sweep.model, sweep.parameters_at(first))
    check_ratio(hand, args)
    if args.search == "springs" and (args.steps or args.ranges) and hand is not None:
        space = design_space(hand)
        steps = tuple(parse_steps(args.steps, space).items()) if args.steps else None
        ranges = (
            tuple((k, tuple(v)) for k, v in parse_ranges(args.ranges, space).items())
            if args.ranges
            else None
        )
    return Settings(
        slice_name=name,
        resolution=resolution,
        slice_options=tuple(sorted(options.items())),
        design=tuple(sorted(design.items())),
        load=tuple(float(v) for v in load_from_args(args, hand).wrench),
        load_point=args.load_point,
        method=args.method,
        joint_limits=args.joint_limits == "model",
        search=args.search,
        steps=steps,
        ranges=ranges,
        sample=args.sample or "whole",
        stride=DEFAULT_STRIDE if args.sample_stride is None else args.sample_stride,
        **_statics_words(args, hand),
    )


def _statics_words(args: argparse.Namespace, hand) -> dict[str, object]:
    """The statics options as the settings store them: the contact model by name and numbers."""
    options = statics_options(args, hand)
    contact = options.pop("contact")
    gamma = float(contact.torsional_friction)
    return {**options, "contact": contact.name, "torsional_friction": gamma}


def view_command(args: argparse.Namespace, best: dict) -> str:
    """The ``parallelgrasp view`` command line of the best geometry."""
    words = ["parallelgrasp", "view", args.slice]
    if args.model:
        words += ["--model", args.model]
    for name, value in best["parameters"].items():
        words += ["--set", f"{name}={value}"]
    if args.resolution is not None:
        words += ["--resolution", str(args.resolution)]
    options = slice_options_from_args(args)
    if options.get("box") is not None:
        words += ["--box", *(f"{v:g}" for v in options["box"])]
    for flag, key in (("--pitch-range", "pitch_range"), ("--roll-range", "roll_range")):
        if key in options and tuple(options[key]) != (-0.5 * math.pi, 0.5 * math.pi):
            words += [flag, *(f"{v:.17g}" for v in options[key])]
    if options.get("z", PAPER_Z) != PAPER_Z:
        words += ["--z", f"{options['z']:.17g}"]
    design = best.get("best_design") or {
        k: v for k, v in design_overrides_from_args(args).items() if v is not None
    }
    for name, value in design.items():
        words += ["--ratio" if name == "r" else f"--{name}", f"{value:.6g}"]
    if args.mu is not None and "mu" not in design:
        words += ["--mu", f"{args.mu:g}"]
    if args.load is not None:
        words += ["--load", *(f"{v:g}" for v in args.load)]
    for flag, value, default in (
        ("--load-point", args.load_point, "object"),
        ("--method", args.method, "auto"),
        ("--joint-limits", args.joint_limits, "model"),
        ("--actuation", args.actuation, "cable"),
        ("--contact", args.contact, "point"),
    ):
        if value is not None and value != default:
            words += [flag, value]
    for flag, value in (
        ("--torsional-friction", args.torsional_friction),
        ("--torque-limit", args.torque_limit),
    ):
        if value is not None:
            words += [flag, f"{value:g}"]
    return shlex.join(words)


def _description(settings: Settings) -> dict[str, object]:
    """The sweep's statics settings, with the shared keys' names.

    The solver is picked per geometry (square where eq. 6 applies, else conic): ``"auto"``.
    """
    described = settings.describe()
    # a sweep solves with the default objective (the only one where a problem is square)
    return {
        **described, "contact_model": described["contact"], "solver": "auto",
        "objective": "min-torque",
    }  # fmt: skip


def _write_summary(summary: dict, folder: Path) -> Path:
    text = json.dumps(jsonable(summary), indent=2, allow_nan=False).encode()
    try:
        return atomic_write(folder / SUMMARY_NAME, lambda stream: stream.write(text))
    except OSError as e:
        raise InvalidInput("--out", f"cannot write {folder / SUMMARY_NAME}: {e.strerror}") from e


def check_args(args: argparse.Namespace) -> list[Varied]:
    """The cheap checks, before the model is read: the folder, the flags, the grid's size.

    Returns:
        The varied parameters.
    """
    check_folder(Path(args.out), args.resume, (SUMMARY_NAME,))
    if args.search != "springs":
        for flag, value in (
            ("--steps", args.steps),
            ("--ranges", args.ranges),
            ("--sample", args.sample),
            ("--sample-stride", args.sample_stride),
        ):
            if value is not None:
                raise InvalidInput(flag, "applies with --search springs only")  # fmt: skip
    if args.scheduler is not None:
        check_address(args.scheduler)
    varied = [parse_vary(v) for v in args.vary]
    for v in varied:
        try:
            check_parameter_number(v.name, max(abs(v.values[0]), abs(v.values[-1])))
        except InvalidParameter as e:
            raise InvalidInput("--vary", str(e)) from e
    if args.workers:
        check_memory(
            "--workers", f"{args.workers} worker processes", args.workers * WORKER_BYTES,
            "use fewer --workers",
        )  # fmt: skip
    return varied


def run(args: argparse.Namespace) -> int:
    """Sweep, store, draw and print."""
    varied = check_args(args)
    sweep = make_sweep(args.model, parse_settings(args.settings), varied)
    settings = settings_from_args(args, sweep)
    folder = Path(args.out)
    result = synthesize(
        sweep,
        settings,
        folder,
        resume=args.resume,
        scheduler=args.scheduler,
        workers=args.workers,
        progress=not args.json and sys.stderr.isatty(),
        announce=not args.json,
    )
    dataset = result.store.dataset()
    summary = sweep_summary(result, dataset)
    figures = write_heat_maps(
        dataset, sweep.names, settings.search == "springs", settings.slice_name, folder
    )
    summary["figures"] = [str(p) for p in figures]
    best = summary["best_geometry"]
    summary["view_command"] = None if best is None else view_command(args, best)
    summary.update(shared_keys(_description(settings)))
    _write_summary(summary, folder)
    if args.json:
        print_json(summary)
        return 0
    _print_text(summary, result)
    return 0


def _print_text(summary: dict, result) -> None:
    sweep = result.sweep
    grid = " x ".join(f"{v.name} ({len(v.values)})" for v in sweep.varied)
    print(
        f"{summary['geometries']} geometries ({grid}), {summary['settings']['slice']} slice; "
        f"{summary['computed']} computed in {summary['seconds']:.1f} s "
        f"({summary['work_seconds']:.1f} s of work, {summary['geometries_per_second']:.3g} /s)"
        + (f" on {summary['workers']} workers" if summary["workers"] else "")
    )
    if summary["invalid"]:
        first = summary["invalid"][0]
        print(f"{len(summary['invalid'])} invalid geometries, e.g. {first['reason']}")
    best = summary["best_geometry"]
    if best is not None:
        values = ", ".join(f"{k}={v:.4g}" for k, v in best["values"].items())
        text = f"best: {values}: kinematic {best['kinematic_count']}, feasible "
        text += f"{best['feasible_percent']:.2f} % with the model's springs"
        if "best_percent" in best:
            design = ", ".join(f"{k}={v:.4g}" for k, v in best["best_design"].items())
            text += f", {best['best_percent']:.2f} % with {design}"
        print(text)
        print(f"view it: {summary['view_command']}")
    print(f"wrote {summary['store']}, {', '.join(summary['figures'])}, {SUMMARY_NAME}")
