"""Shared checks of manipulation paths: what every returned path must satisfy."""

from __future__ import annotations

import numpy as np

from parallelgrasp.manipulation import play_actuators, pose_distance


def check_path(hand, path, tolerance=1e-12):
    """Every step feasible and within the stated bound, and the motors replay the poses.

    Returns:
        ``(K - 1,)`` the step lengths, recomputed from the poses.
    """
    assert path.reached and path.feasible.all()
    lengths = pose_distance(hand, path.poses[:-1], path.poses[1:])
    # the stated bound holds for every step; 1e-12 covers the rounding of the interpolation
    assert lengths.max() <= path.step_bound + tolerance
    np.testing.assert_allclose(lengths, path.step_lengths, atol=1e-12)
    played = play_actuators(hand, path.actuator_positions, near=path.poses[0],
                            conditions=path.conditions)  # fmt: skip
    # 1e-8: the required bound for poses replayed from the path's actuator coordinates
    assert np.abs(played.positions - path.positions).max() < 1e-8
    assert np.abs(played.rotations - path.rotations).max() < 1e-8
    assert played.reached and played.first_failure is None
    return lengths
