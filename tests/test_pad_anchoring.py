"""Pads that do not roll: a motion keeps each pad's contact a point fixed on both bodies."""

import dataclasses

import numpy as np
import pytest

from parallelgrasp.kinematics import (
    contact_points,
    fingertip_positions,
    inverse_kinematics,
    poses_to_transforms,
)
from parallelgrasp.kinematics.pads import anchored_hand
from parallelgrasp.manipulation import Conditions, forward, play_actuators
from parallelgrasp.manipulation.settle import uses_fast_path
from parallelgrasp.model import load_hand
from parallelgrasp.statics import Load, solve_statics
from parallelgrasp.workspace import grasp_jacobians, home_pose

from .builders import paper_hand
from .test_surface_contacts import _off_centre

RADIUS = 0.008  # [m] pads on the off-centre TriFinger (its cube is 65 mm)


def grasp_at(hand, pose):
    positions, rotations = poses_to_transforms(np.asarray(pose, dtype=float)[None])
    ik = inverse_kinematics(hand, positions, rotations, method="pinocchio")
    assert ik.reachable[0]
    return ik.joint_angles, positions, rotations


def statics_at(hand, angles, positions, rotations):
    jacobians, _ = grasp_jacobians(hand, angles, "pinocchio")
    return solve_statics(
        hand, angles, None, positions, contact_points(hand, positions, rotations),
        load=Load(np.concatenate([hand.weight, np.zeros(3)])), jacobians=jacobians,
        torque_limit=hand.torque_limit,
    )  # fmt: skip


def tip_frames(hand, angles):
    """``(n, 4, 4)`` palm from each fingertip frame (Pinocchio's own kinematics)."""
    import pinocchio as pin

    data = hand.model.createData()
    pin.framesForwardKinematics(hand.model, data, hand.configuration(angles))
    return np.array([data.oMf[int(i)].homogeneous for i in hand.tip_frame_ids])


@pytest.fixture(scope="module")
def padded(tmp_path_factory):
    return _off_centre(tmp_path_factory.mktemp("pads"), RADIUS)


def test_a_hand_without_pads_is_its_own_anchored_hand():
    hand = paper_hand()
    angles, positions, rotations = grasp_at(hand, home_pose(hand))
    assert anchored_hand(hand, angles[0], positions[0], rotations[0]) is hand


@pytest.mark.parametrize("name", ["off-centre trifinger", "allegro"])
def test_at_its_reference_the_anchored_hand_has_the_padded_statics(padded, name):
    hand = padded if name == "off-centre trifinger" else load_hand("allegro")
    angles, positions, rotations = grasp_at(hand, home_pose(hand))
    anchored = anchored_hand(hand, angles[0], positions[0], rotations[0])
    assert not np.any(anchored.pads)
    # its fingertip frames sit on the padded hand's real contacts (the surface points)
    tips = fingertip_positions(anchored, angles, "pinocchio")
    surface = positions[:, None] + np.einsum("nij,kj->nki", rotations, hand.surface_points)
    np.testing.assert_allclose(tips, surface, atol=1e-14)
    ours, theirs = statics_at(anchored, angles, positions, rotations), statics_at(
        hand, angles, positions, rotations
    )
    scale = np.abs(theirs.fingertip_forces).max()
    # two computations of the pads' contacts: the anchored frames, and the shifted Jacobians
    np.testing.assert_allclose(ours.fingertip_forces, theirs.fingertip_forces, atol=1e-12 * scale)
    np.testing.assert_allclose(ours.actuation_torques, theirs.actuation_torques,
                               atol=1e-12 * np.abs(theirs.actuation_torques).max())  # fmt: skip


