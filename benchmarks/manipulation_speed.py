"""Speed of the forward problem and of a path with its statics, beside a one-pose IK baseline.

    python benchmarks/manipulation_speed.py [--repeat N] [--steps K]

Lines: the closed-form IK + statics of one pose (baseline); one forward solve from the
neighbouring step of a K-step path (per solve, over the path; target < 1 ms); the K-step path
evaluated with its statics (straight plan: IK, Jacobians, statics of every step; target
< 1 s for 100 steps); the same path played back from its actuator coordinates (K forward
solves and the statics); the roadmap search round the blocked straight path of
docs/manipulation.md (50 steps), without and with its shortcutting, best of
min(N, 2). Best of N after a warm-up.
"""

import argparse
import os

import numpy as np
from timing import best_time

from parallelgrasp import load_hand
from parallelgrasp.manipulation import (
    ClosedLoop,
    Conditions,
    evaluate_path,
    plan_path,
    play_actuators,
    solve_loop,
)

START = [0.0, 0.0, 1.15, 0.0, 0.0, 0.0]
GOAL = [0.08, -0.04, 1.05, 0.15, 0.3, -0.2]
# two samples of the 15^3 position map whose straight path leaves the feasible workspace
BLOCKED = ([-0.6996, 0, 0.7144, 0, 0, 0], [0.3274, 0.1608, 0.2381, 0, 0, 0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--steps", type=int, default=100)
    args = parser.parse_args()
    hand = load_hand()
    conditions = Conditions().for_hand(hand)
    path = plan_path(hand, START, GOAL, steps=args.steps)  # warm-up too
    assert path.reached, path.blocked_by
    loop = ClosedLoop(hand, conditions.actuators(hand))
    configurations = [
        loop.configuration(path.joint_angles[k], path.positions[k], path.rotations[k])
        for k in range(path.count)
    ]

    def neighbour_solves():
        for k in range(1, path.count):
            solve_loop(loop, path.actuator_positions[k], configurations[k - 1])

    baseline, _ = best_time(lambda: evaluate_path(hand, path.poses[:1], conditions), args.repeat)
    solves = best_time(neighbour_solves, args.repeat)[0] / (path.count - 1)
    planned, _ = best_time(
        lambda: plan_path(hand, START, GOAL, conditions, steps=args.steps), args.repeat
    )
    played, _ = best_time(
        lambda: play_actuators(hand, path.actuator_positions, START, conditions), args.repeat
    )
    searches = {
        shortcut: best_time(
            lambda shortcut=shortcut: plan_path(
                hand, *BLOCKED, conditions, steps=50, shortcut_path=shortcut
            ),
            min(args.repeat, 2),
        )[0]
        for shortcut in (False, True)
    }
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"paper hand, {args.steps}-step straight path, best of {args.repeat} "
          f"(load average {load:.2f} on {os.cpu_count()} CPUs)")  # fmt: skip
    rows = [
        ("IK + statics of one pose (baseline)", baseline, None),
        ("forward solve from the neighbouring step", solves, 1e-3),
        (f"{args.steps}-step path with its statics (plan)", planned, 1.0),
        (f"{args.steps}-step motor playback (forward + statics)", played, None),
        ("roadmap round a blocked path (search)", searches[False], None),
        ("roadmap round a blocked path (search + shortcuts)", searches[True], None),
    ]
    print(f"{'':52s} {'ms':>9s} {'x baseline':>10s} {'target':>8s}")
    for label, seconds, target in rows:
        goal = "" if target is None else f"< {target * 1e3:g} ms"
        print(f"{label:52s} {seconds * 1e3:9.3f} {seconds / baseline:10.2f} {goal:>8s}")
    iterations = np.mean(
        [solve_loop(loop, path.actuator_positions[k], configurations[k - 1]).iterations
         for k in range(1, path.count)]
    )  # fmt: skip
    print(f"Newton steps per neighbouring solve: {iterations:.2f}")


if __name__ == "__main__":
    main()
