"""The stiffness K = -dW/dx against finite differences of the net wrench through the loop."""

import functools

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from parallelgrasp import load_hand
from parallelgrasp.kinematics import inverse_kinematics, poses_to_transforms
from parallelgrasp.model import models_dir
from parallelgrasp.statics import Load, hand_design, solve_statics
from parallelgrasp.stiffness import (
    ForceSource,
    PositionHeld,
    SeriesElastic,
    grasp_stability,
    grasp_stiffness,
    skew,
)
from parallelgrasp.workspace import grasp_jacobians, home_pose

from .builders import paper_hand

# Central differences of W: truncation ~h^2 |W'''| ~ 1e-12, rounding ~1e-16 |W| / h ~ 1e-10,
# both far below the 1e-6 relative required.
STEP = 1e-6
# Second differences of the potential: truncation ~h^2 |U''''| ~ 1e-8, rounding
# ~1e-16 |U| / h^2 ~ 1e-8; 1e-5 relative of the largest eigenvalue leaves room.
SECOND_STEP = 1e-4
GRAVITY = Load(np.array([0.0, 0, -1, 0, 0, 0]), "object")

HANDS = {
    "paper": paper_hand,
    "tilted": functools.cache(lambda: load_hand(models_dir() / "tilted_hand.urdf.xacro")),
    "trifinger": functools.cache(lambda: load_hand("trifinger")),
}
POSES = {
    "paper": [(0.0, 0.0, 1.15, 0.0, 0.0, 0.0), (0.1, 0.0, 1.0, 0.0, 0.2, 0.0),
              (-0.05, 0.08, 1.2, 0.3, -0.2, 0.1)],
}  # fmt: skip


def solved(hand, pose, load=GRAVITY, design=None, **options):
    """The statics of one pose, with the IK's joint angles and Pinocchio Jacobians."""
    position, rotation = poses_to_transforms(np.atleast_2d(pose))
    ik = inverse_kinematics(hand, position, rotation, method="pinocchio")
    assert ik.reachable.all()
    jacobians, screws = grasp_jacobians(hand, ik.joint_angles, "pinocchio")
    return solve_statics(
        hand, ik.joint_angles, screws, position, ik.contact_points, design, load,
        jacobians=jacobians, **options,
    )  # fmt: skip


def displaced(hand, pose, x):
    """Joint angles, contact points and centre of the object displaced by x = (dp, dphi)."""
    position0, rotation0 = poses_to_transforms(np.atleast_2d(pose))
    position = position0[0] + x[:3]
    rotation = Rotation.from_rotvec(x[3:]).as_matrix() @ rotation0[0]
    ik = inverse_kinematics(hand, position[None], rotation[None], method="pinocchio")
    assert ik.reachable.all()
    return ik.joint_angles[0], ik.contact_points[0], position


def net_wrench(hand, nominal, pose, x):
    """W at the object displaced by x: fingers re-solved by the IK, every effort held.

    The force finger k applies is J_k^-T tau_k with tau = T e + c_tau(theta); W sums
    (f_k, r_k x f_k) about the object centre and the load in the statics' reading.
    """
    angles, contacts, position = displaced(hand, pose, x)
    jacobians, _ = grasp_jacobians(hand, angles[None], "pinocchio")
    problem = nominal.problem
    rest = hand_design(hand).rest_angles
    torques = problem.transmission @ nominal.efforts[0] - problem.spring_stiffness * (angles - rest)
    wrench = np.zeros(6)
    for k, columns in enumerate(hand.finger_columns):
        force = np.linalg.solve(jacobians[0, k, :3, : len(columns)].T, torques[columns])
        wrench += np.r_[force, np.cross(contacts[k] - position, force)]
    load = problem.load.wrench
    moment = load[3:] if problem.load.point == "object" else load[3:] - np.cross(position, load[:3])
    return wrench + np.r_[load[:3], moment]


def finite_stiffness(hand, nominal, pose):
    """-dW/dx by central differences, column by column."""
    steps = STEP * np.eye(6)
    return np.stack(
        [
            -(net_wrench(hand, nominal, pose, s) - net_wrench(hand, nominal, pose, -s)) / (2 * STEP)
            for s in steps
        ],
        axis=1,
    )


@pytest.mark.parametrize("name", ["paper", "tilted", "trifinger"])
def test_stiffness_matches_finite_differences_of_the_net_wrench(name):
    hand = HANDS[name]()
    for pose in POSES.get(name, [tuple(home_pose(hand))]):
        nominal = solved(hand, pose)
        assert nominal.feasible[0]
        assert np.abs(net_wrench(hand, nominal, pose, np.zeros(6))).max() < 1e-9  # equilibrium
        analytic = grasp_stiffness(nominal)[0]
        numeric = finite_stiffness(hand, nominal, pose)
        size = np.abs(analytic).max()
        assert size > 0
        assert np.abs(analytic - numeric).max() <= 1e-6 * size, (name, pose)


def antisymmetric(matrix):
    return 0.5 * (matrix - matrix.T)


