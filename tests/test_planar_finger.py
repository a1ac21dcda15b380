"""A planar finger (Romeo's middle finger: three parallel joints) is judged by its rank.

Romeo's URDF (example-robot-data) writes the middle finger's axes as (0, -1, -4.37114e-08):
float noise that tilts the plane of the finger by 4.4e-8 rad. The hand built here holds a ball
between the thumb, the middle and the ring finger at joint angles chosen inside the limits;
its home pose and contacts come from the fingertips there, so the home grasp is exact.

Romeo's fingers also follow one joint through ``<mimic>`` tags, which the toolkit reads (the
couplings' own tests: tests/test_couplings.py); this test is of one finger's rank, so it reads
the installed URDF and drops its mimics into a temporary file: the same chains, uncoupled.
"""

import numpy as np
import pytest
import yaml

from parallelgrasp.cli import main
from parallelgrasp.kinematics import (
    MODEL_PRECISION,
    finger_ranks,
    inverse_kinematics,
    poses_to_transforms,
)
from parallelgrasp.kinematics.chains import pinocchio_fingertips
from parallelgrasp.model import load_hand
from parallelgrasp.workspace import deficient_mobility

from .builders import paper_hand

ROMEO = "robots/romeo_description/urdf/romeo.urdf"
TIP = [0.015, 0, 0]  # the fingertip point in the last link's frame [m]
ANGLES = [-0.5, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6]  # thumb, middle, ring [rad]


def _uncoupled(folder):
    """The installed Romeo URDF without its <mimic> tags, in ``folder``."""
    import xml.etree.ElementTree as ET

    from parallelgrasp.model import robot_data_share

    tree = ET.parse(robot_data_share() / ROMEO)
    for joint in tree.getroot().iter("joint"):
        for mimic in joint.findall("mimic"):
            joint.remove(mimic)
    target = folder / "romeo_uncoupled.urdf"
    tree.write(target)
    return str(target)


def _sidecar(urdf, contacts, size, home):
    fingers = [
        {"name": name, "joints": joints, "tip": f"{joints[-1]}Link", "contact_offset": TIP}
        for name, joints in (
            ("thumb", ["LThumb1", "LThumb2", "LThumb3"]),
            ("middle", ["LFinger21", "LFinger22", "LFinger23"]),
            ("ring", ["LFinger31", "LFinger32", "LFinger33"]),
        )
    ]
    return {
        "name": "romeo_left",
        "urdf": [{"file": urdf, "root": "l_wrist"}],
        "palm": {"link": "l_wrist", "rpy": [float(np.pi), 0.0, 0.0]},  # z toward the fingers
        "fingers": fingers,
        "object": {"shape": "sphere", "size": [size], "mass": 0.01, "contacts": contacts},
        "transmission": "direct",
        "home_pose": [*home, 0, 0, 0],
    }


@pytest.fixture(scope="module")
def romeo(tmp_path_factory):
    folder = tmp_path_factory.mktemp("romeo")
    path = folder / "romeo.yaml"
    rough = [[0.02, 0, 0], [-0.02, 0, 0], [0, 0.02, 0]]  # any sphere: only the chains matter
    urdf = _uncoupled(folder)
    path.write_text(yaml.safe_dump(_sidecar(urdf, rough, 0.04, [0.1, 0, 0])))
    tips = pinocchio_fingertips(load_hand(path), np.array([ANGLES]))[0]
    a, b, c = tips
    ab, ac = b - a, c - a
    normal = np.cross(ab, ac)  # the circumcentre: one sphere through the three tips
    centre = a + (np.cross(normal, ab) * (ac @ ac) + np.cross(ac, normal) * (ab @ ab)) / (
        2 * (normal @ normal)
    )
    radius = float(np.linalg.norm(a - centre))
    contacts = [[float(v) for v in tip - centre] for tip in tips]
    home = [float(v) for v in centre]
    path.write_text(yaml.safe_dump(_sidecar(urdf, contacts, 2 * radius, home)))
    return path


def _ik(hand, poses):
    positions, rotations = poses_to_transforms(np.atleast_2d(poses))
    return inverse_kinematics(hand, positions, rotations, method="pinocchio")


