"""Shared test problem builders: hands and random poses inside the kinematic workspace."""

from __future__ import annotations

import functools
import math

import numpy as np

from parallelgrasp import inverse_kinematics, load_hand
from parallelgrasp.kinematics import rotation_matrices
from parallelgrasp.model import default_model_path


@functools.cache
def paper_hand():
    """The bundled paper hand (eq. 14 design)."""
    return load_hand()


@functools.cache
def variant_hand(**params):
    """A xacro variant of the paper hand."""
    return load_hand(params=params)


LINKAGE_MULTIPLIER = 0.8  # theta_k3 = 0.8 theta_k2 + c: a linkage between the two joints


@functools.cache
def linkage_hand(multiplier=LINKAGE_MULTIPLIER):
    """The paper's hand with each distal joint coupled to its proximal one by a URDF <mimic>.

    The offset is read from the uncoupled hand's grasp of the home pose, so the coupled
    fingers reach the home grasp exactly; the grasp then has three DoF (two coordinates a
    finger).
    """
    home = rotation_matrices(np.zeros(1), np.zeros(1), np.zeros(1))
    angles = inverse_kinematics(paper_hand(), np.array([[0.0, 0.0, 1.15]]), home).joint_angles[0]
    offset = float(angles[2] - multiplier * angles[1])
    return load_hand(params={"joint3_mimic": multiplier, "joint3_mimic_offset": offset})


def paper_sidecar(**changes):
    """The paper's hand described by a sidecar over its own xacro (which the sidecar ignores
    beyond its kinematics and <transmission> elements)."""
    fingers = [
        {
            "name": f"f{k}",
            "joints": [f"finger{k}_joint{j}" for j in (1, 2, 3)],
            "tip": f"finger{k}_tip",
            "ik_lower": [-math.pi, 0.0, 0.0],
            "ik_upper": [math.pi, math.pi, math.pi],
            "ik_seed": [2 * math.pi * (k - 1) / 3, 0.8, 1.6],
        }
        for k in (1, 2, 3)
    ]
    contacts = [
        [0.375 * math.cos(2 * math.pi * k / 3), 0.375 * math.sin(2 * math.pi * k / 3), 0.0]
        for k in range(3)
    ]
    document = {
        "name": "paper_by_sidecar",
        "urdf": str(default_model_path()),
        "palm": {"link": "palm"},
        "fingers": fingers,
        "object": {"shape": "cylinder", "size": [0.75, 0.08], "mass": 0.0, "contacts": contacts},
        "springs": [
            {"joints": [f"finger{k}_joint2" for k in (1, 2, 3)], "stiffness": 0.5},
            {"joints": [f"finger{k}_joint3" for k in (1, 2, 3)], "stiffness": 2.0},
        ],
        "home_pose": [0, 0, 1.15, 0, 0, 0],
    }
    document.update(changes)
    return document


def random_reachable_poses(hand, count, seed=0, spread=0.35):
    """``count`` random poses (p, R) near the home grasp that the closed-form IK reaches."""
    rng = np.random.default_rng(seed)
    positions, rotations = [], []
    while sum(len(p) for p in positions) < count:
        batch = 4 * count
        p = np.column_stack(
            [
                rng.uniform(-0.3, 0.3, batch),
                rng.uniform(-0.3, 0.3, batch),
                rng.uniform(0.4, 1.5, batch),
            ]
        )
        angles = rng.uniform(-spread * np.pi, spread * np.pi, (batch, 3))
        r = rotation_matrices(angles[:, 0], angles[:, 1], angles[:, 2])
        ok = inverse_kinematics(hand, p, r).reachable
        positions.append(p[ok])
        rotations.append(r[ok])
    return np.concatenate(positions)[:count], np.concatenate(rotations)[:count]


def random_poses(hand, count, seed=0):
    """``count`` poses drawn uniformly over the hand's default position box, with yaw, pitch
    and roll each uniform in [-pi/2, pi/2]; most fall outside the kinematic workspace."""
    from parallelgrasp.workspace import default_position_box

    rng = np.random.default_rng(seed)
    box = np.array(default_position_box(hand)).reshape(3, 2)
    positions = rng.uniform(box[:, 0], box[:, 1], (count, 3))
    angles = rng.uniform(-0.5 * np.pi, 0.5 * np.pi, (count, 3))
    return positions, rotation_matrices(angles[:, 0], angles[:, 1], angles[:, 2])


def workspace_poses(hand, count, seed=0):
    """``count`` poses spread over the whole kinematic workspace (closed-form IK, joint
    limits): :func:`random_poses` kept where every finger reaches."""
    positions, rotations = [], []
    while sum(len(p) for p in positions) < count:
        seed += 1
        p, r = random_poses(hand, 8 * count, seed)
        ok = inverse_kinematics(hand, p, r).reachable
        positions.append(p[ok])
        rotations.append(r[ok])
    return np.concatenate(positions)[:count], np.concatenate(rotations)[:count]
