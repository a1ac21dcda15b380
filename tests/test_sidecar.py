"""Sidecar files: the paper's hand through a sidecar equals its own model; TOML and YAML read
alike; every loading error names the file, the key and what was expected."""

import math

import numpy as np
import pytest
import yaml

from parallelgrasp.cli import main
from parallelgrasp.errors import ModelError
from parallelgrasp.model import default_model_path, load_hand
from parallelgrasp.screws import screw_jacobian
from parallelgrasp.workspace import home_pose

from .builders import paper_hand, paper_sidecar

PI = math.pi


def write(tmp_path, document, name="hand.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(document))
    return path


def test_the_paper_hand_through_a_sidecar_is_the_paper_hand(tmp_path):
    hand = load_hand(write(tmp_path, paper_sidecar()))
    paper = paper_hand()
    np.testing.assert_allclose(hand.contact_points, paper.contact_points, atol=1e-15)
    np.testing.assert_allclose(hand.base_points, paper.base_points, atol=1e-15)
    np.testing.assert_allclose(hand.stiffness, paper.stiffness)
    # The coupling is the URDF's <transmission> elements, mechanicalReduction included.
    np.testing.assert_allclose(hand.coupling_matrix(), paper.coupling_matrix())
    assert [a.is_cable for a in hand.actuators] == [a.is_cable for a in paper.actuators]
    from parallelgrasp.commands.screws import solve_pose

    pose = home_pose(paper)
    rotation = np.eye(3)[None]
    sidecar_ik = solve_pose(hand, pose[None, :3], rotation)
    paper_ik = solve_pose(paper, pose[None, :3], rotation)
    np.testing.assert_allclose(sidecar_ik.joint_angles, paper_ik.joint_angles, atol=1e-10)
    np.testing.assert_allclose(
        screw_jacobian(hand, sidecar_ik.joint_angles, "pinocchio")[0],
        screw_jacobian(paper, paper_ik.joint_angles, "closed_form")[0],
        atol=1e-9,
    )


def test_a_ratio_in_the_xacro_args_reaches_the_transmission(tmp_path):
    sidecar = paper_sidecar(
        urdf=[{"file": str(default_model_path()), "args": {"transmission_ratio": 1.5}}]
    )
    hand = load_hand(write(tmp_path, sidecar))
    assert hand.transmission_ratio == pytest.approx(1.5)


def test_toml_and_yaml_read_alike(tmp_path):
    yaml_hand = load_hand(write(tmp_path, paper_sidecar()))
    lines = [
        'name = "paper_by_sidecar"',
        f'urdf = "{default_model_path()}"',
        "home_pose = [0, 0, 1.15, 0, 0, 0]",
        "[palm]",
        'link = "palm"',
        "[object]",
        'shape = "cylinder"',
        "size = [0.75, 0.08]",
        f"contacts = {paper_sidecar()['object']['contacts']}",
    ]
    for finger in paper_sidecar()["fingers"]:
        lines += ["[[fingers]]"] + [
            f"{key} = {value!r}".replace("'", '"') for key, value in finger.items()
        ]
    path = tmp_path / "hand.toml"
    path.write_text("\n".join(lines) + "\n")
    toml_hand = load_hand(path)
    np.testing.assert_allclose(toml_hand.contact_points, yaml_hand.contact_points)
    assert toml_hand.joint_names == yaml_hand.joint_names


def _fingers_with(**change):
    fingers = paper_sidecar()["fingers"]
    fingers[1] = {**fingers[1], **change}
    return fingers


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"home_pose": [0, 0, 1]}, r"key home_pose: expected a list of 6 numbers"),
        ({"palm": {"link": "wrist"}}, r"key palm.link: no link named 'wrist'"),
        ({"palm": {"lnk": "palm"}}, r"unknown key palm.lnk \(expected one of: link, xyz, rpy\)"),
        ({"fingres": []}, r"unknown key fingres"),
        ({"fingers": _fingers_with(tip="nowhere")}, r"key fingers\[1\].tip: no link named"),
        (
            {"fingers": _fingers_with(joints=["finger2_joint1", "finger2_joint2", "bogus"])},
            r"fingers\[1\].joints: no joint named 'bogus'",
        ),
        (
            {"fingers": _fingers_with(joints=["finger2_joint1"])},
            r"fingers\[1\].joints: expected 2 to 4 joints",
        ),
        ({"fingers": _fingers_with(radius=-1)}, r"fingers\[1\].radius: expected a number >= 0"),
        (
            {"fingers": _fingers_with(ik_seed=[0, 1])},
            r"fingers\[1\].ik_seed: expected a list of 3 numbers",
        ),
        (
            {"object": {"shape": "torus", "size": [1], "contacts": []}},
            r"key object.shape: expected one of box, sphere, cylinder",
        ),
        (
            {
                "object": {
                    "shape": "sphere",
                    "size": [0.75],
                    "contacts": [[0.375, 0, 0]] * 2 + [[0.1, 0, 0]],
                }
            },
            r"object.contacts\[2\]: expected a point on the sphere",
        ),
        (
            {
                "object": {
                    "shape": "box",
                    "size": [1, 1, 1],
                    "contacts": [[0.5, 0.5, 0], [-0.5, 0, 0], [0, 0.5, 0]],
                }
            },
            r"object.contacts\[0\]: expected a point inside one face of the box \(this one is "
            r"on an edge",
        ),
        (
            {
                "object": {
                    "shape": "box",
                    "size": [1, 1, 1],
                    "contacts": [[0.5, 0.2, 0], [-0.2, 0, 0], [0, 0.5, 0]],
                }
            },
            r"object.contacts\[1\]: expected a point on the surface of the box \(this one is "
            r"inside",
        ),
        (
            {
                "object": {
                    "shape": "box",
                    "size": [1, 1, 1],
                    "contacts": [[0.5, 0.5, 0], [-0.5, 0, 0], [0, 0.5, 0]],
                    "normals": [[1, 1, 0], None, None],
                }
            },
            r"object.normals\[0\]: .*|object.contacts\[0\]: expected a stated normal pointing "
            r"into the object",
        ),
        ({"contact": {"friction": -1}}, r"key contact.friction: expected a positive number"),
        ({"contact": {"model": "soft"}}, r"contact.torsional_friction: expected a positive length"),
        ({"transmission": "gears"}, r"key transmission: expected 'urdf', 'direct' or a list"),
        (
            {"transmission": [{"joints": {"finger1_joint2": 0}}]},
            r"transmission\[0\].joints: expected non-zero",
        ),
        ({"transmission": [{"joints": {"nope": 1}}]}, r"transmission motor1: unknown joint 'nope'"),
        (
            {"springs": [{"joints": ["finger1_joint2"], "stiffness": "stiff"}]},
            r"springs\[0\].stiffness: expected a number",
        ),
        ({"urdf": "missing.urdf"}, r"key urdf: file not found"),
        ({"urdf": "package://nowhere/a.urdf"}, r"key urdf: unknown package 'nowhere'"),
    ],
)
def test_loading_errors_name_the_file_key_and_expectation(tmp_path, changes, message):
    path = write(tmp_path, paper_sidecar(**changes))
    with pytest.raises(ModelError, match=message) as info:
        load_hand(path)
    assert str(path) in str(info.value)


def test_malformed_files_and_missing_keys(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("fingers: [\n")
    with pytest.raises(ModelError, match="malformed YAML"):
        load_hand(bad)
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("fingers = [\n")
    with pytest.raises(ModelError, match="malformed TOML"):
        load_hand(bad_toml)
    document = paper_sidecar()
    del document["object"]
    with pytest.raises(ModelError, match="missing key object"):
        load_hand(write(tmp_path, document))
    with pytest.raises(ModelError, match="file not found"):
        load_hand(tmp_path / "absent.yaml")


def test_every_command_takes_a_sidecar(tmp_path, capsys):
    path = str(write(tmp_path, paper_sidecar()))
    assert main(["info", "--model", path]) == 0
    assert "paper_by_sidecar" in capsys.readouterr().out
    assert main(["statics", "--model", path, "--pose", "0", "0", "1.15", "0", "0", "0"]) == 0
    assert "feasible: True" in capsys.readouterr().out
    assert main(["workspace", "orientation", "--model", path, "--resolution", "5"]) == 0
    assert main(["model", "--model", path]) == 2  # expands xacro files only
    assert "xacro" in capsys.readouterr().err
