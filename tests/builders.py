"""Shared test problem builders: hands and random poses inside the kinematic workspace."""

from __future__ import annotations

import functools

import numpy as np

from parallelgrasp import inverse_kinematics, load_hand
from parallelgrasp.kinematics import rotation_matrices


@functools.cache
def paper_hand():
    """The bundled paper hand (eq. 14 design)."""
    return load_hand()


@functools.cache
def variant_hand(**params):
    """A xacro variant of the paper hand."""
    return load_hand(params=params)


def random_reachable_poses(hand, count, seed=0, spread=0.35):
    """``count`` random poses (p, R) near the home grasp that the closed-form IK reaches."""
    rng = np.random.default_rng(seed)
    positions, rotations = [], []
    while sum(len(p) for p in positions) < count:
        batch = 4 * count
        p = rng.uniform([-0.3, -0.3, 0.4], [0.3, 0.3, 1.5], (batch, 3))
        angles = rng.uniform(-spread * np.pi, spread * np.pi, (batch, 3))
        r = rotation_matrices(angles[:, 0], angles[:, 1], angles[:, 2])
        ok = inverse_kinematics(hand, p, r).reachable
        positions.append(p[ok])
        rotations.append(r[ok])
    return np.concatenate(positions)[:count], np.concatenate(rotations)[:count]
