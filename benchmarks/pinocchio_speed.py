"""Speed of the Pinocchio path over orientation slices: the paper's hand, TriFinger, Allegro.

    python benchmarks/pinocchio_speed.py [--resolution N] [--repeat N]

For the paper's hand the closed form and the Pinocchio path without warm start run beside the
default Pinocchio path (IK warm-started from a grid neighbour); the real hands have only the
Pinocchio path, shown with and without warm start. Prints wall and CPU seconds and poses per
second (by CPU time, which other processes on the machine disturb less), best of N runs after
a warming map of a 3 x 3 slice, and the paper hand's Pinocchio time over its closed form's
(CPU and wall) beside the same ratio before the warm starts and compiled chains.
"""

import argparse

from timing import best_times

from parallelgrasp import load_hand, make_slice, map_workspace
from parallelgrasp.workspace import reachable_grasps

# Before the warm starts and the compiled chains, the paper hand's orientation slice ran at
# about 9,000 poses/s on the Pinocchio path against 110,000 in closed form. The machine's
# load changes both rates, so the closed form run beside it is the yardstick.
REFERENCE_RATIO = 110_000 / 9_000


def cold_map(hand, workspace_slice):
    """The Pinocchio path with every pose's IK started cold (no grid neighbour)."""
    _, grasps = reachable_grasps(hand, workspace_slice.poses, "pinocchio")
    return map_workspace(hand, workspace_slice, method="pinocchio", grasps=grasps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=181)
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    print(f"{'hand':10s} {'path':24s} {'poses':>7s} {'reachable':>9s} {'wall s':>7s} "
          f"{'cpu s':>7s} {'poses/s':>9s} {'feasible %':>10s}")  # fmt: skip
    for name in (None, "trifinger", "allegro"):
        hand = load_hand(name)
        workspace_slice = make_slice(hand, "orientation", args.resolution)
        map_workspace(hand, make_slice(hand, "orientation", 3), method="pinocchio")  # tables
        s = workspace_slice
        runs = [
            ("pinocchio, cold", lambda h=hand, s=s: cold_map(h, s)),
            ("pinocchio, warm start", lambda h=hand, s=s: map_workspace(h, s, method="pinocchio")),
        ]
        if name is None:
            runs.insert(0, ("closed form", lambda h=hand, s=s: map_workspace(h, s)))
        times = {}
        for label, function in runs:
            wall, cpu, result = best_times(function, args.repeat)
            count = workspace_slice.sample_count
            times[label] = wall, cpu
            print(
                f"{name or 'paper':10s} {label:24s} {count:7d} {result.kinematic_count:9d} "
                f"{wall:7.2f} {cpu:7.2f} {count / cpu:9.0f} {result.feasible_percent:10.2f}"
            )
        if name is None:
            (wall, cpu), (closed_wall, closed_cpu) = (
                times["pinocchio, warm start"],
                times["closed form"],
            )
            ratio = cpu / closed_cpu
            print(
                f"{'':10s} the Pinocchio path takes {ratio:.1f}x the closed form's CPU time, "
                f"{wall / closed_wall:.1f}x its wall time (before: 110,000 / 9,000 = "
                f"{REFERENCE_RATIO:.1f}x: {REFERENCE_RATIO / ratio:.1f}x faster by CPU time "
                "against the same yardstick)"
            )


if __name__ == "__main__":
    main()
