"""Speed of the statics solvers on the 181 x 181 orientation slice: square beside conic.

    python benchmarks/statics_speed.py [--repeat N] [--resolution R] [--threads T]

The grasps (IK, Jacobians, screws) are computed once; each line times one solve of every
reachable grasp, best of N, after a warm-up that loads the compiled code. Beside the wall time
it prints the process CPU time (all threads) and the load average: on a machine shared with
other work the wall time grows, the CPU time much less. ``--threads 1`` runs the compiled loops
on one thread: the time when another job holds the other core.
"""

import argparse
import os
import time

import numba

from parallelgrasp import load_hand, make_slice
from parallelgrasp.statics import SoftContact
from parallelgrasp.workspace import reachable_grasps

CASES = (
    ("square path, point contact, cables (eq. 6)", {"solver": "square"}),
    ("general path, point contact, cables (d = 0)", {"solver": "conic"}),
    ("conic, soft contact gamma 0.05, cables", {"contact": SoftContact(0.05)}),
    ("conic, point contact, full actuation", {"actuation": "full"}),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--resolution", type=int, default=181)
    parser.add_argument("--threads", type=int, default=numba.config.NUMBA_NUM_THREADS)
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    hand = load_hand()
    _, grasps = reachable_grasps(hand, make_slice(hand, "orientation", args.resolution).poses)

    def solve(options, count=None):  # the first count grasps, or all
        chosen = grasps if count is None else grasps.rows(slice(0, count))
        return chosen.statics(hand, **options)

    print(f"{len(grasps.indices)} reachable grasps of the {args.resolution}^2 orientation slice")
    print(f"{os.cpu_count()} CPUs, {args.threads} threads, "
          f"load average {os.getloadavg()[0]:.2f} at start")  # fmt: skip
    print(f"{'solver':48s} {'seconds':>8s} {'cpu s':>7s} {'grasps/s':>10s} {'feasible %':>10s}")
    baseline = None
    for label, options in CASES:
        solve(options, 50)  # warm-up: compiled code
        times, cpu = [], []
        for _ in range(args.repeat):
            start, start_cpu = time.perf_counter(), time.process_time()
            result = solve(options)
            times.append(time.perf_counter() - start)
            cpu.append(time.process_time() - start_cpu)
        best = min(times)
        baseline = baseline or best
        share = 100 * result.feasible.sum() / len(grasps.indices)
        print(
            f"{label:48s} {best:8.2f} {min(cpu):7.2f} {len(grasps.indices) / best:10.0f} "
            f"{share:10.2f}"
            f"   x{best / baseline:.1f} the square path"
        )


if __name__ == "__main__":
    main()
