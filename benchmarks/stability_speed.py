"""What stability costs beside the map it is asked of (the 181 x 181 orientation slice).

    PYTHONPATH=src python benchmarks/stability_speed.py [--resolution 181] [--repeat 3]

Times, in one process, the whole map (IK, screws, the square statics) without stability, then
with every actuator a force source, then with the base motors position-held (cables at
constant tension), and prints each beside the plain map and their ratio (the target: at most
3x). Best of ``--repeat`` runs after a warming map of a small slice.
"""

from __future__ import annotations

import argparse

from timing import best_times

from parallelgrasp import load_hand, make_slice, map_workspace

MODELS = {
    "no stability": None,
    "force sources": "force",
    "bases held": "position,force,position,force,position,force",
}


def main() -> None:
    """Time and print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=181)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    hand = load_hand()
    map_workspace(hand, make_slice(hand, "orientation", 5), actuator_model="force")  # warm up
    workspace_slice = make_slice(hand, "orientation", args.resolution)
    print(f"orientation slice {args.resolution}^2 ({workspace_slice.sample_count:,} poses)")
    baseline = None
    for label, model in MODELS.items():
        wall, cpu, result = best_times(
            lambda m=model: map_workspace(hand, workspace_slice, actuator_model=m), args.repeat
        )
        baseline = baseline or (wall, cpu)
        line = f"  {label:14s} {wall:6.3f} s wall ({wall / baseline[0]:4.2f}x), "
        line += f"{cpu:6.3f} s CPU ({cpu / baseline[1]:4.2f}x); {result.feasible_count} feasible"
        if model is not None:
            line += f", {result.stable_count} of them stable"
        print(line)


if __name__ == "__main__":
    main()
