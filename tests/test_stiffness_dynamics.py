"""Natural frequencies from K and M, checked by Pinocchio's constrained dynamics."""

import json

import numpy as np
import pytest

from parallelgrasp.cli import main

HOME = ["--pose", "0", "0", "1.15", "0", "0", "0"]
TILTED = ["--pose", "0.1", "0", "1.0", "0", "0.2", "0"]


def run_json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize(
    ("pose", "model"), [(HOME, "elastic:10"), (TILTED, "elastic:5")], ids=["home", "tilted"]
)
def test_a_stable_grasp_oscillates_at_its_lowest_predicted_frequency(capsys, pose, model):
    out = run_json(capsys, "stiffness", *pose, "--actuator-model", model, "--simulate", "5")
    assert out["stable"] and out["eigenvalues"][0] > 0
    sim = out["simulation"]
    assert sim["kind"] == "frequency" and sim["predicted"] == pytest.approx(out["frequencies"][0])
    assert abs(sim["relative_difference"]) < 0.02  # the required 2 %
    assert sim["max_loop_residual"] < 1e-8  # the loop held (Baumgarte-corrected)
    assert sim["steps"] >= 5 / sim["dt"] - 1


def test_an_unstable_grasp_departs_at_its_predicted_rate(capsys):
    out = run_json(capsys, "stiffness", *HOME, "--simulate", "1")  # force sources: unstable
    assert out["stable"] is False and out["eigenvalues"][0] < 0
    sim = out["simulation"]
    assert sim["kind"] == "growth rate"
    assert sim["predicted"] == pytest.approx(out["departure_rates"][0])
    displacement = np.abs(np.asarray(sim["displacement"])).max(axis=1)
    assert displacement[-1] > 50 * displacement[0]  # it grows
    # fitted while the departure is below 100x its start (the linearised regime)
    assert abs(sim["relative_difference"]) < 0.03
    assert out["frequencies"][0] is None  # a departing mode has no frequency


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--simulate", "0"], "need a time in (0, 1000]"),
        (["--simulate", "1e9"], "need a time in (0, 1000]"),
        (["--simulate", "nan"], "--simulate"),
        (["--simulate", "1", "--actuator-model", "position"], "drives 2 joints (a cable)"),
    ],
)
def test_bad_simulations_are_refused_in_one_line(capsys, argv, message):
    assert main(["stiffness", *HOME, *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
