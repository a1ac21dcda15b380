"""Real hands from their own URDF: sidecars, the bundled TriFinger, Allegro and G1 hand, their
IK, screws and statics, the ``hands`` command and the loading errors."""

import json
import math

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.errors import ModelError, UnreachablePose
from parallelgrasp.kinematics import (
    OFF_SURFACE,
    fingertip_jacobians,
    fingertip_positions,
    inverse_kinematics,
    rotation_matrices,
)
from parallelgrasp.kinematics.batched import chain_jacobians
from parallelgrasp.kinematics.chains import chain_arrays
from parallelgrasp.model import BUNDLED, MissingPackage, load_hand, packages
from parallelgrasp.model.registry import bundled_sidecar
from parallelgrasp.screws import screw_jacobian
from parallelgrasp.statics import solve_statics
from parallelgrasp.workspace import grasp_jacobians, home_pose, reachable_grasps

from .builders import paper_hand


@pytest.fixture(scope="module", params=BUNDLED)
def bundled(request):
    return load_hand(request.param)


def home(hand):
    pose = home_pose(hand)
    return pose[None, :3], rotation_matrices(pose[3:4], pose[4:5], pose[5:6])


def near_home(hand, count, seed, spread):
    """Poses around the home grasp: centre moved up to ``spread`` x 5 cm, angles x 0.3 rad."""
    rng = np.random.default_rng(seed)
    pose = home_pose(hand) + rng.uniform(-1, 1, (count, 6)) * spread * np.array(
        [0.05, 0.05, 0.05, 0.3, 0.3, 0.3]
    )
    return pose[:, :3], rotation_matrices(pose[:, 3], pose[:, 4], pose[:, 5])


def test_bundled_hands_are_read_from_example_robot_data():
    trifinger, allegro = load_hand("trifinger"), load_hand("allegro")
    assert (trifinger.finger_count, trifinger.joints_per_finger) == (3, 3)
    assert (allegro.finger_count, allegro.joints_per_finger) == (4, 4)
    assert trifinger.torque_limit == 0.36  # the sidecar's
    assert allegro.torque_limit == 15.0  # the URDF's effort limits
    # The TriFinger's fingers: 120 degrees apart about the palm's z, as the platform mounts them.
    azimuths = np.degrees(np.arctan2(trifinger.base_points[:, 1], trifinger.base_points[:, 0]))
    np.testing.assert_allclose(np.sort(np.mod(azimuths, 360)), [60, 180, 300], atol=1e-9)
    for hand in (trifinger, allegro):
        assert str(packages.robot_data_share()) in " ".join(hand.package_dirs + (hand.urdf,)) or (
            "package://example-robot-data" in hand.urdf
        )
        assert len(hand.actuators) == hand.joint_count  # a motor a joint


@pytest.mark.parametrize("spread", [0.0, 0.4])
def test_ik_of_every_bundled_hand_puts_the_fingertips_on_the_contacts(bundled, spread):
    positions, rotations = home(bundled) if spread == 0 else near_home(bundled, 12, 1, spread)
    ik = inverse_kinematics(bundled, positions, rotations, method="pinocchio")
    # Planar fingers reach only a surface; a rigidly coupled hand (Romeo) only its home grasp.
    coupled = bool(bundled.couplings)
    assert ik.reachable[0] or (spread and (min(bundled.finger_joint_counts) < 3 or coupled))
    reached = ik.finger_status == 0  # (N, n)
    # A finger of three or more joints reaches many nearby contacts; a two-joint one only the
    # contacts on its 2-D fingertip surface (at the home grasp; at random poses almost never).
    for k, joints in enumerate(bundled.finger_joint_counts):
        if spread == 0:
            assert reached[0, k]
        elif coupled:
            continue  # tested in test_couplings.py
        elif joints >= 3:
            assert reached[:, k].sum() >= 4
        else:
            # named as what it is: a finger whose tip moves in two directions only
            assert (ik.finger_status[~reached[:, k], k] == OFF_SURFACE).all()
    tips = fingertip_positions(bundled, np.nan_to_num(ik.joint_angles))  # Pinocchio's FK
    assert np.abs(tips - ik.contact_points)[reached].max(initial=0.0) < 1e-10
    for k, columns in enumerate(bundled.finger_columns):
        angles = ik.joint_angles[reached[:, k]][:, columns]
        assert np.all(angles >= bundled.lower[columns] - 1e-12)
        assert np.all(angles <= bundled.upper[columns] + 1e-12)


def test_a_pose_out_of_reach_names_the_finger(capsys):
    hand = load_hand("trifinger")
    pose = home_pose(hand)
    pose[0] += 0.2  # 20 cm toward +x: the finger at 180 degrees can no longer reach its face
    code = main(["screws", "--model", "trifinger", "--pose", *map(str, pose)])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "finger0" in err and "kinematic workspace" in err
    from parallelgrasp.commands.screws import solve_pose

    with pytest.raises(UnreachablePose) as info:
        solve_pose(hand, pose[None, :3], rotation_matrices([0.0], [0.0], [0.0]))
    assert "finger0" in info.value.fingers


