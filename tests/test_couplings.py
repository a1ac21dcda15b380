"""Position couplings: URDF ``<mimic>``, shared-actuator SimpleTransmissions and sidecar
``couplings:``; the independent coordinates in IK, mobility and statics; Romeo's left hand; the
paper's hand with one cable motor; the refusals."""

import json
import re

import numpy as np
import pytest
import yaml

from parallelgrasp.cli import main
from parallelgrasp.errors import InvalidInput, InvalidParameter, ModelError
from parallelgrasp.kinematics import fingertip_positions, inverse_kinematics, rotation_matrices
from parallelgrasp.model import generate_urdf, load_hand, load_urdf, robot_data_share
from parallelgrasp.model.registry import bundled_sidecar
from parallelgrasp.statics import solve_statics
from parallelgrasp.statics.load import Load
from parallelgrasp.workspace import home_pose

FOLLOW = 1e-12  # a coupled joint follows its leader to this [rad]


def home(hand, offset=None):
    pose = home_pose(hand) + (0.0 if offset is None else offset)
    pose = np.atleast_2d(pose)
    return pose[:, :3], rotation_matrices(pose[:, 3], pose[:, 4], pose[:, 5])


def follow_error(hand, joint_angles):
    """``max |theta_j - (m theta_i + c)|`` over the couplings, where solved."""
    index = {name: j for j, name in enumerate(hand.joint_names)}
    errors = [
        joint_angles[:, index[c.follower]]
        - (c.multiplier * joint_angles[:, index[c.leader]] + c.offset)
        for c in hand.couplings
    ]
    return np.nanmax(np.abs(errors))


def home_statics(hand, ik, position):
    weight = hand.weight if hand.weight is not None else (0.0, 0.0, -1.0)
    load = Load(np.concatenate([weight, np.zeros(3)]))
    return solve_statics(
        hand, ik.joint_angles, None, position, ik.contact_points, load=load,
        jacobians=ik.jacobians,
    )  # fmt: skip


def paper_urdf_with(extra: str, before: str = "<parallelgrasp") -> str:
    """The paper hand's URDF with ``extra`` put in before the extension element."""
    text = generate_urdf()
    return text.replace(before, extra + before, 1)


def mimic(text: str, follower: str, leader: str, multiplier=1.0, offset=0.0) -> str:
    """URDF text with a ``<mimic>`` added to joint ``follower``."""
    tag = f'<joint name="{follower}" type="revolute">'
    assert tag in text
    element = f'<mimic joint="{leader}" multiplier="{multiplier}" offset="{offset}"/>'
    return text.replace(tag, tag + element, 1)


# --- Romeo's left hand: the URDF's <mimic> tags ------------------------------------------------


@pytest.fixture(scope="module")
def romeo():
    return load_hand("romeo_left")


def test_romeo_reads_its_mimic_couplings_one_coordinate(romeo):
    assert romeo.coordinates.names == ("LHand",) and romeo.coordinate_count == 1
    assert len(romeo.couplings) == 11 and romeo.joint_count == 12
    multipliers = {c.follower: c.multiplier for c in romeo.couplings}
    assert multipliers.pop("LThumb1") == -1.0 and set(multipliers.values()) == {1.0}
    assert {c.leader for c in romeo.couplings} == {"LHand"}  # across fingers
    assert [a.name for a in romeo.actuators] == ["LHand_motor"]  # no motor on a follower


def test_romeo_home_grasp_is_reached_at_one_lhand_value(romeo):
    position, rotation = home(romeo)
    ik = inverse_kinematics(romeo, position, rotation, method="auto")
    assert ik.reachable.all()
    np.testing.assert_allclose(
        ik.joint_angles[0], romeo.coordinates.joint_angles([0.5]), atol=1e-12
    )
    assert follow_error(romeo, ik.joint_angles) <= FOLLOW
    tips = fingertip_positions(romeo, ik.joint_angles)
    assert np.abs(tips - ik.contact_points).max() < 1e-12  # [m]
    # A structure: a pose 1 mm away has no configuration of the one coordinate.
    off = inverse_kinematics(romeo, *home(romeo, [0.001, 0, 0, 0, 0, 0]), method="auto")
    assert not off.reachable.any()