def test_forward_keeps_each_pads_contact_fixed_on_both_bodies(padded):
    hand = padded
    home = home_pose(hand)
    angles, positions, rotations = grasp_at(hand, home)
    anchored = anchored_hand(hand, angles[0], positions[0], rotations[0])
    # the point of each fingertip touching the object at home, in the fingertip's frame
    frames = tip_frames(hand, angles[0])
    surface = positions[0] + hand.surface_points @ rotations[0].T  # (n, 3) palm frame
    touching = np.einsum("kji,kj->ki", frames[:, :3, :3], surface - frames[:, :3, 3])
    # a nearby grasp of that no-roll hand: its actuator coordinates are consistent targets
    moved = home + np.array([0.004, -0.003, 0.002, 0.05, -0.04, 0.03])
    target_angles, _, _ = grasp_at(anchored, moved)
    conditions = Conditions().for_hand(hand)
    targets = conditions.actuators(hand).coupling.T @ target_angles[0]
    answer = forward(hand, targets, None, conditions)
    np.testing.assert_allclose(answer.solution.pose, moved, atol=1e-9)
    # the fingertip points of home are still on the object's contact points
    frames = tip_frames(hand, answer.solution.joint_angles)
    carried = frames[:, :3, 3] + np.einsum("kij,kj->ki", frames[:, :3, :3], touching)
    solved = answer.solution
    on_object = solved.position + hand.surface_points @ solved.rotation.T
    np.testing.assert_allclose(carried, on_object, atol=1e-10)
    # and the pads did not roll: their centres left the points the rolling model keeps them on
    centres = frames[:, :3, 3]
    rolling = solved.position + hand.contact_points @ solved.rotation.T
    assert np.linalg.norm(centres - rolling, axis=1).max() > 1e-5
    # the statics of the grasp reached are the anchored hand's (forces on the real contacts)
    assert np.allclose(answer.statics.problem.contact_points[0], on_object, atol=1e-10)


def test_playback_and_settle_take_the_anchored_loop(padded):
    hand = padded
    assert not uses_fast_path(hand)
    home = home_pose(hand)
    angles, positions, rotations = grasp_at(hand, home)
    anchored = anchored_hand(hand, angles[0], positions[0], rotations[0])
    conditions = Conditions().for_hand(hand)
    coupling = conditions.actuators(hand).coupling.T
    path = []
    for t in np.linspace(0.0, 1.0, 3):
        step_angles, _, _ = grasp_at(anchored, home + t * np.array([0.003, 0, 0.002, 0, 0.03, 0]))
        path.append(coupling @ step_angles[0])
    played = play_actuators(hand, np.array(path), None, conditions)
    assert np.isfinite(played.positions).all()
    expected = home[:3] + np.array([0.003, 0, 0.002])
    np.testing.assert_allclose(played.positions[-1], expected, atol=1e-9)


def test_the_stiffness_of_padded_fingers_matches_finite_differences_without_rolling(padded):
    from parallelgrasp.stiffness import grasp_stiffness

    from .test_stiffness import finite_stiffness, net_wrench, solved

    pose = tuple(home_pose(padded))
    angles, positions, rotations = grasp_at(padded, pose)
    anchored = anchored_hand(padded, angles[0], positions[0], rotations[0])
    nominal = solved(anchored, pose)
    assert np.abs(net_wrench(anchored, nominal, pose, np.zeros(6))).max() < 1e-9  # equilibrium
    # the displaced grasps re-solved by the anchored hand's IK: the pads' contacts held
    analytic = grasp_stiffness(nominal)[0]
    numeric = finite_stiffness(anchored, nominal, pose)
    size = np.abs(analytic).max()
    assert size > 0 and np.abs(analytic - numeric).max() <= 1e-6 * size


def test_the_stiffness_command_anchors_the_pads_at_its_pose(padded, capsys):
    import json

    from parallelgrasp.cli import main
    from parallelgrasp.stiffness import grasp_stiffness

    pose = tuple(home_pose(padded))
    assert main(["stiffness", "--model", str(padded.source), "--pose", *map(str, pose),
                 "--json"]) == 0  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    angles, positions, rotations = grasp_at(padded, pose)
    anchored = anchored_hand(padded, angles[0], positions[0], rotations[0])
    # the command's conditions: the object's weight at its centre, the hand's torque limit
    expected = grasp_stiffness(statics_at(anchored, angles, positions, rotations))[0]
    scale = np.abs(expected).max()
    np.testing.assert_allclose(out["stiffness_matrix"], expected, atol=1e-9 * scale)
    # the padded hand's own statics (shifted Jacobians) give the same K at the grasp; the
    # model that takes the pads' centres as the contacts does not
    shifted = grasp_stiffness(statics_at(padded, angles, positions, rotations))[0]
    np.testing.assert_allclose(shifted, expected, atol=1e-12 * scale)
    centres = dataclasses.replace(padded, pad_radii=None)
    assert np.abs(grasp_stiffness(statics_at(centres, angles, positions, rotations))[0]
                  - expected).max() > 1e-3 * scale  # fmt: skip
