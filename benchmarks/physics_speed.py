"""What the frictional-contact engine costs beside the statics it checks (the paper's hand).

    PYTHONPATH=src python benchmarks/physics_speed.py [--repeat 5]

Times, in one process, the baseline (the IK and the square statics of the home grasp), then a
first-step check (the contacts built, one NCP step: the target is under 20 ms), then a 0.1 s
hold at dt = 1 ms (100 steps: the target is under 2 s), each beside the baseline. Best of
``--repeat`` runs after a warming run.
"""

from __future__ import annotations

import argparse

import numpy as np
from timing import best_times

from parallelgrasp import inverse_kinematics, load_hand, solve_statics
from parallelgrasp.kinematics import resolve_method
from parallelgrasp.physics import simulate_hold
from parallelgrasp.statics import hand_design
from parallelgrasp.workspace import grasp_jacobians

POSITION, ROTATION = np.array([[0.0, 0.0, 1.15]]), np.eye(3)[None]
TARGETS = {"first step": 0.020, "0.1 s hold": 2.0}


def main() -> None:
    """Time and print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    hand = load_hand()
    design = hand_design(hand)
    method = resolve_method(hand, "auto")

    def statics():
        ik = inverse_kinematics(hand, POSITION, ROTATION)
        jacobians, screws = grasp_jacobians(hand, ik.joint_angles, method)
        return ik, solve_statics(hand, ik.joint_angles, screws, POSITION, ik.contact_points,
                                 design, jacobians=jacobians)  # fmt: skip

    ik, result = statics()
    runs = {
        "first step": lambda: simulate_hold(hand, result, design, ik.joint_angles[0],
                                            ROTATION[0], 1e-3, 1e-3),
        "0.1 s hold": lambda: simulate_hold(hand, result, design, ik.joint_angles[0],
                                            ROTATION[0], 0.1, 1e-3),
    }  # fmt: skip
    for run in runs.values():
        run()  # warm up
    base_wall, base_cpu, _ = best_times(statics, args.repeat)
    print(f"baseline (IK + statics of the home grasp) {1e3 * base_wall:8.2f} ms wall")
    for label, run in runs.items():
        wall, cpu, hold = best_times(run, args.repeat)
        print(
            f"  {label:11s} {1e3 * wall:8.2f} ms wall ({wall / base_wall:6.1f}x baseline), "
            f"{1e3 * cpu:8.2f} ms CPU; target < {1e3 * TARGETS[label]:g} ms: "
            f"{'met' if wall < TARGETS[label] else 'NOT met'}; {hold.steps} steps, "
            f"sticks {hold.sticks}, first-step forces vs statics {hold.first_step_difference():.1e}"
        )


if __name__ == "__main__":
    main()