def test_romeo_statics_hold_along_the_coordinate_with_the_couplings_reactions(romeo):
    position, rotation = home(romeo)
    ik = inverse_kinematics(romeo, position, rotation, method="auto")
    result = home_statics(romeo, ik, position)
    assert result.solver == "conic" and result.feasible[0]
    assert result.equilibrium_residual()[0] < 1e-9
    problem = result.problem
    q = problem.components
    wrenches = result.contact_wrenches[..., :q].reshape(1, -1)
    along = problem.joint_residual(wrenches, result.joint_torques)
    assert along.shape == (1, 1) and abs(along[0, 0]) < 1e-9  # E^T (J_h^T lambda - tau) = 0
    per_joint = np.einsum("nji,nj->ni", problem.hand_jacobian, wrenches) - result.joint_torques
    assert np.abs(per_joint).max() > 1e-3  # the rest is carried by the couplings
    assert problem.equality_system()[0].shape == (1, 6 + 1, 3 * 4 + 1)


def test_romeo_info_json_reports_coordinates_motors_and_a_structure(capsys):
    assert main(["info", "--model", "romeo_left", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["coordinates"] == ["LHand"] and out["coordinate_count"] == 1
    assert out["motors"] == 1 and len(out["couplings"]) == 11
    mobility = out["mobility"]
    assert mobility["coordinates"] == 1 and mobility["constraint_columns"] == 7
    assert mobility["grubler"] == 6 - 3 * 4 + 1 and mobility["mobility"] <= 0
    assert mobility["structure"] is True and "structure" in mobility["summary"]
    assert out["feasible"] is True
    assert main(["info", "--model", "romeo_left"]) == 0
    assert "a structure: 1 coordinate(s)" in capsys.readouterr().out


def test_a_hand_without_couplings_is_no_structure(capsys):
    assert main(["info", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["coordinate_count"] == 9 and out["motors"] == 6 and out["couplings"] == []
    assert out["mobility"]["structure"] is False and out["mobility"]["summary"] is None


def test_hands_lists_coordinates_beside_actuators(capsys):
    assert main(["hands", "--json"]) == 0
    entries = {e["name"]: e for e in json.loads(capsys.readouterr().out)}
    assert (entries["romeo_left"]["coordinates"], entries["romeo_left"]["actuators"]) == (1, 1)
    assert entries["allegro"]["coordinates"] == entries["allegro"]["actuators"] == 16


# --- The same mechanics from a sidecar's couplings: ------------------------------------------


def test_sidecar_couplings_give_the_mechanics_of_the_urdf_mimic(romeo, tmp_path):
    source = robot_data_share() / "robots" / "romeo_description" / "urdf" / "romeo.urdf"
    stripped = re.sub(r"<mimic [^>]*/>", "", source.read_text())
    (tmp_path / "romeo_no_mimic.urdf").write_text(stripped)
    document = yaml.safe_load(bundled_sidecar("romeo_left").read_text())
    document["urdf"][0]["file"] = str(tmp_path / "romeo_no_mimic.urdf")
    document["package_dirs"] = [str(robot_data_share().parent)]
    document["couplings"] = [
        {"joint": c.follower, "follows": c.leader, "multiplier": c.multiplier}
        for c in romeo.couplings
    ]
    path = tmp_path / "romeo_sidecar.yaml"
    path.write_text(yaml.safe_dump(document))
    declared = load_hand(path)
    assert not re.search("<mimic", declared.urdf)
    assert declared.coordinates.names == romeo.coordinates.names
    np.testing.assert_array_equal(declared.coordinates.matrix, romeo.coordinates.matrix)
    assert [a.name for a in declared.actuators] == [a.name for a in romeo.actuators]
    position, rotation = home(romeo)
    answers = []
    for hand in (romeo, declared):
        ik = inverse_kinematics(hand, position, rotation, method="auto")
        assert ik.reachable.all() and follow_error(hand, ik.joint_angles) <= FOLLOW
        answers.append((ik.joint_angles, home_statics(hand, ik, position)))
    np.testing.assert_allclose(answers[0][0], answers[1][0], atol=1e-12)
    np.testing.assert_allclose(answers[0][1].efforts, answers[1][1].efforts, atol=1e-9)
    # Declared twice (the URDF's <mimic> and the sidecar): refused, naming both.
    document["urdf"][0]["file"] = str(source)
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(ModelError, match="coupled twice"):
        load_hand(path)


def test_ik_of_a_coupled_finger_solves_in_its_coordinates(tmp_path):
    """The Allegro with each finger's last joint following the one before (a DIP-PIP link):
    three coordinates a finger, solved apart; every answer has the coupled joints follow."""
    document = yaml.safe_load(bundled_sidecar("allegro").read_text())
    last = [f["joints"][3] for f in document["fingers"]]
    before = [f["joints"][2] for f in document["fingers"]]
    document["couplings"] = [
        {"joint": a, "follows": b, "multiplier": 0.8, "offset": 0.1}
        for a, b in zip(last, before, strict=True)
    ]
    path = tmp_path / "allegro_coupled.yaml"
    path.write_text(yaml.safe_dump(document))
    hand = load_hand(path)
    assert hand.coordinate_count == 12 and len(hand.actuators) == 12
    rng = np.random.default_rng(3)
    offsets = rng.uniform(-1, 1, (12, 6)) * [0.01, 0.01, 0.01, 0.1, 0.1, 0.1]
    offsets[0] = 0.0
    ik = inverse_kinematics(hand, *home(hand, offsets), method="auto")
    assert ik.reachable.sum() >= 3
    assert follow_error(hand, ik.joint_angles) <= FOLLOW
    tips = fingertip_positions(hand, np.nan_to_num(ik.joint_angles))
    gaps = np.linalg.norm(tips - ik.contact_points, axis=2)
    assert gaps[ik.finger_status == 0].max() < 1e-9
    with pytest.raises(InvalidInput, match="coupled"):
        inverse_kinematics(hand, *home(hand), method="closed_form")


# --- ROS transmissions ------------------------------------------------------------------------


def _simple(name, joint, actuator, reduction):
    return (
        f'<transmission name="{name}"><type>transmission_interface/SimpleTransmission</type>'
        f'<joint name="{joint}"><hardwareInterface>x</hardwareInterface></joint>'
        f'<actuator name="{actuator}"><mechanicalReduction>{reduction}</mechanicalReduction>'
        "</actuator></transmission>"
    )


def test_simple_transmissions_sharing_an_actuator_couple_positions():
    text = generate_urdf()
    cable = re.search(r'<transmission name="finger1_cable">.*?</transmission>', text, re.S)
    text = text.replace(cable.group(0), _simple("t2", "finger1_joint2", "flex", 2.0)
                        + _simple("t3", "finger1_joint3", "flex", 4.0))  # fmt: skip
    hand = load_urdf(text)
    (coupling,) = hand.couplings
    # ROS: actuator = reduction x joint, so theta_3 = (2 / 4) theta_2.
    assert (coupling.follower, coupling.leader, coupling.multiplier) == (
        "finger1_joint3", "finger1_joint2", 0.5,
    )  # fmt: skip
    flex = next(a for a in hand.actuators if a.name == "flex")
    assert flex.reductions == (2.0,) and hand.joint_names[flex.joint_indices[0]] == "finger1_joint2"
    assert hand.coordinate_count == 8 and len(hand.actuators) == 6


def test_the_paper_hand_cables_stay_tendons():
    hand = load_hand()
    assert hand.couplings == () and hand.coordinate_count == hand.joint_count == 9
    assert sum(a.is_cable for a in hand.actuators) == 3


# --- One cable motor (xacro arg cable_motors) --------------------------------------------------


def test_one_cable_motor_joins_the_three_cables():
    hand = load_hand(None, {"cable_motors": 1, "transmission_ratio": 0.5})
    names = [a.name for a in hand.actuators]
    assert names == [
        "finger1_base_motor",
        "finger2_base_motor",
        "finger3_base_motor",
        "cable_motor",
    ]
    t = hand.coupling_matrix()
    expected = np.zeros((9, 4))
    expected[[0, 3, 6], [0, 1, 2]] = 1.0
    expected[[1, 4, 7], 3], expected[[2, 5, 8], 3] = 1.0, 0.5
    np.testing.assert_array_equal(t, expected)
    assert hand.actuators[3].is_cable and hand.couplings == ()  # a tendon: the joints stay free
    assert generate_urdf(None, {"cable_motors": 3}) == generate_urdf()  # the default, unchanged
    with pytest.raises(InvalidParameter, match="cable_motors"):
        load_hand(None, {"cable_motors": 2})


# --- Refusals ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda t: mimic(
                mimic(t, "finger1_joint3", "finger1_joint2"), "finger1_joint2", "finger1_joint3"
            ),
            "mimic cycle: finger1_joint",
        ),  # fmt: skip
        (lambda t: mimic(t, "finger1_joint3", "no_such_joint"), "'no_such_joint', which does not"),
        (lambda t: mimic(t, "finger1_joint3", "finger1_joint2", 0.0), "non-zero"),
        (
            lambda t: t.replace(
                "transmission_interface/DifferentialTransmission",
                "transmission_interface/FourBarLinkageTransmission",
                1,
            ),
            "type transmission_interface/FourBarLinkageTransmission .*cannot be modelled",
        ),  # fmt: skip
        (
            lambda t: t.replace(
                "<hardwareInterface>", "<saturationUpper>1</saturationUpper><hardwareInterface>", 1
            ),
            "<saturationUpper> cannot be modelled",
        ),  # fmt: skip
        (
            lambda t: mimic(t, "finger1_joint3", "finger1_joint2", -5.0, -1.0),
            "no position within every coupled joint's limits",
        ),  # fmt: skip
    ],
)
def test_bad_couplings_are_refused_in_one_line(tmp_path, capsys, change, message):
    text = change(generate_urdf())
    with pytest.raises(ModelError, match=message):
        load_urdf(text)
    path = tmp_path / "hand.urdf"
    path.write_text(text)
    assert main(["info", "--model", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(message, err[0])


def test_hey5_is_refused_naming_its_reducer(capsys):
    with pytest.raises(ModelError, match="Hey5Reducer .*cannot be modelled"):
        load_hand("hey5")
    assert main(["info", "--model", "hey5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "hand_thumb_abd_trans" in err[0] and "saturation" in err[0]


def test_a_sidecar_coupling_of_an_unknown_joint_is_refused(tmp_path):
    document = yaml.safe_load(bundled_sidecar("trifinger").read_text())
    document["couplings"] = [{"joint": "f0_finger_middle_to_lower_joint", "follows": "nowhere"}]
    path = tmp_path / "t.yaml"
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(ModelError, match=r"key couplings\[0\]: no joint named 'nowhere'"):
        load_hand(path)
    document["couplings"] = [{"joint": "f0_finger_middle_to_lower_joint", "multiplier": 0}]
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(ModelError, match=r"missing key couplings\[0\]\.follows"):
        load_hand(path)


def test_screws_have_a_column_per_independent_coordinate(tmp_path, capsys):
    """The paper's hand with finger 1's joint 3 following its joint 2: eight columns.

    The offset is chosen so that finger 1 (now of two coordinates) reaches its home contact.
    """
    free = load_hand()
    angles = inverse_kinematics(free, *home(free)).joint_angles[0]
    offset = float(angles[2] - 0.5 * angles[1])
    text = mimic(generate_urdf(), "finger1_joint3", "finger1_joint2", 0.5, repr(offset))
    path = tmp_path / "coupled.urdf"
    path.write_text(text)
    hand = load_urdf(text)
    position, rotation = home(hand)
    ik = inverse_kinematics(hand, position, rotation, method="auto")
    assert ik.reachable.all() and follow_error(hand, ik.joint_angles) <= FOLLOW
    pose = [str(v) for v in home_pose(hand)]
    assert main(["screws", "--json", "--model", str(path), "--pose", *pose]) == 0
    out = json.loads(capsys.readouterr().out)
    columns = np.array(out["screws_coordinates"])
    assert columns.shape == (6, 8) and len(out["coordinate_names"]) == 8
    joints = np.array(out["screws_pinocchio"])
    np.testing.assert_allclose(columns[:, 1], joints[:, 1] + 0.5 * joints[:, 2], atol=1e-12)
    result = home_statics(hand, ik, position)
    assert result.solver == "conic" and result.equilibrium_residual()[0] < 1e-9


def test_a_structure_has_no_pose_slice(capsys):
    assert main(["workspace", "orientation", "--model", "romeo_left", "--resolution", "5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "0 DoF" in err[0] and "a structure" in err[0]


def test_info_of_the_one_cable_motor_hand_says_why_it_has_no_statics(capsys):
    assert main(["info", "--set", "cable_motors=1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["motors"] == 4 and out["coordinate_count"] == 9
    assert out["mobility"]["object_dof"] == 6 and "settles" in out["statics_note"]
    assert [a["name"] for a in out["actuators"]][-1] == "cable_motor"
