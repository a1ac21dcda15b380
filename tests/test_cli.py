"""Command line: outputs of every command and one-line errors with exit status 2."""

import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from parallelgrasp.cli import build_parser, main
from parallelgrasp.kinematics import METHODS, rotation_matrices, urs_geometry
from parallelgrasp.model import generate_urdf, load_hand, load_with_yourdfpy

from .builders import paper_hand

HOME = ["--pose", "0", "0", "1.15", "0", "0", "0"]
SCREWS_KEYS = {
    "joint_names", "joint_angles", "contact_points", "screws_pinocchio", "screws_closed_form",
    "max_abs_difference", "screws_coordinates", "coordinate_names",
}  # fmt: skip
STATICS_KEYS = {
    "actuation_torques", "joint_torques", "fingertip_forces", "normal_forces",
    "tangential_forces", "cable_tension_positive", "in_friction_cone", "feasible",
    "equilibrium_residual", "det_Ja",
}  # fmt: skip
WORKSPACE_KEYS = {
    "slice", "grid_shape", "sample_count", "kinematic_count", "feasible_count",
    "feasible_percent", "singular_count", "max_actuation_torque", "parameters", "seconds",
    "limit_blocked_count", "contact_model", "actuation", "torsional_friction", "load",
    "load_point", "torque_limit", "solver",
}  # fmt: skip


def run(capfd, *argv):
    """Run the command line in process; returns (status, stdout, stderr) at the fd level."""
    status = main(list(argv))
    out, err = capfd.readouterr()
    return status, out, err


def run_json(capfd, *argv):
    status, out, err = run(capfd, *argv, "--json")
    assert status == 0 and err == ""
    return json.loads(out)


def test_model_writes_a_variant_that_both_parsers_load(capfd, tmp_path):
    target = tmp_path / "hand.urdf"
    command = "model --set palm_diameter=2.4 --set distal_length=0.8 -o".split()
    status, out, err = run(capfd, *command, str(target))
    assert status == 0 and err == ""
    assert out.strip() == f"wrote {target}: 3 fingers, 9 joints"
    hand = load_hand(target)
    np.testing.assert_allclose(np.linalg.norm(hand.base_points, axis=1), 1.2)
    np.testing.assert_allclose(urs_geometry(hand).distal, 0.8)
    robot = load_with_yourdfpy(target.read_text())
    assert set(hand.joint_names) <= set(robot.actuated_joint_names)
    assert not list(tmp_path.glob(".hand.urdf.*"))  # the temporary file was renamed


def test_model_without_output_prints_the_urdf(capfd):
    status, out, err = run(capfd, "model", "--set", "finger_count=4")
    assert status == 0 and err == ""
    assert out == generate_urdf(params={"finger_count": "4"})
    root = ET.fromstring(out)
    assert len(root.find("parallelgrasp").findall("finger")) == 4


def test_every_method_option_offers_the_kinematics_vocabulary():
    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    offering = {
        name
        for name, command in commands.items()
        for action in command._actions
        if action.dest == "method" and tuple(action.choices) == METHODS
    }
    assert offering == {
        "statics",
        "stiffness",
        "simulate",
        "workspace",
        "explore",
        "indices",
        "view",
        "synthesize",
        "forward",
        "settle",
        "manipulate",
    }


def test_screws_json_has_exactly_the_documented_keys(capfd):
    out = run_json(capfd, "screws", *HOME)
    assert set(out) == SCREWS_KEYS
    hand = paper_hand()
    assert out["joint_names"] == list(hand.joint_names)
    angles = np.array(out["joint_angles"])
    assert angles.shape == (3, 3)
    np.testing.assert_allclose(
        out["contact_points"], hand.contact_points + [0, 0, 1.15], atol=1e-12
    )
    pinocchio, closed = np.array(out["screws_pinocchio"]), np.array(out["screws_closed_form"])
    assert pinocchio.shape == closed.shape == (6, 9)
    assert out["max_abs_difference"] == pytest.approx(np.abs(pinocchio - closed).max())
    assert out["max_abs_difference"] < 1e-9


def test_screws_take_a_rotation_matrix_as_well_as_angles(capfd):
    pose = ["0.05", "-0.1", "1.0", "0.2", "-0.3", "0.25"]
    by_angles = run_json(capfd, "screws", "--pose", *pose)
    rotation = rotation_matrices([0.2], [-0.3], [0.25])[0]
    by_matrix = run_json(
        capfd,
        "screws",
        "--position",
        *pose[:3],
        "--rotation",
        *(repr(float(v)) for v in rotation.ravel()),
    )
    np.testing.assert_allclose(
        by_matrix["screws_pinocchio"], by_angles["screws_pinocchio"], atol=1e-12
    )


