"""Hand models: xacro parameters, URDF, the extension element, Pinocchio and yourdfpy."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from parallelgrasp.errors import InvalidParameter, ModelError, UnknownParameter
from parallelgrasp.kinematics import fingertip_positions, inverse_kinematics, urs_geometry
from parallelgrasp.model import (
    default_model_path,
    generate_urdf,
    load_hand,
    load_urdf,
    load_with_yourdfpy,
    xacro_parameters,
)

from .builders import paper_hand, variant_hand, workspace_poses

VARIANTS = [
    {},
    {"finger_count": 4, "palm_diameter": 2.4, "distal_length": 0.8},
    {"finger_count": 5, "proximal_length": 1.2},
]


def test_paper_hand_is_read_from_the_model():
    hand = paper_hand()
    assert hand.finger_count == 3 and hand.joint_count == 9 and hand.joints_per_finger == 3
    assert hand.joint_names[:3] == ("finger1_joint1", "finger1_joint2", "finger1_joint3")
    assert hand.friction == pytest.approx(0.7)
    np.testing.assert_allclose(hand.lower, np.tile([-2 * np.pi, 0.0, 0.0], 3))
    np.testing.assert_allclose(hand.upper, np.tile([2 * np.pi, np.pi, np.pi], 3))
    np.testing.assert_allclose(hand.stiffness, np.tile([0.0, 0.5, 2.0], 3))
    np.testing.assert_allclose(hand.rest_angles, 0.0)
    azimuths = 2 * np.pi * np.arange(3) / 3
    ring = np.column_stack([np.cos(azimuths), np.sin(azimuths), np.zeros(3)])
    np.testing.assert_allclose(hand.base_points, 1.0 * ring, atol=1e-12)
    np.testing.assert_allclose(hand.contact_points, 0.375 * ring, atol=1e-12)
    geometry = urs_geometry(hand)
    np.testing.assert_allclose(geometry.proximal, 1.0)
    np.testing.assert_allclose(geometry.distal, 0.667)


def test_cable_coupling_comes_from_the_transmissions():
    hand = variant_hand(transmission_ratio=1.5)
    coupling = hand.coupling_matrix()
    assert coupling.shape == (9, 6)
    assert hand.transmission_ratio == pytest.approx(1.5)
    names = [a.name for a in hand.actuators]
    assert names[:2] == ["finger1_base_motor", "finger1_cable_motor"]
    np.testing.assert_allclose(coupling[:3, :2], [[1, 0], [0, 1], [0, 1.5]])
    assert [a.is_cable for a in hand.actuators] == [False, True] * 3
    np.testing.assert_allclose(hand.coupling_matrix(2.0)[:3, 1], [0, 1, 2])


@pytest.mark.parametrize("params", VARIANTS)
def test_variants_follow_their_parameters(params):
    hand = variant_hand(**params)
    n = params.get("finger_count", 3)
    assert hand.finger_count == n and hand.joint_count == 3 * n
    azimuths = 2 * np.pi * np.arange(n) / n
    ring = np.column_stack([np.cos(azimuths), np.sin(azimuths), np.zeros(n)])
    palm = params.get("palm_diameter", 2.0)
    np.testing.assert_allclose(hand.base_points, 0.5 * palm * ring, atol=1e-12)
    np.testing.assert_allclose(hand.contact_points, 0.375 * ring, atol=1e-12)
    geometry = urs_geometry(hand)
    np.testing.assert_allclose(geometry.proximal, params.get("proximal_length", 1.0))
    np.testing.assert_allclose(geometry.distal, params.get("distal_length", 0.667))
    assert dict(hand.parameters) == {k: str(v) for k, v in params.items()}


def replace_in_element(text, marker, old, new):
    """Replace the first ``old`` after ``marker`` in ``text``."""
    start = text.index(old, text.index(marker))
    return text[:start] + new + text[start + len(old) :]


def test_the_urdf_is_the_single_source_of_truth():
    urdf = generate_urdf()
    edited = urdf.replace('friction="0.7"', 'friction="0.4"').replace(
        'stiffness="2"', 'stiffness="3"'
    )
    edited = replace_in_element(
        edited, 'name="object_contact2_joint"', 'xyz="', 'xyz="0.1 0.2 0.3" old="'
    )
    edited = replace_in_element(
        edited,
        '<joint name="finger1_joint3">',
        "<mechanicalReduction>1</mechanicalReduction>",
        "<mechanicalReduction>2.5</mechanicalReduction>",
    )
    hand = load_urdf(edited)
    assert hand.friction == pytest.approx(0.4)
    np.testing.assert_allclose(hand.stiffness, np.tile([0.0, 0.5, 3.0], 3))
    np.testing.assert_allclose(hand.contact_points[1], [0.1, 0.2, 0.3], atol=1e-12)
    np.testing.assert_allclose(hand.contact_points[0], paper_hand().contact_points[0])
    np.testing.assert_allclose(hand.coupling_matrix()[:3, 1], [0, 1, 2.5])
    assert hand.transmission_ratio == pytest.approx(2.5)


def test_sources_xacro_urdf_file_and_text_give_the_same_hand(tmp_path):
    urdf = generate_urdf(params={"palm_diameter": 2.4})
    path = tmp_path / "hand.urdf"
    path.write_text(urdf)
    from_xacro = load_hand(default_model_path(), {"palm_diameter": 2.4})
    from_file = load_hand(path)
    from_text = load_hand(urdf)
    for hand in (from_file, from_text):
        np.testing.assert_allclose(hand.base_points, from_xacro.base_points)
        np.testing.assert_allclose(hand.contact_points, from_xacro.contact_points)
        assert hand.joint_names == from_xacro.joint_names
    assert from_file.source == str(path) and from_text.source == "<urdf text>"


def test_xacro_parameters_are_declared_in_the_model():
    names = {p.name for p in xacro_parameters(default_model_path())}
    required = {
        "finger_count", "palm_diameter", "object_diameter", "proximal_length", "distal_length",
        "joint1_lower", "joint1_upper", "joint2_lower", "joint2_upper", "joint3_lower",
        "joint3_upper", "transmission_ratio", "friction",
    }  # fmt: skip
    required |= {f"joint{j}_{kind}" for j in (1, 2, 3) for kind in ("stiffness", "rest_angle")}
    assert required <= names


@pytest.mark.parametrize("params", VARIANTS)
def test_yourdfpy_loads_the_model_and_agrees_on_the_fingertips(params):
    hand = variant_hand(**params)
    robot = load_with_yourdfpy(hand.urdf)
    assert set(hand.joint_names) <= set(robot.actuated_joint_names)
    rng = np.random.default_rng(41)
    angles = rng.uniform(-2.0, 2.0, (20, hand.joint_count))
    pinocchio_tips = fingertip_positions(hand, angles)
    for sample, expected in zip(angles, pinocchio_tips, strict=True):
        robot.update_cfg(dict(zip(hand.joint_names, sample, strict=True)))
        tips = [robot.get_transform(f.tip_frame, "palm")[:3, 3] for f in hand.fingers]
        np.testing.assert_allclose(tips, expected, atol=1e-12)


def test_yourdfpy_fingertips_land_on_the_contacts_of_ik_solutions():
    hand = variant_hand(finger_count=4, palm_diameter=2.4, distal_length=0.8)
    positions, rotations = workspace_poses(hand, 30, seed=42)
    ik = inverse_kinematics(hand, positions, rotations)
    robot = load_with_yourdfpy(hand.urdf)
    contacts = positions[:, None] + np.einsum("nij,kj->nki", rotations, hand.contact_points)
    for sample, expected in zip(ik.joint_angles, contacts, strict=True):
        robot.update_cfg(dict(zip(hand.joint_names, sample, strict=True)))
        tips = [robot.get_transform(f.tip_frame, "palm")[:3, 3] for f in hand.fingers]
        np.testing.assert_allclose(tips, expected, atol=1e-12)


def test_unknown_parameter_lists_the_known_ones():
    with pytest.raises(UnknownParameter, match="unknown parameter 'palm_size'") as info:
        load_hand(params={"palm_size": 2})
    assert info.value.name == "palm_size"
    assert "palm_diameter" in info.value.known and "finger_count" in info.value.known
    assert "palm_diameter" in str(info.value)


@pytest.mark.parametrize(
    ("params", "name", "reason"),
    [
        ({"palm_diameter": "wide"}, "palm_diameter", "not a number"),
        ({"friction": "nan"}, "friction", "not finite"),
        ({"proximal_length": -1}, "proximal_length", "a length must be positive"),
        ({"distal_length": 0}, "distal_length", "a length must be positive"),
        ({"object_diameter": 2.5}, "object_diameter", r"wider than the palm \(2\)"),
        ({"palm_diameter": 0.5}, "object_diameter", r"wider than the palm \(0.5\)"),
        ({"finger_count": 2}, "finger_count", "need an integer >= 3"),
        ({"finger_count": 3.5}, "finger_count", "need an integer >= 3"),
        ({"joint2_stiffness": -0.5}, "joint2_stiffness", "a stiffness must be >= 0"),
        ({"transmission_ratio": 0}, "transmission_ratio", "must be positive"),
        ({"joint2_rest_angle": 4}, "joint2_rest_angle", r"outside the joint limits \[0, 3.14"),
        ({"joint1_rest_angle": -7}, "joint1_rest_angle", "outside the joint limits"),
        ({"joint3_lower": 3.5}, "joint3_lower", "not below upper"),
        ({"palm_color": "1 1 1"}, "palm_color", "four numbers"),
    ],
)
def test_impossible_values_are_rejected(params, name, reason):
    with pytest.raises(InvalidParameter, match=reason) as info:
        load_hand(params=params)
    assert info.value.name == name


def test_missing_model_file(tmp_path):
    for path in (tmp_path / "nowhere.urdf", tmp_path / "nowhere.urdf.xacro"):
        with pytest.raises(ModelError, match="file not found") as info:
            load_hand(path)
        assert info.value.path == str(path)


def test_malformed_urdf_carries_the_parsers_reason(tmp_path):
    urdf = generate_urdf().replace(
        '<parent link="finger2_base"/>', '<parent link="finger2_nowhere"/>', 1
    )
    path = tmp_path / "broken.urdf"
    path.write_text(urdf)
    with pytest.raises(ModelError, match=r"parent link \[finger2_nowhere\].*not found") as info:
        load_hand(path)
    assert info.value.path == str(path)
    duplicate = generate_urdf().replace(
        '<link name="finger1_tip"/>', '<link name="finger1_tip"/><link name="finger1_tip"/>', 1
    )
    with pytest.raises(ModelError, match="link 'finger1_tip' is not unique"):
        load_hand(duplicate)


def test_malformed_xml_and_xacro_are_model_errors(tmp_path):
    with pytest.raises(ModelError, match="malformed XML"):
        load_hand("<robot name='x'><link></robot>")
    broken = tmp_path / "broken.urdf.xacro"
    broken.write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="a">')
    with pytest.raises(ModelError, match="malformed XML"):
        load_hand(broken)
    undefined = tmp_path / "undefined.urdf.xacro"
    undefined.write_text(
        '<robot name="u" xmlns:xacro="http://www.ros.org/wiki/xacro">'
        '<link name="$(arg nothing)"/></robot>'
    )
    with pytest.raises(ModelError, match="xacro"):
        load_hand(undefined)


def without(urdf, path, name=None):
    """The URDF with the elements at ``path`` (optionally only the one named ``name``) removed."""
    root = ET.fromstring(urdf)
    for parent in root.iter():
        for child in list(parent):
            if child in root.findall(path) and name in (None, child.get("name")):
                parent.remove(child)
    return ET.tostring(root, encoding="unicode")


def test_urdf_without_the_extension_or_with_too_few_fingers():
    urdf = generate_urdf()
    with pytest.raises(ModelError, match="no <parallelgrasp> element"):
        load_urdf(without(urdf, "parallelgrasp"))
    with pytest.raises(ModelError, match="2 fingers declared; a grasp needs at least 3"):
        load_urdf(without(urdf, "parallelgrasp/finger", "finger3"))
    assert load_urdf(without(urdf, "parallelgrasp/spring")).stiffness.max() == 0.0


def test_inconsistent_extension_is_rejected():
    urdf = generate_urdf()
    with pytest.raises(ModelError, match="no frame named 'finger9_tip'"):
        load_urdf(urdf.replace('tip_frame="finger1_tip"', 'tip_frame="finger9_tip"'))
    with pytest.raises(ModelError, match="spring on unknown finger joint"):
        load_urdf(urdf.replace('<spring joint="finger1_joint2"', '<spring joint="palm_joint"'))
    spring = urdf.index('<spring joint="finger1_joint2"')
    rest = urdf.index('rest_angle="0"', spring)
    with pytest.raises(ModelError, match="rest angle -1 of finger1_joint2 is outside"):
        load_urdf(urdf[:rest] + 'rest_angle="-1"' + urdf[rest + len('rest_angle="0"') :])


@pytest.mark.parametrize(
    "old, new, pattern",
    [
        ('joints="finger2_joint1 ', 'joints="finger2_jointX ', "finger finger2: no joint named"),
        ('ik_seed="0.0 ', 'ik_seed="a ', "ik_seed: expected numbers, got 'a 2.0 1.2'"),
        ('ik_seed="0.0 ', 'ik_seed="0 0.0 ', "ik_seed, ik_lower, ik_upper need one value a joint"),
        ('stiffness="0.5"', 'stiffness="soft"', "stiffness: expected numbers, got 'soft'"),
        ('<joint name="finger1_joint3">\n', '<joint name="palm">\n', "unknown joint 'palm'"),
        ("<mechanicalReduction>1<", "<mechanicalReduction>one<", "mechanicalReduction: expected"),
        ('<joint name="finger1_joint1">', '<joint name="finger1_joint2">', "driven by two"),
        ('object_joint="object_joint"', 'object_joint="lid"', "object_joint 'lid' is not a joint"),
        ('friction="0.7"', 'friction="0"', "friction must be positive, got 0.0"),
        ('friction="0.7"', 'friction="high"', "friction: expected numbers, got 'high'"),
    ],
)
def test_every_declaration_error_names_what_is_wrong(old, new, pattern):
    urdf = generate_urdf()
    assert old in urdf
    with pytest.raises(ModelError, match=pattern) as info:
        load_urdf(urdf.replace(old, new, 1), "hand.urdf")
    assert info.value.path == "hand.urdf"


def test_the_declaration_is_read_into_plain_data_before_the_model_is_built():
    from parallelgrasp.model.extension import parse_urdf, read_declaration

    root, ext = parse_urdf(generate_urdf(params={"transmission_ratio": "0.5"}), "paper")
    declaration = read_declaration(root, ext, "paper")
    assert [f.name for f in declaration.fingers] == ["finger1", "finger2", "finger3"]
    assert declaration.fingers[0].joint_names == tuple(f"finger1_joint{j}" for j in (1, 2, 3))
    assert {s.joint: s.stiffness for s in declaration.springs}["finger2_joint3"] == 2.0
    cables = [t for t in declaration.transmissions if len(t.joints) == 2]
    assert [t.joints for t in cables][0] == ("finger1_joint2", "finger1_joint3")
    assert cables[0].reductions[1] / cables[0].reductions[0] == pytest.approx(0.5)
    assert (declaration.object_joint, declaration.friction) == ("object_joint", 0.7)


def test_xacro_parameters_need_a_xacro_source(tmp_path):
    path = tmp_path / "hand.urdf"
    path.write_text(generate_urdf())
    with pytest.raises(ModelError, match="xacro parameters need a xacro source"):
        load_hand(path, {"palm_diameter": 2.4})
    with pytest.raises(ModelError, match="xacro parameters need a xacro source"):
        load_hand(generate_urdf(), {"palm_diameter": 2.4})
