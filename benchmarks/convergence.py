"""Convergence of the feasible percentage with the grid resolution (not a test: slow).

For the paper's hand and eq. (14), maps both workspace slices at a sequence of resolutions,
for both load readings and both kinematic-workspace definitions, and prints each feasible
percentage beside its difference to the finest grid. The defaults of
``workspace.DEFAULT_RESOLUTION`` should be within 0.3 points of the finest.

    PYTHONPATH=src python benchmarks/convergence.py [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from parallelgrasp import load_hand
from parallelgrasp.statics import PAPER_LOAD, Load
from parallelgrasp.workspace import (
    DEFAULT_RESOLUTION,
    WorkspaceSlice,
    make_slice,
    map_workspace,
    reachable_grasps,
)

RESOLUTIONS = {
    "orientation": (61, 91, 121, 181, 241, 361, 481),
    "position": (21, 31, 41, 61, 81, 101, 121),
}
QUICK = {"orientation": (61, 121, 181, 361), "position": (21, 41, 61, 81)}
CHUNK = 150_000  # poses mapped at once: bounds the memory of the screws (N, 6, 9)
TOLERANCE = 0.3  # [percentage points]


def counts(hand, poses: np.ndarray, joint_limits: bool) -> dict[str, tuple[int, int]]:
    """(kinematic, feasible) counts per load reading, chunk by chunk."""
    totals = {point: [0, 0] for point in ("object", "palm")}
    for start in range(0, len(poses), CHUNK):
        chunk = poses[start : start + CHUNK]
        grid = WorkspaceSlice("chunk", chunk, (len(chunk),))
        _, grasps = reachable_grasps(hand, chunk, "closed_form", joint_limits)
        for point in totals:
            load = Load(PAPER_LOAD.wrench, point)
            result = map_workspace(hand, grid, load=load, grasps=grasps, joint_limits=joint_limits)
            totals[point][0] += result.kinematic_count
            totals[point][1] += result.feasible_count
    return {point: tuple(value) for point, value in totals.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer, coarser grids")
    args = parser.parse_args()
    hand = load_hand()
    resolutions = QUICK if args.quick else RESOLUTIONS
    verdicts = []
    for name, sequence in resolutions.items():
        table = {}
        for resolution in sequence:
            started = time.perf_counter()
            poses = make_slice(hand, name, resolution).poses
            for joint_limits in (True, False):
                for point, (kinematic, feasible) in counts(hand, poses, joint_limits).items():
                    table[resolution, joint_limits, point] = 100.0 * feasible / kinematic
            print(f"  {name} {resolution}: {time.perf_counter() - started:.1f} s", flush=True)
        finest = sequence[-1]
        print(f"\n{name} slice: feasible / kinematic [%], difference to the {finest} grid")
        columns = [(jl, point) for jl in (True, False) for point in ("object", "palm")]
        header = "".join(
            f"{('limits' if jl else 'no limits') + ', ' + point:>26}" for jl, point in columns
        )
        print(f"{'resolution':>12}{header}")
        for resolution in sequence:
            cells = []
            for jl, point in columns:
                value = table[resolution, jl, point]
                cells.append(f"{value:>14.3f} ({value - table[finest, jl, point]:+7.3f})")
            mark = "  <- default" if resolution == DEFAULT_RESOLUTION[name] else ""
            print(f"{resolution:>12}" + "".join(f"{c:>26}" for c in cells) + mark)
        default = DEFAULT_RESOLUTION[name]
        if default in sequence and default != finest:
            gap = max(abs(table[default, jl, p] - table[finest, jl, p]) for jl, p in columns)
            verdicts.append(
                f"{name}: default {default} is within {gap:.3f} points of {finest} "
                f"({'ok' if gap <= TOLERANCE else 'NOT converged'} at {TOLERANCE})"
            )
        print()
    print("\n".join(verdicts))


if __name__ == "__main__":
    main()