def _trifinger_grasps(count=6):
    hand = load_hand("trifinger")
    positions, rotations = near_home(hand, count, 3, 0.3)
    ik = inverse_kinematics(hand, positions, rotations, method="pinocchio")
    keep = ik.reachable
    return hand, positions[keep], rotations[keep], ik.joint_angles[keep], ik.contact_points[keep]


def test_trifinger_screws_are_reciprocal_to_the_fingertip_jacobians():
    hand, _, _, angles, contacts = _trifinger_grasps()
    screws, singular = screw_jacobian(hand, angles, "pinocchio")
    assert not singular.any()
    jac, tips = fingertip_jacobians(hand, angles)
    forces = screws[:, :3].reshape(len(angles), 3, 3, 3).transpose(0, 2, 1, 3)  # (N, n, 3, s)
    # J_k^T f_kj = e_j: a unit torque at joint j and none at the others (eq. 12).
    np.testing.assert_allclose(
        np.einsum("nkis,nkij->nksj", jac, forces),
        np.broadcast_to(np.eye(3), (len(angles), 3, 3, 3)),
        atol=1e-9,
    )
    # Moments about the palm origin of a force at the fingertip.
    moments = np.cross(tips[:, :, None, :], forces.transpose(0, 1, 3, 2))
    np.testing.assert_allclose(
        screws[:, 3:].reshape(len(angles), 3, 3, 3).transpose(0, 2, 3, 1), moments, atol=1e-12
    )


def test_trifinger_fingertip_jacobians_match_finite_differences():
    hand, _, _, angles, _ = _trifinger_grasps(3)
    jac, _ = fingertip_jacobians(hand, angles)
    step = 1e-6  # central differences: error ~ step^2 * |d3 tip| ~ 1e-13 m per rad
    for j in range(hand.joint_count):
        offset = np.zeros(hand.joint_count)
        offset[j] = step
        derivative = (
            fingertip_positions(hand, angles + offset) - fingertip_positions(hand, angles - offset)
        ) / (2 * step)
        k, s = divmod(j, 3)
        np.testing.assert_allclose(jac[:, k, :, s], derivative[:, k], atol=1e-8)
        others = [f for f in range(3) if f != k]
        assert np.abs(derivative[:, others]).max() < 1e-12  # a joint moves its finger only


def _moved(positions, rotations, twist, epsilon):
    """The poses moved by the twist ``(v, w)`` (about the palm origin) for ``epsilon``."""
    v, w = twist[:3], twist[3:]
    angle = np.linalg.norm(w) * epsilon
    axis = w / np.linalg.norm(w) if angle else np.zeros(3)
    cross = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    turn = np.eye(3) + math.sin(angle) * cross + (1 - math.cos(angle)) * cross @ cross
    moved = positions + epsilon * (v + np.cross(w, positions))
    if angle:  # exactly: the centre moves along the screw motion's arc
        moved = positions @ turn.T + epsilon * v
    return moved, np.einsum("ij,njk->nik", turn, rotations)


@pytest.mark.parametrize("direction", range(6))
def test_trifinger_joint_rates_follow_the_screws_by_virtual_work(direction):
    """IK at slightly moved poses changes the angles by (J^T)^T t: a unit torque at joint kj
    does the work $_kj . t on the twist t, so theta_dot_kj = $_kj . t."""
    hand, positions, rotations, angles, _ = _trifinger_grasps(4)
    screws, _ = screw_jacobian(hand, angles, "pinocchio")
    twist = np.zeros(6)
    twist[direction] = 1.0 if direction < 3 else 5.0  # [m/s], [rad/s]: similar tip speeds
    epsilon = 1e-6
    after = inverse_kinematics(hand, *_moved(positions, rotations, twist, epsilon), "pinocchio")
    before = inverse_kinematics(hand, *_moved(positions, rotations, twist, -epsilon), "pinocchio")
    assert after.reachable.all() and before.reachable.all()
    rates = (after.joint_angles - before.joint_angles) / (2 * epsilon)
    expected = np.einsum("nij,i->nj", screws, twist)
    # Central differences: O(epsilon^2) truncation, IK tolerance 1e-13 / epsilon round-off.
    np.testing.assert_allclose(rates, expected, atol=1e-5 * np.abs(expected).max())


