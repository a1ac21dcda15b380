"""Speed of the robust orientation map (181 x 181, a force box, 8 vertices) beside the nominal.

    python benchmarks/robust_speed.py [--repeat N]

Both maps run in this process, best of N, IK and screws included in each; the target is a
robust map within 5 times the nominal map's time. Also the disturbance margins of the map
(the square problem's closed form, over the feasible grasps) and, per grasp, the conic margins
of a problem that is not square (full actuation with a torque limit: rays and barrier solves).
"""

import argparse

import numpy as np
from timing import best_time

from parallelgrasp import load_hand, make_slice, map_workspace
from parallelgrasp.statics import LoadBox, disturbance_margin

BOX = LoadBox(np.array([0.2, 0.2, 0.2, 0.0, 0.0, 0.0]))
TARGET = 5.0
FULL = {"actuation": "full", "torque_limit": 2.0}
CONIC_GRASPS = 20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    hand = load_hand()
    workspace_slice = make_slice(hand, "orientation", 181)
    map_workspace(hand, make_slice(hand, "orientation", 11), load_box=BOX)  # compile, warm up
    nominal_s, nominal = best_time(lambda: map_workspace(hand, workspace_slice), args.repeat)
    robust_s, robust = best_time(
        lambda: map_workspace(hand, workspace_slice, load_box=BOX), args.repeat
    )
    margin_s, _ = best_time(lambda: disturbance_margin(nominal.statics), args.repeat)
    print(f"{'map':34s} {'seconds':>8s} {'feasible %':>10s} {'x nominal':>9s}")
    print(f"{'nominal (baseline)':34s} {nominal_s:8.3f} {nominal.feasible_percent:10.2f} {1:9.2f}")
    print(
        f"{BOX.describe()[:34]:34s} {robust_s:8.3f} {robust.feasible_percent:10.2f} "
        f"{robust_s / nominal_s:9.2f}"
    )
    print(
        f"{'+ force and moment margins':34s} {margin_s:8.3f} {'':10s} {margin_s / nominal_s:9.2f}"
    )
    full_s, full = best_time(
        lambda: map_workspace(hand, make_slice(hand, "orientation", 21), **FULL), 1
    )
    rows = np.flatnonzero(full.statics.feasible)[:CONIC_GRASPS]
    conic_s, _ = best_time(lambda: disturbance_margin(full.statics.rows(rows)), 1)
    per_grasp = conic_s / max(len(rows), 1)
    print(
        f"{'conic margins, full actuation':34s} {per_grasp:8.3f} {'':10s} {'':>9s}"
        f"  (seconds a grasp, {len(rows)} grasps; map of 21 x 21: {full_s:.2f} s)"
    )
    verdict = "within" if robust_s <= TARGET * nominal_s else "OVER"
    print(f"robust / nominal = {robust_s / nominal_s:.2f}: {verdict} the target of {TARGET:g}x")


if __name__ == "__main__":
    main()
