"""Speed of the default workspace maps, closed-form path beside the Pinocchio path.

    python benchmarks/workspace_speed.py [--repeat N]

For each slice and path prints the first call's wall time, then the best wall and CPU time of
N further runs in this process with the poses per second by CPU time, and for the orientation
slice the Pinocchio path's time over the closed form's beside the yardstick from before the
warm starts and compiled chains (``pinocchio_speed.REFERENCE_RATIO``).

The first call runs in a fresh process, so that it pays what a user's first map pays: the
numba kernels loaded from their cache, and on the Pinocchio path the ``scipy.spatial``
import, the finger chains and the IK's seed table (importing ``parallelgrasp`` and loading
the hand are not counted). The best-of-N runs are warmed first by a map of a 3 x 3 slice on
each path, so they time the maps alone.
"""

import argparse
import subprocess
import sys

from pinocchio_speed import REFERENCE_RATIO
from timing import best_times

from parallelgrasp import load_hand, make_slice, map_workspace

FIRST_CALL = """
import sys, time
from parallelgrasp import load_hand, make_slice, map_workspace
hand = load_hand()
workspace_slice = make_slice(hand, sys.argv[1])
start = time.perf_counter()
map_workspace(hand, workspace_slice, method=sys.argv[2])
print(time.perf_counter() - start)
"""


def first_call(name: str, method: str) -> float:
    """Wall seconds of the first map of slice ``name`` by ``method`` in a fresh process."""
    command = [sys.executable, "-c", FIRST_CALL, name, method]
    return float(subprocess.run(command, capture_output=True, text=True, check=True).stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    hand = load_hand()
    for method in ("closed_form", "pinocchio"):
        map_workspace(hand, make_slice(hand, "orientation", 3), method=method)
    print(f"{'slice':12s} {'path':12s} {'poses':>8s} {'reachable':>9s} {'first s':>8s} "
          f"{'wall s':>7s} {'cpu s':>7s} {'poses/s':>9s} {'feasible %':>10s}")  # fmt: skip
    runs = (("orientation", ("closed_form", "pinocchio")), ("position", ("closed_form",)))
    for name, paths in runs:
        workspace_slice = make_slice(hand, name)
        times = {}
        for method in paths:
            first = first_call(name, method)
            wall, cpu, result = best_times(
                lambda m=method, s=workspace_slice: map_workspace(hand, s, method=m), args.repeat
            )
            times[method] = wall, cpu
            print(f"{name:12s} {method:12s} {workspace_slice.sample_count:8d} "
                  f"{result.kinematic_count:9d} {first:8.2f} {wall:7.3f} {cpu:7.3f} "
                  f"{workspace_slice.sample_count / cpu:9.0f} "
                  f"{result.feasible_percent:10.2f}")  # fmt: skip
        if "pinocchio" in times:
            (wall, cpu), (closed_wall, closed_cpu) = times["pinocchio"], times["closed_form"]
            print(f"{'':12s} the Pinocchio path takes {wall / closed_wall:.2f}x the closed form's "
                  f"wall time, {cpu / closed_cpu:.2f}x its CPU time (before the warm starts and "
                  f"compiled chains: {REFERENCE_RATIO:.1f}x; 3x faster: "
                  f"{REFERENCE_RATIO / 3:.2f}x)")  # fmt: skip


if __name__ == "__main__":
    main()