def test_the_middle_finger_has_rank_two_and_the_others_three(romeo):
    assert finger_ranks(load_hand(romeo)).ranks.tolist() == [3, 2, 3]
    assert finger_ranks(paper_hand()).ranks.tolist() == [3, 3, 3]
    assert deficient_mobility(paper_hand()) is None  # full rank: no IK asked


@pytest.mark.parametrize("axis", [0, 2])  # x and z: in the middle finger's plane y = 0
def test_a_10_micrometre_move_in_the_plane_is_reached(romeo, axis):
    hand = load_hand(romeo)
    pose = np.array(hand.home_pose, dtype=float)
    pose[axis] += 1e-5
    ik = _ik(hand, pose)
    assert ik.reachable[0], ik.failures(0, tuple(f.name for f in hand.fingers))
    # inside the joint limits, and the fingertips on their contacts to the model's precision
    assert np.all((ik.joint_angles >= hand.lower) & (ik.joint_angles <= hand.upper))
    tips = pinocchio_fingertips(hand, ik.joint_angles)[0]
    reach = finger_ranks(hand).reach
    assert np.all(np.linalg.norm(tips - ik.contact_points[0], axis=1) <= MODEL_PRECISION * reach)


def test_a_move_out_of_the_plane_names_the_planar_finger(romeo, capfd):
    hand = load_hand(romeo)
    pose = np.array(hand.home_pose, dtype=float)
    pose[1] += 1e-5  # y: out of the middle finger's plane, 200 times the model's precision
    ik = _ik(hand, pose)
    failures = ik.failures(0, tuple(f.name for f in hand.fingers))
    assert len(failures) == 1 and failures[0].startswith("middle")
    assert "planar finger" in failures[0]


def test_screws_name_the_planar_finger_not_a_stretched_one(romeo, capfd):
    home = [repr(float(v)) for v in load_hand(romeo).home_pose]
    assert main(["screws", "--model", str(romeo), "--pose", *home]) == 2
    err = capfd.readouterr().err
    assert "middle cannot move its fingertip in three directions" in err
    assert "stretched" not in err and len(err.strip().splitlines()) == 1


def test_statics_of_the_planar_hand_have_a_finite_residual(romeo, capfd):
    home = [repr(float(v)) for v in load_hand(romeo).home_pose]
    assert main(["statics", "--model", str(romeo), "--pose", *home, "--json"]) == 0
    import json

    data = json.loads(capfd.readouterr().out)
    assert data["equilibrium_residual"] is not None and data["equilibrium_residual"] < 1e-12
    assert main(["statics", "--model", str(romeo), "--pose", *home]) == 0
    text = capfd.readouterr().out
    assert "nan" not in text.lower() and "cables pull" not in text


def test_workspace_refuses_by_rank(romeo, capfd):
    assert main(["workspace", "orientation", "--model", str(romeo), "--resolution", "5"]) == 2
    err = capfd.readouterr().err
    assert "middle (rank 2)" in err and len(err.strip().splitlines()) == 1


def test_reachability_does_not_depend_on_the_batch(romeo):
    hand = load_hand(romeo)
    rng = np.random.default_rng(3)
    count = 30
    moves = np.zeros((count, 6))
    moves[:, [0, 2]] = rng.uniform(-1e-3, 1e-3, (count, 2))  # in the middle finger's plane
    moves[:, 4] = rng.uniform(-0.02, 0.02, count)  # pitch: about the plane's normal
    poses = np.array(hand.home_pose) + moves
    batch = _ik(hand, poses).reachable
    alone = np.array([_ik(hand, pose).reachable[0] for pose in poses])
    reversed_batch = _ik(hand, poses[::-1]).reachable[::-1]
    positions, rotations = poses_to_transforms(poses)
    warm = inverse_kinematics(hand, positions, rotations, method="pinocchio",
                              neighbours=np.arange(count) - 1).reachable  # fmt: skip
    assert 0 < alone.sum() < count  # both kinds of pose are in the batch
    np.testing.assert_array_equal(batch, alone)
    np.testing.assert_array_equal(reversed_batch, alone)
    np.testing.assert_array_equal(warm, alone)
