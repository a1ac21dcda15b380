"""``parallelgrasp stiffness`` and ``workspace --actuator-model``: what they print and refuse."""

import json

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.stiffness import ForceSource, PositionHeld, grasp_stability
from parallelgrasp.workspace import make_slice, map_workspace

from .builders import paper_hand
from .test_stiffness import solved

POSE = ["--pose", "0.1", "0", "1.0", "0", "0.2", "0"]
BASES_HELD = "position,force,position,force,position,force"


def run_json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_stiffness_json_has_its_documented_keys_and_the_statics_own(capsys):
    out = run_json(capsys, "stiffness", *POSE, "--actuator-model", BASES_HELD)
    for key in ("stiffness_matrix", "actuator_model", "length_scale", "symmetric", "free_dof",
                "free_basis", "eigenvalues", "eigenvectors", "stable", "actuation",
                "contact_model", "load", "load_point", "solver"):  # fmt: skip
        assert key in out, key
    assert out["actuator_model"] == BASES_HELD.split(",")
    assert out["free_dof"] == 3 and np.shape(out["free_basis"]) == (6, 3)
    assert out["length_scale"] == pytest.approx(0.375)  # the contacts' circle, D_o / 2
    stability = grasp_stability(
        solved(paper_hand(), (0.1, 0, 1.0, 0, 0.2, 0)), [PositionHeld(), ForceSource()] * 3
    )
    np.testing.assert_allclose(out["eigenvalues"], stability.eigenvalues[0, :3], rtol=1e-9)
    assert out["stable"] == bool(stability.stable[0])
    values = out["eigenvalues"]
    assert values == sorted(values)


def test_every_actuator_held_is_rigid_in_words_and_json(capsys):
    out = run_json(capsys, "stiffness", *POSE, "--actuator-model", "position")
    assert out["free_dof"] == 0 and out["rigid"] and out["stable"] and out["eigenvalues"] == []
    assert main(["stiffness", *POSE, "--actuator-model", "position"]) == 0
    text = capsys.readouterr().out
    assert "rigid" in text and "inf" not in text and "nan" not in text


@pytest.mark.parametrize(
    ("model", "message"),
    [
        ("spring", "expected force, position or elastic:K"),
        ("force,force", "expected one model or 6"),
        ("elastic:-1", "elastic:K needs K >= 0"),
        ("elastic:nan", "elastic:K needs a finite K"),
        ("elastic:x", "elastic:K needs a number K"),
    ],
)
def test_bad_actuator_models_are_one_line_and_status_2(capsys, model, message):
    assert main(["stiffness", *POSE, "--actuator-model", model]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_a_soft_contact_is_refused_in_one_line(capsys):
    status = main(["stiffness", *POSE, "--contact", "soft", "--torsional-friction", "0.05"])
    assert status == 2
    assert "transmits a moment" in capsys.readouterr().err


def test_workspace_stable_count_is_the_per_grasp_answer(capsys):
    out = run_json(
        capsys, "workspace", "position", "--resolution", "15", "--actuator-model", BASES_HELD
    )
    assert out["actuator_model"] == BASES_HELD.split(",")
    assert 0 < out["stable_count"] <= out["feasible_count"]
    share = 100 * out["stable_count"] / out["kinematic_count"]
    assert out["stable_percent"] == pytest.approx(share)
    plain = run_json(capsys, "workspace", "position", "--resolution", "15")
    assert "stable_count" not in plain and plain["feasible_count"] == out["feasible_count"]
    # poses the map calls stable and not, asked one by one (the IK and the statics again)
    hand = paper_hand()
    result = map_workspace(hand, make_slice(hand, "position", 15), actuator_model=BASES_HELD)
    assert result.stable_count == out["stable_count"]
    rng = np.random.default_rng(4)
    for group in (result.stable, result.feasible & ~result.stable):
        for index in rng.choice(np.flatnonzero(group), 3, replace=False):
            pose = [str(v) for v in result.slice.poses[index]]
            one = run_json(capsys, "stiffness", "--pose", *pose, "--actuator-model", BASES_HELD)
            assert one["stable"] == bool(result.stable[index]) and one["statics_feasible"]


@pytest.mark.parametrize("command", ["workspace", "indices", "view"])
def test_the_stable_count_and_share_are_in_the_text_too(capsys, tmp_path, command):
    argv = [command, "position", "--resolution", "15"]
    if command == "view":
        argv += ["--export", str(tmp_path / "page.html")]
    out = run_json(capsys, *argv, "--actuator-model", BASES_HELD)
    assert out["stable_count"] > 0
    assert main([*argv, "--actuator-model", BASES_HELD]) == 0
    text = capsys.readouterr().out
    line = f"{out['stable_count']} = {out['stable_percent']:.2f} % of the reachable"
    assert f"stable and feasible (actuators {BASES_HELD.replace(',', ', ')}): {line}" in text
    assert main(argv) == 0  # no actuator model, no stability question: nothing said of it
    assert "stable and feasible" not in capsys.readouterr().out