def test_potential_forces_give_a_symmetric_stiffness_and_a_couple_the_derived_skew_part():
    hand = paper_hand()
    pose = (0.1, 0.0, 1.0, 0.0, 0.2, 0.0)
    gravity = grasp_stiffness(solved(hand, pose))[0]
    assert np.abs(antisymmetric(gravity)).max() <= 1e-8 * np.abs(gravity).max()
    couple = Load(np.array([0.0, 0, -1, 0.05, -0.02, 0.03]), "object")
    palm = Load(np.array([0.0, 0, -1, 0.0, 0.0, 0.0]), "palm")
    for load in (couple, palm):
        nominal = solved(hand, pose, load=load)
        stiffness = grasp_stiffness(nominal)[0]
        numeric = finite_stiffness(hand, nominal, pose)
        assert np.abs(stiffness - numeric).max() <= 1e-6 * np.abs(stiffness).max()
        position = nominal.problem.positions[0]
        force, moment = load.wrench[:3], load.wrench[3:]
        about_centre = moment if load.point == "object" else moment - np.cross(position, force)
        expected = np.zeros((6, 6))
        expected[3:, 3:] = -0.5 * skew(about_centre)  # the fingers balance it: M_f = -M_load
        if load.point == "palm":
            expected[:3, 3:] = expected[3:, :3] = -0.5 * skew(force)
        skew_part = antisymmetric(stiffness)
        assert np.abs(skew_part).max() > 1e-3  # not symmetric
        np.testing.assert_allclose(skew_part, expected, atol=1e-9 * np.abs(stiffness).max())


def potential(hand, nominal, pose, x, springs):
    """U(x): the joint springs, the efforts held (minus their work), actuator springs, gravity."""
    angles, _, position = displaced(hand, pose, x)
    problem = nominal.problem
    rest = hand_design(hand).rest_angles
    coordinates = problem.transmission.T @ angles
    start = problem.transmission.T @ displaced(hand, pose, np.zeros(6))[0]
    return (
        0.5 * np.sum(problem.spring_stiffness * (angles - rest) ** 2)
        - nominal.efforts[0] @ coordinates
        + 0.5 * np.sum(springs * (coordinates - start) ** 2)
        - problem.load.wrench[:3] @ position
    )


@pytest.mark.parametrize(
    "models",
    [
        [PositionHeld(), ForceSource()] * 3,  # base motors held, cables at constant tension
        [SeriesElastic(0.8), SeriesElastic(3.0)] * 3,
        [SeriesElastic(2.0), PositionHeld()] * 3,
    ],
    ids=["base held", "series elastic", "elastic bases, cables locked"],
)
def test_restricted_stiffness_is_the_potential_s_curvature_along_the_free_motions(models):
    hand = paper_hand()
    pose = (0.1, 0.0, 1.0, 0.0, 0.2, 0.0)
    nominal = solved(hand, pose)
    stability = grasp_stability(nominal, models)
    free = int(stability.free_dof[0])
    assert free == 6 - sum(m.holds_position for m in models)
    basis = stability.free_basis[0, :, :free]
    np.testing.assert_allclose(basis.T @ basis, np.eye(free), atol=1e-12)  # orthonormal
    scale = np.r_[np.full(3, stability.length_scale), np.ones(3)]
    springs = np.array([m.stiffness for m in models])
    restricted = stability.restricted[0, :free, :free]
    curvature = np.zeros((free, free))
    for i in range(free):
        for j in range(free):
            v = scale * (basis[:, i] + basis[:, j]) / 2
            h = SECOND_STEP
            u = [potential(hand, nominal, pose, s * h * v, springs) for s in (-1, 0, 1)]
            curvature[i, j] = (u[0] - 2 * u[1] + u[2]) / h**2
    # the polarised second differences: v_i^T K v_j from the quadratic form of (v_i + v_j) / 2
    diagonal = np.diag(curvature)
    expected = (4 * curvature - diagonal[:, None] - diagonal[None, :]) / 2
    expected[np.diag_indices(free)] = diagonal
    size = np.abs(restricted).max()
    np.testing.assert_allclose(0.5 * (restricted + restricted.T), expected, atol=1e-5 * size)
    # along the free motions the held coordinates do not move (to first order)
    held = np.flatnonzero([m.holds_position for m in models])
    for i in range(free):
        v = STEP * scale * basis[:, i]
        ahead, behind = displaced(hand, pose, v)[0], displaced(hand, pose, -v)[0]
        rate = nominal.problem.transmission[:, held].T @ (ahead - behind) / (2 * STEP)
        assert np.abs(rate).max(initial=0.0) < 1e-8


def test_every_actuator_held_makes_the_paper_s_hand_rigid():
    hand = paper_hand()
    stability = grasp_stability(solved(hand, (0.0, 0.0, 1.15, 0, 0, 0)), [PositionHeld()] * 6)
    assert stability.free_dof[0] == 0 and stability.stable[0]
    assert np.isnan(stability.eigenvalues[0]).all()


def test_the_trifinger_home_grasp_under_each_actuator_model():
    hand = HANDS["trifinger"]()
    nominal = solved(hand, tuple(home_pose(hand)))
    force = grasp_stability(nominal, [ForceSource()] * 9)
    assert not force.stable[0] and force.eigenvalues[0, 0] < 0
    held = grasp_stability(nominal, [PositionHeld()] * 9)
    assert held.free_dof[0] == 0 and held.stable[0]
    elastic = grasp_stability(nominal, [SeriesElastic(10.0)] * 9)
    assert elastic.stable[0] and elastic.eigenvalues[0, 0] > 0


@pytest.mark.parametrize("name", ["allegro", "g1"])
def test_hands_whose_fingers_do_not_follow_a_point_uniquely_are_refused(name):
    from parallelgrasp.errors import InvalidInput

    hand = load_hand(name)
    with pytest.raises(InvalidInput, match="the stiffness needs three joints a finger"):
        grasp_stiffness(solved(hand, tuple(home_pose(hand))))
