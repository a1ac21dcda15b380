"""Validate the screw Jacobian of a hand against Pinocchio, on random grasps.

    python scripts/validate_screws.py [COUNT] [--set name=value ...]

For COUNT random poses in the kinematic workspace, compares the columns built from
Pinocchio's frame Jacobians with the closed form of eq. (12), and checks reciprocity
(J_k^T f_kj = e_j) and the loop constraints.
"""

import sys

import numpy as np

from parallelgrasp import inverse_kinematics, load_hand, loop_residual, rotation_matrices
from parallelgrasp.commands.options import parse_settings
from parallelgrasp.kinematics import fingertip_jacobians
from parallelgrasp.screws import screw_jacobian


def main(argv: list[str]) -> None:
    count = int(argv[0]) if argv and not argv[0].startswith("--") else 1000
    settings = [argv[i + 1] for i, a in enumerate(argv) if a == "--set"]
    hand = load_hand(params=parse_settings(settings))
    rng = np.random.default_rng(0)
    poses = rng.uniform([-0.3, -0.3, 0.4, -1, -1, -1], [0.3, 0.3, 1.5, 1, 1, 1], (6 * count, 6))
    rotations = rotation_matrices(poses[:, 3], poses[:, 4], poses[:, 5])
    ik = inverse_kinematics(hand, poses[:, :3], rotations)
    angles = ik.joint_angles[ik.reachable][:count]
    from_pinocchio, _ = screw_jacobian(hand, angles, "pinocchio")
    closed_form, _ = screw_jacobian(hand, angles, "closed_form")
    jacobians, _ = fingertip_jacobians(hand, angles)
    n, s = hand.finger_count, hand.joints_per_finger
    forces = from_pinocchio[:, :3, :].reshape(len(angles), 3, n, s).transpose(0, 2, 1, 3)
    reciprocity = np.einsum("nkij,nkil->nkjl", jacobians, forces) - np.eye(s)
    print(f"{hand.finger_count}-finger hand, {len(angles)} grasps")
    print(f"max |Pinocchio - closed form|   = {np.abs(from_pinocchio - closed_form).max():.2e}")
    print(f"max |J_k^T f_kj - e_j|          = {np.abs(reciprocity).max():.2e}")
    print(f"max |loop residual H(theta)|    = {np.abs(loop_residual(hand, angles)).max():.2e}")


if __name__ == "__main__":
    main(sys.argv[1:])