def test_batched_chains_match_pinocchio(bundled):
    rng = np.random.default_rng(5)
    angles = rng.uniform(bundled.lower, bundled.upper, (7, bundled.joint_count))
    expected, tips = fingertip_jacobians(bundled, angles)
    for fingers, group in bundled.finger_groups():  # the batched chains: one joint count
        columns = np.concatenate([bundled.finger_columns[k] for k in fingers])
        found, found_tips = chain_jacobians(
            chain_arrays(group), angles[:, columns].reshape(7, len(fingers), -1)
        )
        s = group.joints_per_finger
        np.testing.assert_allclose(found, expected[:, list(fingers), :, :s], atol=1e-13)
        np.testing.assert_allclose(found_tips, tips[:, list(fingers)], atol=1e-13)
        assert not expected[:, list(fingers), :, s:].any()  # a shorter finger's padding


def test_home_grasps_are_held_through_the_general_problem(bundled):
    positions, rotations = home(bundled)
    ik = inverse_kinematics(bundled, positions, rotations, method="pinocchio")
    jacobians, screws = grasp_jacobians(bundled, ik.joint_angles, "pinocchio")
    assert (screws is None) == (bundled.uniform_joints != 3)
    weight = np.concatenate([bundled.weight, np.zeros(3)])
    from parallelgrasp.statics import Load

    result = solve_statics(
        bundled, ik.joint_angles, screws, positions, ik.contact_points, load=Load(weight),
        jacobians=jacobians, torque_limit=bundled.torque_limit,
    )  # fmt: skip
    assert result.solver == "conic"  # a motor a joint: not the square problem
    assert result.feasible[0]
    assert np.abs(result.equilibrium_residual()).max() < 1e-8 * np.abs(weight).max()
    limits = result.problem.limits  # None: the URDF gives none (Romeo's efforts are 0)
    assert limits is None or np.all(np.abs(result.actuation_torques[0]) <= limits)


def test_warm_started_workspace_equals_the_cold_one():
    hand = paper_hand()
    from parallelgrasp.workspace import orientation_slice

    grid = orientation_slice(21)
    cold_ik, cold = reachable_grasps(hand, grid.poses, "pinocchio")
    warm_ik, warm = reachable_grasps(hand, grid.poses, "pinocchio", grid_shape=grid.grid_shape)
    closed_ik, _ = reachable_grasps(hand, grid.poses, "closed_form")
    np.testing.assert_array_equal(warm_ik.reachable, cold_ik.reachable)
    np.testing.assert_array_equal(warm_ik.reachable, closed_ik.reachable)
    # One solution in the assembly mode: both reach it within the IK tolerance (1e-13 m).
    np.testing.assert_allclose(warm.joint_angles, cold.joint_angles, atol=1e-9)
    np.testing.assert_allclose(warm.jacobians, cold.jacobians, atol=1e-9)


@pytest.mark.parametrize("model", [None, "trifinger", "allegro", "g1"])
def test_screws_json_keys_are_the_same_for_every_model(capsys, model):
    hand = load_hand(model)
    args = ["screws", "--json", "--pose", *map(str, home_pose(hand))]
    assert main(args + (["--model", model] if model else [])) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {
        "joint_names", "joint_angles", "contact_points", "screws_pinocchio",
        "screws_closed_form", "max_abs_difference", "coordinate_names", "screws_coordinates",
    }  # fmt: skip
    assert out["screws_coordinates"] == out["screws_pinocchio"]  # no couplings: E = I
    if model is None:
        assert out["max_abs_difference"] < 1e-9
    else:
        assert out["screws_closed_form"] is None and out["max_abs_difference"] is None
    assert (out["screws_pinocchio"] is None) == (model == "allegro")
    if model == "g1":  # the thumb's three columns exist, the two-joint fingers' are null
        columns = np.array(out["screws_pinocchio"], dtype=float)
        assert np.isfinite(columns[:, :3]).all() and np.isnan(columns[:, 3:]).all()


def test_hands_json_lists_every_bundled_hand(capsys):
    assert main(["hands", "--json"]) == 0
    entries = json.loads(capsys.readouterr().out)
    assert [e["name"] for e in entries] == list(BUNDLED)
    for entry in entries:
        assert {"name", "fingers", "joints", "actuators", "home_pose"} <= set(entry)
        assert len(entry["joints"]) == entry["fingers"] and len(entry["home_pose"]) == 6
        hand = load_hand(entry["name"])
        assert entry["actuators"] == len(hand.actuators)
        assert entry["joints"] == [len(f.joint_names) for f in hand.fingers]


def test_a_missing_package_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setattr(packages, "robot_data_share", lambda: None)
    with pytest.raises(MissingPackage, match="pip install example-robot-data"):
        load_hand("trifinger")
    assert main(["info", "--model", "allegro"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install example-robot-data" in err[0]


def test_a_bundled_sidecar_is_shipped_for_every_name():
    for name in BUNDLED:
        assert bundled_sidecar(name).is_file()
    assert bundled_sidecar("nonexistent") is None
    with pytest.raises(ModelError, match="not a bundled hand: trifinger, allegro, g1"):
        load_hand("nonexistent")