def test_screws_of_a_variant_and_the_readable_table(capfd):
    out = run_json(capfd, "screws", *HOME, "--set", "finger_count=5", "--set", "palm_diameter=2.2")
    assert len(out["joint_names"]) == 15 and np.array(out["screws_pinocchio"]).shape == (6, 15)
    assert out["max_abs_difference"] < 1e-9
    status, text, _ = run(capfd, "screws", *HOME)
    assert status == 0
    assert "J^T in closed form, eq. (12)" in text and "max |Pinocchio - closed form|" in text
    assert text.count("\nfx ") == 2


def test_statics_json(capfd):
    out = run_json(capfd, "statics", *HOME)
    assert STATICS_KEYS <= set(out)
    assert np.array(out["actuation_torques"]).shape == (3, 2)
    assert np.array(out["fingertip_forces"]).shape == (3, 3)
    assert out["equilibrium_residual"] < 1e-9
    assert out["parameters"]["load_point"] == "object"
    assert "force at the object centre" in out["load_description"]
    assert out["parameters"]["K2"] == 0.5 and out["parameters"]["K3"] == 2.0
    assert out["feasible"] is True  # the symmetric home grasp holds the weight
    palm = run_json(capfd, "statics", *HOME, "--load-point", "palm", "--K3", "3")
    assert palm["parameters"]["load_point"] == "palm"
    assert "about the palm origin" in palm["load_description"]
    assert palm["parameters"]["K3"] == 3.0
    assert palm["actuation_torques"] != out["actuation_torques"]


def test_singular_statics_reach_json_without_nan(capfd):
    status, out, err = run(capfd, "statics", "--pose", "-0.625", "0", "0", "0", "0", "0", "--json")
    assert status == 0 and err == ""
    assert "NaN" not in out and "Infinity" not in out
    result = json.loads(out)
    assert result["singular"] is True and result["feasible"] is False
    assert result["actuation_torques"] == [[None, None]] * 3
    status, text, _ = run(capfd, "statics", "--pose", "-0.625", "0", "0", "0", "0", "0")
    assert "singular configuration" in text


def test_workspace_json_and_saved_arrays(capfd, tmp_path):
    target = tmp_path / "map.npz"
    command = "workspace position --resolution 5 --box -0.75 -0.5 -0.1 0.1 0 0.1 --save"
    out = run_json(capfd, *command.split(), str(target))
    assert set(out) == WORKSPACE_KEYS
    assert out["grid_shape"] == [5, 5, 5] and out["sample_count"] == 125
    assert out["singular_count"] >= 1  # the box holds the singular pose (-0.625, 0, 0)
    assert out["parameters"]["load_point"] == "object"
    saved = np.load(target)
    assert saved["kinematic"].sum() == out["kinematic_count"]
    assert saved["feasible"].sum() == out["feasible_count"]
    assert not np.any(saved["feasible"] & saved["singular"])


def test_workspace_text_and_info(capfd):
    status, text, _ = run(capfd, "workspace", "orientation", "--resolution", "11")
    assert status == 0 and "orientation slice, grid 11x11" in text
    status, text, _ = run(capfd, "info")
    assert status == 0 and "screw Jacobian J^T" in text and "3 fingers x 3 joints" in text


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


