"""Settling speed: one settle continued from a neighbour, and a 100-step motor sweep.

    PYTHONPATH=src python benchmarks/settle_speed.py [--repeat 5]

On the paper's hand with every actuator held (the forward problem's answer), a settle from the
home grasp and one continued from its neighbour's answer, beside Pinocchio's forward solve of
the same coordinates (the baseline, in the same process); then the one-motor hand
(``cable_motors=1``, bases held, the cable at constant tension) swept over 100 tensions. The
targets: a continued settle under 5 ms, the sweep under 2 s.
"""

from __future__ import annotations

import argparse

import numpy as np
from timing import best_time

from parallelgrasp import load_hand
from parallelgrasp.kinematics import inverse_kinematics, poses_to_transforms
from parallelgrasp.manipulation import Conditions, forward
from parallelgrasp.manipulation.motors import sweep_motors
from parallelgrasp.manipulation.settle import settle
from parallelgrasp.statics import Load, hand_actuation, hand_design
from parallelgrasp.stiffness import ForceSource, PositionHeld
from parallelgrasp.workspace import home_pose

GRAVITY = Load(np.array([0.0, 0, -1, 0, 0, 0]), "object")


def main() -> None:
    """Time and print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    hand = load_hand()
    design = hand_design(hand)
    actuation = hand_actuation(hand, "cable", design.ratio)
    position, rotation = poses_to_transforms(np.array([home_pose(hand)]))
    start = (position[0], rotation[0])
    target = np.array([[0.05, 0.02, 1.1, 0.1, 0.1, -0.05]])
    ik = inverse_kinematics(hand, *poses_to_transforms(target))
    inputs = actuation.coupling.T @ ik.joint_angles[0]
    held = [PositionHeld()] * 6
    cold, first = best_time(
        lambda: settle(hand, inputs, held, start, design, GRAVITY, actuation), args.repeat
    )
    warm, _ = best_time(
        lambda: settle(hand, inputs + 1e-3, held, first, design, GRAVITY, actuation), args.repeat
    )
    conditions = Conditions(load=GRAVITY).for_hand(hand)
    baseline, _ = best_time(lambda: forward(hand, inputs, None, conditions), args.repeat)
    print(f"paper's hand, every actuator held (the forward problem), best of {args.repeat}:")
    print(f"  settle from the home grasp     {1e3 * cold:7.2f} ms")
    print(f"  settle from a neighbour        {1e3 * warm:7.2f} ms  (target: under 5 ms)")
    print(f"  forward (Pinocchio), baseline  {1e3 * baseline:7.2f} ms")
    one = load_hand(params={"cable_motors": "1"})
    design1 = hand_design(one)
    actuation1 = hand_actuation(one, "cable", design1.ratio)
    models = [PositionHeld()] * 3 + [ForceSource()]
    tensions = {"cable_motor": np.linspace(1.0, 2.5, 100)}
    seconds, result = best_time(
        lambda: sweep_motors(
            one, [0, 2.0944, -2.0944, 3.0], models, tensions, start, design1, GRAVITY, actuation1
        ),  # fmt: skip
        max(1, args.repeat // 2),
    )
    print(
        f"one-motor hand, 100 cable tensions 1..2.5: {seconds:.2f} s (target: under 2 s), "
        f"{int(result.settled.sum())} settled, {int(result.stable.sum())} stable"
    )


if __name__ == "__main__":
    main()
