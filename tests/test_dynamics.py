"""The grasp's reflected inertia and its simulated motion, held to Pinocchio and to statics.

The paper's hand has placeholder masses and inertias (0.05 and 0.1 a link, 1 for the object):
these tests check consistency (the inertia against Pinocchio's kinetic energy, the simulated
motion against the stiffness and inertia of the same model), not a real hand's frequencies.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg

from parallelgrasp.dynamics import (
    chain_indices,
    displaced_pose,
    grasp_configuration,
    growth_rate,
    measured_frequency,
    reflected_inertia,
    simulate,
)
from parallelgrasp.errors import InvalidInput
from parallelgrasp.kinematics import (
    contact_constraint_residual,
    contact_points,
    inverse_kinematics,
    rotation_matrices,
)
from parallelgrasp.kinematics.ik import contact_constraints
from parallelgrasp.screws import screw_jacobian
from parallelgrasp.statics import PAPER_LOAD, Load, hand_actuation, hand_design, solve_statics
from parallelgrasp.workspace import home_pose, orientation_slice

from .builders import paper_hand

# Central differences of the wrench: the IK solves to 1e-13, so the round-off of a difference
# quotient is about 1e-13 / h = 1e-8 and its truncation about h^2 = 1e-10 (relative).
STEP = 1e-5
# The required agreement between the simulated and the predicted frequency. The simulation's own
# error is far smaller: symplectic Euler shifts omega by (omega dt)^2 / 24 (4e-5 at 200 steps a
# period), the 1e-3 amplitude by O(1e-6), the differenced stiffness by O(1e-8).
FREQUENCY_TOLERANCE = 0.02
# The fitted growth rate: the fit of log|x| on cosh(s t) from s t = 2 is biased by under 0.5 %,
# and the displacement, 1e-4 at the start, reaches 1e-2 by s t = 5 (nonlinear terms ~1 %).
GROWTH_TOLERANCE = 0.03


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


def net_wrench(hand, design, efforts, position, rotation, displacements):
    """(N, 6) W at x = displacements (N, 6): the fingers re-solved by IK, tau = T e + c_tau,
    f_k = J_k^-T tau_k, W = sum_k (f_k, r_k x f_k) + the load; force then moment about the
    object centre, palm frame."""
    poses = [displaced_pose(position, rotation, x) for x in displacements]
    positions = np.array([p for p, _ in poses])
    rotations = np.array([r for _, r in poses])
    ik = inverse_kinematics(hand, positions, rotations, method="pinocchio")
    assert ik.reachable.all()
    coupling = hand_actuation(hand, "cable", design.ratio).coupling
    torques = coupling @ efforts - design.stiffness * (ik.joint_angles - design.rest_angles)
    torques = torques.reshape(len(positions), hand.finger_count, 3)
    linear = ik.jacobians[:, :, :3, :]
    forces = np.linalg.solve(np.swapaxes(linear, 2, 3), torques[..., None])[..., 0]
    levers = ik.contact_points - positions[:, None]
    wrench = np.concatenate([forces.sum(axis=1), np.cross(levers, forces).sum(axis=1)], axis=1)
    return wrench + PAPER_LOAD.wrench  # a force at the centre: no moment about it


def modes(hand, design, pose):
    """The grasp, its equilibrium efforts (statics at the pose) and K v = w^2 M v, ascending."""
    position, rotation, angles = grasp(hand, pose)
    screws, _ = screw_jacobian(hand, angles[None])
    points = contact_points(hand, position[None], rotation[None])
    statics = solve_statics(hand, angles[None], screws, position[None], points, design=design)
    efforts = statics.efforts[0]
    at_rest = net_wrench(hand, design, efforts, position, rotation, np.zeros((1, 6)))
    assert np.abs(at_rest).max() < 1e-10  # the statics' equilibrium is the wrench's zero
    shifts = STEP * np.vstack([np.eye(6), -np.eye(6)])
    wrench = net_wrench(hand, design, efforts, position, rotation, shifts)
    stiffness = -(wrench[:6] - wrench[6:]).T / (2.0 * STEP)  # column j: -dW/dx_j
    # every force here has a potential: K is symmetric up to the differencing error
    assert np.abs(stiffness - stiffness.T).max() < 1e-6 * np.abs(stiffness).max()
    inertia = reflected_inertia(hand, angles, position, rotation)
    values, vectors = scipy.linalg.eigh(0.5 * (stiffness + stiffness.T), inertia)
    return (position, rotation, angles, efforts), inertia, values, vectors


def test_the_paper_grasp_has_an_unstable_mode_that_departs_at_its_rate():
    # With the paper's springs (no base spring) and its actuators as force sources the squeeze
    # destabilises the home grasp (and every grasp of coarse orientation and position slices).
    hand = paper_hand()
    design = hand_design(hand)
    (position, rotation, angles, efforts), inertia, values, vectors = modes(
        hand, design, home_pose(hand)
    )
    assert values[0] < 0
    rate = np.sqrt(-values[0])
    mode = vectors[:, 0] / np.abs(vectors[:, 0]).max()
    trajectory = simulate(hand, angles, position, rotation, efforts, 1e-4 * mode,
                          duration=5.0 / rate, dt=0.01 / rate, design=design)  # fmt: skip
    along = trajectory.displacements @ inertia @ vectors[:, 0]  # the mode's coordinate
    assert abs(along[-1]) > 50.0 * abs(along[0])  # cosh(5) = 74
    late = trajectory.times * rate >= 2.0
    assert growth_rate(trajectory.times[late], along[late]) == pytest.approx(
        rate, rel=GROWTH_TOLERANCE
    )
    assert trajectory.max_loop_residual < 1e-6


def stable_design(hand, angles):
    """A spring of 2 on every joint (the base ones too) at rest 0.2 rad open of the grasp's
    flexion angles: the springs hold the grasp, the cables pull. Not one of the paper's
    designs: its fingertip forces leave the friction cones, which the simulation's bilateral
    contacts do not test."""
    flexion = np.arange(hand.joint_count) % 3 > 0
    return dataclasses.replace(hand_design(hand), stiffness=np.full(hand.joint_count, 2.0),
                               rest_angles=angles - 0.2 * flexion)  # fmt: skip


def test_a_stable_grasp_oscillates_at_its_lowest_natural_frequency():
    hand = paper_hand()
    design = stable_design(hand, grasp(hand, home_pose(hand))[2])
    (position, rotation, angles, efforts), inertia, values, vectors = modes(
        hand, design, home_pose(hand)
    )
    assert values[0] > 0 and np.all(efforts[1::2] > 0)
    omega = np.sqrt(values[0])
    period = 2.0 * np.pi / omega
    mode = vectors[:, 0] / np.abs(vectors[:, 0]).max()
    trajectory = simulate(hand, angles, position, rotation, efforts, 1e-3 * mode,
                          duration=3.0 * period, dt=period / 200.0, design=design)  # fmt: skip
    along = trajectory.displacements @ inertia @ vectors[:, 0]
    assert measured_frequency(trajectory.times, along) == pytest.approx(
        omega, rel=FREQUENCY_TOLERANCE
    )
    # started along one mode, it stays there: the other modes are not excited
    off = trajectory.displacements - np.outer(along, vectors[:, 0])
    assert np.abs(off).max() < 0.05 * 1e-3
    # the loop holds, checked by the kinematics' own residual at the last configuration
    last_p, last_r = displaced_pose(position, rotation, trajectory.displacements[-1])
    gap = contact_constraint_residual(hand, trajectory.joint_angles[-1:], last_p, last_r[None])
    assert np.abs(gap).max() < 1e-6 and trajectory.max_loop_residual < 1e-6


def test_released_at_the_equilibrium_the_grasp_stays():
    hand = paper_hand()
    (position, rotation, angles, efforts), _, values, _ = modes(
        hand, hand_design(hand), home_pose(hand)
    )
    rate = np.sqrt(abs(values[0]))
    # the same load read about the palm origin is the same wrench while the object is at p0
    palm = Load(PAPER_LOAD.about_palm(position[None])[0], "palm")
    for load in (PAPER_LOAD, palm):
        trajectory = simulate(hand, angles, position, rotation, efforts, np.zeros(6),
                              duration=3.0 / rate, dt=0.01 / rate, load=load)  # fmt: skip
        # unstable, so round-off grows as cosh(3) = 10: from 1e-15 it stays far below 1e-10
        assert np.abs(trajectory.displacements).max() < 1e-10


def test_an_effort_law_is_called_at_every_step():
    hand = paper_hand()
    position, rotation, angles = grasp(hand, home_pose(hand))
    efforts = np.linspace(0.1, 0.6, len(hand.actuators))
    calls = []

    def law(time, joint_angles, joint_rates):
        calls.append((time, joint_angles.shape, joint_rates.shape))
        return efforts

    start = np.array([0.0, 0.0, 1e-3, 0.0, 0.0, 0.0])
    held = simulate(hand, angles, position, rotation, efforts, start, 0.1, 0.01)
    following = simulate(hand, angles, position, rotation, law, start, 0.1, 0.01)
    assert np.array_equal(held.displacements, following.displacements)
    assert len(calls) == len(held.times) and calls[0][1:] == ((9,), (9,))
    with pytest.raises(InvalidInput, match="the law gave"):
        simulate(hand, angles, position, rotation, lambda *_: efforts[:2], start, 0.1, 0.01)


def test_signal_helpers_on_known_signals():
    times = np.linspace(0.0, 10.0, 2001)
    assert measured_frequency(times, np.sin(2.5 * times + 0.3)) == pytest.approx(2.5, rel=1e-5)
    assert growth_rate(times, 3.0 * np.exp(0.7 * times)) == pytest.approx(0.7, rel=1e-12)


def test_bad_input_is_refused():
    hand = paper_hand()
    position, rotation, angles = grasp(hand, home_pose(hand))
    efforts = np.zeros(len(hand.actuators))
    with pytest.raises(InvalidInput, match=r"joint_angles: expected shape \(9,\)"):
        reflected_inertia(hand, angles[:3], position, rotation)
    with pytest.raises(InvalidInput, match="duration"):
        simulate(hand, angles, position, rotation, efforts, np.zeros(6), -1.0, 0.01)
    with pytest.raises(InvalidInput, match="dt"):
        simulate(hand, angles, position, rotation, efforts, np.zeros(6), 1.0, 0.0)
    with pytest.raises(InvalidInput, match="more than"):
        simulate(hand, angles, position, rotation, efforts, np.zeros(6), 1e4, 1e-3)
    with pytest.raises(InvalidInput, match="efforts"):
        simulate(hand, angles, position, rotation, efforts[:2], np.zeros(6), 1.0, 0.1)
    with pytest.raises(InvalidInput, match="displacement"):
        simulate(hand, angles, position, rotation, efforts, np.zeros(5), 1.0, 0.1)
    with pytest.raises(InvalidInput, match="cannot follow"):
        simulate(hand, angles, position, rotation, efforts, [0, 0, 5.0, 0, 0, 0], 1.0, 0.1)
    with pytest.raises(InvalidInput, match="no full period"):
        measured_frequency(np.arange(5.0), np.ones(5))
    with pytest.raises(InvalidInput, match="zero sample"):
        growth_rate(np.arange(5.0), np.arange(5.0))
