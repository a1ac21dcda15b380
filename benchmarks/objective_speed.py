"""Cost and effect of each objective on the 61 x 61 orientation slice, min-torque beside the rest.

    python benchmarks/objective_speed.py [--repeat N] [--resolution R] [--threads T]

The grasps (IK, Jacobians, screws) are computed once; each line times one solve of every
reachable grasp by the conic solver under one objective, best of N, after a warm-up that loads
the compiled code, in one process. Beside the time: the grasps held, and over them the
smallest and the median of the smallest friction margin (the margin ``indices`` reports), the
median largest |actuation torque| and the median sum of squared normal forces. Two problems
with freedom: the paper's hand with a motor a joint, and with soft fingers on its cables, each
under a torque limit (max-margin needs one).
"""

import argparse
import os
import time

import numba
import numpy as np

from parallelgrasp import load_hand, make_slice
from parallelgrasp.statics import MaxMargin, MinForce, MinTorque, SoftContact
from parallelgrasp.workspace import reachable_grasps

CASES = (
    ("full actuation, torque limit 2.5", {"actuation": "full", "torque_limit": 2.5}),
    ("soft gamma 0.05, cables, limit 3", {"contact": SoftContact(0.05), "torque_limit": 3.0}),
)
OBJECTIVES = (MinTorque(), MaxMargin(), MinForce())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--resolution", type=int, default=61)
    parser.add_argument("--threads", type=int, default=numba.config.NUMBA_NUM_THREADS)
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    hand = load_hand()
    _, grasps = reachable_grasps(hand, make_slice(hand, "orientation", args.resolution).poses)
    print(f"{len(grasps.indices)} reachable grasps of the {args.resolution}^2 orientation slice")
    print(f"{os.cpu_count()} CPUs, {args.threads} threads, "
          f"load average {os.getloadavg()[0]:.2f} at start")  # fmt: skip
    header = (f"{'case, objective':54s} {'seconds':>8s} {'held':>6s} {'min margin':>11s} "
              f"{'median':>8s} {'max|tau|':>9s} {'sum fn^2':>9s}")  # fmt: skip
    print(header)
    for label, options in CASES:
        baseline = None
        for chosen in OBJECTIVES:
            grasps.rows(slice(0, 50)).statics(hand, objective=chosen, **options)  # warm-up
            times = []
            for _ in range(args.repeat):
                start = time.perf_counter()
                result = grasps.statics(hand, objective=chosen, **options)
                times.append(time.perf_counter() - start)
            best = min(times)
            baseline = baseline or best
            held = result.feasible
            margin = result.friction_margin[held]
            squares = (result.normal_forces[held] ** 2).sum(axis=1)
            print(
                f"{label + ', ' + chosen.describe():54s} {best:8.2f} {held.sum():6d} "
                f"{margin.min():11.3g} {np.median(margin):8.3f} "
                f"{np.median(result.max_actuation_torque[held]):9.3f} {np.median(squares):9.3f}"
                f"   x{best / baseline:.1f} min-torque"
            )


if __name__ == "__main__":
    main()