ERRORS = [
    (["model", "--set", "palm_size=2"], r"unknown parameter 'palm_size'; known .*palm_diameter"),
    (["model", "--set", "palm_diameter=abc"], "'abc' for palm_diameter: not a number"),
    (["model", "--set", "proximal_length=-1"], "a length must be positive"),
    (["model", "--set", "object_diameter=3"], r"wider than the palm \(2\)"),
    (["model", "--set", "finger_count=2"], "need an integer >= 3"),
    (["model", "--set", "joint2_rest_angle=4"], "outside the joint limits"),
    (["model", "--set", "palm_diameter"], "expected NAME=VALUE"),
    (["screws", *HOME, "--model", "{missing}"], "file not found"),
    (["screws", *HOME, "--model", "{broken}"], r"parent link \[nowhere\] of joint"),
    (["screws", *HOME, "--model", "{garbled}"], "malformed XML: mismatched tag"),
    (["screws", "--pose", "nan", "0", "1", "0", "0", "0"], "NaN or infinite"),
    (["screws", "--pose", "0", "0", "1", "0", "inf", "0"], "NaN or infinite"),
    ("screws --position 0 0 1 --rotation 1 0 0 0 1 0 0 0 2".split(), "not a proper rotation"),
    # A reflection: orthonormal, determinant -1.
    ("screws --position 0 0 1 --rotation 0 1 0 1 0 0 0 0 1".split(), "not a proper rotation"),
    (["screws", "--pose", "1.2", "0", "1", "0", "0", "0"], r"workspace: finger2 .*finger3 "),
    (["screws", "--pose", "0", "0", "5", "0", "0", "0"], "finger1 out of reach"),
    (["screws", "--pose", "0", "0", "1"], "expected 6 arguments"),
    (["statics", *HOME, "--K2", "-1"], "a stiffness must be >= 0"),
    (["statics", *HOME, "--mu", "0"], "a friction coefficient must be positive"),
    (["statics", *HOME, "--mu", "-0.5"], "a friction coefficient must be positive"),
    (["statics", *HOME, "--ratio", "0"], "a transmission ratio must be positive"),
    (["statics", *HOME, "--delta2", "-0.5"], r"delta2: outside the joint limits \[0, 3.14159\]"),
    (["statics", *HOME, "--delta3", "4"], "delta3: outside the joint limits"),
    (["statics", *HOME, "--load", "0", "0", "nan", "0", "0", "0"], "load: contains NaN"),
    (["workspace", "orientation", "--resolution", "1"], "need an integer >= 2"),
    (["workspace", "orientation", "--resolution", "2.5"], "--resolution: expected an integer"),
    (["workspace", "position", "--box", "0", "1", "0", "1", "1", "1"], "box z: empty range"),
    (["workspace", "orientation", "--pitch-range", "1", "0"], "pitch range: empty range"),
    (["workspace", "orientation", "--roll-range", "0", "0"], "roll range: empty range"),
    (["workspace", "orientation", "--K3", "-2"], "a stiffness must be >= 0"),
    (
        ["workspace", "position", "--resolution", "3", "--load", "inf", "0", "0", "0", "0", "0"],
        "NaN or infinite",
    ),
    (["workspace", "orientation", "--resolution", "3", "--save", "{tmp}/map.txt"], "a .npz"),
    (["bogus"], "invalid choice: 'bogus'"),
]


@pytest.mark.parametrize(("argv", "pattern"), ERRORS)
def test_bad_input_gives_one_line_and_status_2(capfd, tmp_path, argv, pattern):
    files = {
        "missing": str(tmp_path / "missing.urdf"),
        "broken": write(
            tmp_path,
            "broken.urdf",
            generate_urdf().replace('<parent link="finger2_base"/>', '<parent link="nowhere"/>'),
        ),
        "garbled": write(tmp_path, "garbled.urdf", '<robot name="x"><link name="a"></robot>'),
        "tmp": str(tmp_path),
    }
    argv = [a.format(**files) for a in argv]
    status, out, err = run(capfd, *argv)
    assert status == 2
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err  # nothing else reaches stderr, not even from C code
    assert lines[0].startswith("parallelgrasp: error: ")
    assert re.search(pattern, lines[0]), lines[0]


def test_unreachable_pose_names_the_fingers_that_cannot_reach(capfd):
    status, _, err = run(capfd, "screws", "--pose", "1.2", "0", "1", "0", "0", "0")
    assert status == 2
    assert "finger1" not in err  # finger 1 reaches; 2 and 3 do not
    assert "finger2 out of reach" in err and "finger3 out of reach" in err


@pytest.mark.parametrize(
    ("argv", "pattern"),
    [
        (["screws", "--pose", "0", "0", "nan", "0", "0", "0", "--json"], "NaN or infinite"),
        (["screws", *HOME, "--model", "{broken}"], r"parent link \[nowhere\]"),
    ],
)
def test_the_installed_entry_point_exits_2_without_a_traceback(tmp_path, argv, pattern):
    broken = write(
        tmp_path,
        "broken.urdf",
        generate_urdf().replace('<parent link="finger2_base"/>', '<parent link="nowhere"/>'),
    )
    source = Path(__file__).resolve().parents[1] / "src"
    environment = {**os.environ, "PYTHONPATH": str(source)}
    completed = subprocess.run(
        [sys.executable, "-m", "parallelgrasp", *(a.format(broken=broken) for a in argv)],
        capture_output=True,
        text=True,
        env=environment,
        timeout=120,
        check=False,
    )
    assert completed.returncode == 2
    assert completed.stdout == ""
    lines = completed.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in completed.stderr
    assert lines[0].startswith("parallelgrasp: error: ")
    assert re.search(pattern, lines[0])
