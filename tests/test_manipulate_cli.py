"""``forward`` and ``manipulate`` on the command line: JSON keys, CSV round trip, errors."""

import io
import json
import re

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.manipulation import evaluate_path
from parallelgrasp.viewer import GraspViewer
from parallelgrasp.viewer.chromium import page_dom

from .builders import paper_hand
from .needs import needs_chromium

HOME = ["0", "0", "1.15", "0", "0", "0"]
GOAL = ["0.05", "0.02", "1.1", "0.1", "0.2", "-0.1"]
FORWARD_KEYS = {"position", "rotation", "pose", "joint_angles", "loop_residual", "feasible"}
MANIPULATE_KEYS = {"poses", "actuator_positions", "actuator_efforts", "feasible", "reached"}


def run(capfd, *argv):
    status = main(list(argv))
    out, err = capfd.readouterr()
    return status, out, err


def test_forward_json(capfd):
    pose = np.array([float(v) for v in GOAL])
    s = evaluate_path(paper_hand(), pose[None]).actuator_positions[0]
    status, out, err = run(capfd, "forward", "--actuators", *(repr(float(v)) for v in s), "--json")
    assert status == 0 and err == ""
    data = json.loads(out)
    assert FORWARD_KEYS <= set(data)
    assert np.array(data["position"]).shape == (3,) and np.array(data["rotation"]).shape == (3, 3)
    np.testing.assert_allclose(data["pose"], pose, atol=1e-10)
    assert len(data["joint_angles"]) == 9 and data["loop_residual"] < 1e-10
    assert data["feasible"] is True and data["statics"]["equilibrium_residual"] < 1e-9


def test_manipulate_json_csv_and_playback(capfd, tmp_path):
    csv = tmp_path / "path.csv"
    argv = ["manipulate", "--from", *HOME, "--to", *GOAL, "--steps", "20", "--out", str(csv)]
    status, out, err = run(capfd, *argv, "--json")
    assert status == 0 and err == ""
    data = json.loads(out)
    assert MANIPULATE_KEYS <= set(data)
    assert np.array(data["poses"]).shape == (21, 6)
    assert np.array(data["actuator_positions"]).shape == (21, 6)
    assert np.array(data["actuator_efforts"]).shape == (21, 6)
    assert data["feasible"] == [True] * 21 and data["reached"] is True
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:7] == ["step", "px", "py", "pz", "yaw", "pitch", "roll"]
    assert "finger2_cable_motor_position" in header and "finger2_cable_motor_effort" in header
    status, out, _ = run(capfd, "manipulate", "--actuator-path", str(csv), "--json")
    played = json.loads(out)
    assert status == 0 and played["reached"] is True and played["first_failure"] is None
    # 1e-8: poses replayed from the CSV's actuator coordinates (full double precision)
    np.testing.assert_allclose(played["poses"], data["poses"], atol=1e-8)


def test_manipulate_without_a_path_names_the_region_and_exits_1(capfd):
    status, out, err = run(capfd, "manipulate", "--from", *HOME, "--to", "0", "0", "1.15", "0",
                           "0.9", "0", "--samples", "50")  # fmt: skip
    assert status == 1 and err == ""
    assert "no path: the goal pose is not feasible: force out of cone" in out


@pytest.mark.parametrize(
    ("argv", "pattern"),
    [
        (["forward", "--actuators", "0", "1"], "actuators: expected 6 coordinates"),
        (["forward", "--actuators", "0", "9", "2.1", "9", "-2.1", "9"], "no solution"),
        (
            ["forward", "--actuators", *["1"] * 6, "--near", "0", "0", "5", "0", "0", "0"],
            "outside the kinematic workspace: the --near pose",
        ),
        (["manipulate", "--from", *HOME], "need --from and --to"),
        (
            ["manipulate", "--from", *HOME, "--to", *GOAL, "--out", "x.txt"],
            "--out: expected a .csv",
        ),
        (["manipulate", "--from", *HOME, "--to", *GOAL, "--steps", "0"], "steps: need an integer"),
        (["manipulate", "--actuator-path", "{bad}"], "no column finger1_base_motor_position"),
        (["manipulate", "--actuator-path", "{missing}"], "none.csv: file not found"),
    ],
)
def test_bad_input_is_one_line_and_status_2(capfd, tmp_path, argv, pattern):
    (tmp_path / "bad.csv").write_text("step,a,b\n0,1,2\n")
    files = {"bad": str(tmp_path / "bad.csv"), "missing": str(tmp_path / "none.csv")}
    status, out, err = run(capfd, *[a.format(**files) for a in argv])
    assert status == 2 and out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("parallelgrasp: error: ")
    assert re.search(pattern, lines[0]), lines[0]


def test_the_viewer_plays_a_path_and_the_panel_follows_the_step():
    from .test_viewer import animation_tracks

    hand = paper_hand()
    from parallelgrasp.manipulation import plan_path

    path = plan_path(hand, [0, 0, 1.15, 0, 0, 0], [0.05, 0.02, 1.1, 0.1, 0.2, -0.1], steps=12)
    with GraspViewer(hand, serve=False, messages=io.StringIO()) as viewer:
        frames = viewer.show_path(path)
        tracks = animation_tracks(viewer)
        controls = b"".join(viewer.window.controls.values())
    assert frames.count == path.count
    placed = tracks[("/meshcat/hand/visuals/object_0", ".position")]
    assert np.abs(placed - path.positions).max() < 1e-9  # keyframe k is step k
    for k in (0, 5, 12):
        assert f"step {k} of 12".encode() in controls


@needs_chromium
def test_an_exported_path_page_opens_at_a_step(tmp_path):
    from parallelgrasp.manipulation import plan_path

    hand = paper_hand()
    path = plan_path(hand, [0, 0, 1.15, 0, 0, 0], [0.05, 0.02, 1.1, 0.1, 0.2, -0.1], steps=12)
    with GraspViewer(hand, serve=False, messages=io.StringIO()) as viewer:
        viewer.show_path(path)
        page = viewer.export(tmp_path / "path.html")
    dom = page_dom(page, frame=7)
    assert "step 7 of 12" in dom and "13 / 13" not in dom
