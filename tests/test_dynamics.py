"""The grasp's reflected inertia and its simulated motion, held to Pinocchio and to statics.

The paper's hand has placeholder masses and inertias (0.05 and 0.1 a link, 1 for the object):
these tests check consistency (the inertia against Pinocchio's kinetic energy, the simulated
motion against the stiffness and inertia of the same model), not a real hand's frequencies.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from parallelgrasp.dynamics import (
    chain_indices,
    grasp_configuration,
    reflected_inertia,
)
from parallelgrasp.kinematics import (
    inverse_kinematics,
    rotation_matrices,
)
from parallelgrasp.kinematics.ik import contact_constraints
from parallelgrasp.workspace import home_pose, orientation_slice

from .builders import paper_hand


def grasp(hand, pose):
    """(p0 (3,), R0 (3, 3), theta (m,)) of a pose PX PY PZ YAW PITCH ROLL, Pinocchio's IK."""
    rotation = rotation_matrices(pose[3:4], pose[4:5], pose[5:6])
    ik = inverse_kinematics(hand, pose[None, :3], rotation, method="pinocchio")
    assert ik.reachable[0]
    return pose[:3].copy(), rotation[0], ik.joint_angles[0]


def slice_poses(hand):
    """Home and the reachable poses of a 5 x 5 orientation slice (pitch, roll in +-pi/2)."""
    poses = orientation_slice(5).poses
    rotations = rotation_matrices(poses[:, 3], poses[:, 4], poses[:, 5])
    reached = inverse_kinematics(hand, poses[:, :3], rotations, method="pinocchio").reachable
    return [home_pose(hand)] + list(poses[reached])


def loop_velocity(hand, q, rates):
    """Pinocchio's v (nv,) for x_dot = (dp_dot, dphi_dot): the object's free joint from x_dot
    (its velocity is local: R^T p_dot, R^T omega) and the fingers from the contact constraints'
    Jacobian, J_c v = 0, not from the loop map under test."""
    model, data = hand.model, hand.model.createData()
    indices = chain_indices(hand)
    pin.computeJointJacobians(model, data, q)
    rows = []
    for constraint, constraint_data in contact_constraints(hand):
        constraint.calc(model, data, constraint_data)
        rows.append(pin.getConstraintJacobian(model, data, constraint, constraint_data))
    jacobian = np.vstack(rows)
    rotation = pin.XYZQUATToSE3(q[indices.object_q]).rotation
    v = np.zeros(model.nv)
    v[indices.object_v] = np.concatenate([rotation.T @ rates[:3], rotation.T @ rates[3:]])
    object_part = jacobian[:, indices.object_v] @ v[indices.object_v]
    v[indices.finger_v] = np.linalg.solve(jacobian[:, indices.finger_v], -object_part)
    assert np.abs(jacobian @ v).max() < 1e-12
    return v


def test_reflected_inertia_gives_pinocchio_kinetic_energy():
    hand = paper_hand()
    rng = np.random.default_rng(20)
    poses = slice_poses(hand)
    assert len(poses) >= 4  # home and a few of the slice
    for pose in poses:
        position, rotation, angles = grasp(hand, pose)
        inertia = reflected_inertia(hand, angles, position, rotation)
        assert np.allclose(inertia, inertia.T, rtol=0, atol=1e-14)
        assert np.linalg.eigvalsh(inertia).min() > 0
        q = grasp_configuration(hand, angles, position, rotation)
        for rates in rng.normal(size=(3, 6)):
            energy = pin.computeKineticEnergy(hand.model, hand.model.createData(), q,
                                              loop_velocity(hand, q, rates))  # fmt: skip
            # two exact evaluations of the same quadratic form: they differ by round-off
            assert abs(energy - 0.5 * rates @ inertia @ rates) <= 1e-10 * max(1.0, energy)
