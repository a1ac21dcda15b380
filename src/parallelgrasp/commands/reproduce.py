"""``parallelgrasp reproduce``: regenerate Section III (the job behind ``make run``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..report import check_output_folder, collapse_rows, number_text, reproduce
from .options import add_model_arguments, hand_from_args, print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-parser."""
    parser = sub.add_parser(
        "reproduce", help="regenerate Section III: report, results, figures",
        epilog="example: parallelgrasp reproduce --out out (docs/reproduction.md)",
    )
    add_model_arguments(parser)
    parser.add_argument("--out", default="out", metavar="DIR", help="output folder (default: out)")
    parser.add_argument("--quick", action="store_true", help="coarse grids, for tests")
    parser.add_argument(
        "--json", action="store_true", help="print one JSON object (the comparison rows, files)"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run and say where the report is."""
    check_output_folder(args.out)  # before the model and the work
    hand = hand_from_args(args)
    results = reproduce(hand, args.out, quick=args.quick)
    files = {
        "report": str(Path(args.out) / "report.md"),
        "results": str(Path(args.out) / "results.json"),
    }
    if args.json:
        print_json({"comparison": collapse_rows(results["comparison"]), **files})
        return 0
    for row in collapse_rows(results["comparison"]):
        paper = "" if row["paper"] is None else f"paper {row['paper']:.2f}, "
        diff = "" if row["difference"] is None else f" ({row['difference']:+.2f})"
        print(
            f"{row['quantity']}: {paper}ours {number_text(row['ours'], '.2f')}{diff}  "
            f"[{row['kinematic_workspace']}; {row['load']}]"
        )
    print(f"report: {Path(args.out) / 'report.md'}  results: {Path(args.out) / 'results.json'}")
    return 0
