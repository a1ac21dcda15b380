"""Speed of the default workspace maps, closed-form path beside the Pinocchio path.

    python benchmarks/workspace_speed.py [--repeat N]

Prints seconds and configurations per second for each slice and path, best of N runs.
"""

import argparse

from timing import best_time

from parallelgrasp import load_hand, make_slice, map_workspace


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    hand = load_hand()
    print(f"{'slice':12s} {'path':12s} {'poses':>8s} {'reachable':>9s} {'seconds':>8s} "
          f"{'poses/s':>10s} {'feasible %':>10s}")
    runs = (("orientation", ("closed_form", "pinocchio")), ("position", ("closed_form",)))
    for name, paths in runs:
        workspace_slice = make_slice(hand, name)
        for method in paths:
            repeat = args.repeat if method == "closed_form" else 1
            seconds, result = best_time(
                lambda m=method, s=workspace_slice: map_workspace(hand, s, method=m), repeat
            )
            print(f"{name:12s} {method:12s} {workspace_slice.sample_count:8d} "
                  f"{result.kinematic_count:9d} {seconds:8.3f} "
                  f"{workspace_slice.sample_count / seconds:10.0f} {result.feasible_percent:10.2f}")


if __name__ == "__main__":
    main()
