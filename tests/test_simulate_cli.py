"""``parallelgrasp simulate``: its JSON, its refusals, and the bundled hands' home grasps."""

import json
import re

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.model import load_hand
from parallelgrasp.physics import engine as physics_engine

HOME = ["--pose", "0", "0", "1.15", "0", "0", "0"]
KEYS = {
    "sticks", "first_slip", "max_slip_speed", "separated", "first_step_contact_forces",
    "statics_contact_forces", "object_drift", "statics_feasible", "steps", "dt",
}  # fmt: skip


def run(capfd, *argv):
    status = main(list(argv))
    out, err = capfd.readouterr()
    return status, out, err


def test_the_json_of_a_held_grasp(capfd):
    status, out, err = run(capfd, "simulate", *HOME, "--duration", "0.02", "--json")
    assert status == 0, err
    data = json.loads(out)
    assert KEYS <= set(data)
    assert data["contact_axes"] == ["t1", "t2", "n"]
    assert data["steps"] == 20 and data["dt"] == 1e-3
    forces = np.array(data["first_step_contact_forces"])
    statics = np.array(data["statics_contact_forces"])
    assert forces.shape == statics.shape == (3, 3)
    assert np.all(statics[:, 2] > 0)  # pushing: the normal is the inward one
    np.testing.assert_allclose(forces, statics, rtol=0, atol=1e-6 * np.abs(statics).max())
    assert data["sticks"] is True and data["first_slip"] is None
    assert data["statics_feasible"] is True
    assert data["friction_set"] == [0.7, 0.7, 0.7]
    assert set(data["object_drift"]) == {"position", "angle"}


def test_a_grasp_that_needs_more_friction_slides(capfd):
    status, out, err = run(capfd, "simulate", *HOME, "--mu", "0.1", "--json")
    assert status == 0, err
    data = json.loads(out)
    assert data["statics_feasible"] is False and data["sticks"] is False
    slip = data["first_slip"]
    assert slip is not None and slip["kind"] == "slip" and slip["time"] == pytest.approx(1e-3)
    assert data["steps"] == 1  # the run stops at the first slip
    assert slip["finger"] in ("finger1", "finger2", "finger3")


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--dt", "0"], "--dt: expected a positive finite step"),
        (["--dt", "-0.001"], "--dt: expected a positive finite step"),
        (["--duration", "0.01", "--dt", "0.1"], "longer than the duration"),
        (["--duration", "1000"], r"1e\+06 steps, more than the 100000 allowed; it would take"),
        (["--dt", "1e-300"], r"is 1e\+299 steps, more than the 100000 allowed"),
        (["--load-step", "0", "0", "-1", "0", "0", "0", "0.5"], "never act"),
        (["--contact", "soft", "--torsional-friction", "0.01"], "point contacts only"),
        (["--load-box", "1", "1", "1", "0", "0", "0"], "holds one load"),
        (["--dt", "0.05", "--duration", "1"], r"0\.05 does not resolve the grasp's fastest motion"),
    ],
)
def test_bad_input_is_one_line_and_status_2(capfd, argv, message):
    status, out, err = run(capfd, "simulate", *HOME, *argv)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1
    assert re.search(message, err), err


def test_a_solver_that_does_not_converge_is_refused(capfd, monkeypatch):
    monkeypatch.setattr(physics_engine, "MAX_ITERATIONS", 1)
    status, out, err = run(capfd, "simulate", *HOME)
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert "did not converge" in err and "smaller --dt" in err


def test_workspace_confirm_counts_a_solver_that_does_not_converge(capfd, monkeypatch):
    monkeypatch.setattr(physics_engine, "MAX_ITERATIONS", 1)
    status, out, err = run(capfd, "workspace", "orientation", "--resolution", "7",
                           "--confirm", "3", "--json")  # fmt: skip
    assert status == 0, err
    check = json.loads(out)["confirm"]
    assert check["feasible"]["sampled"] == 3
    assert check["feasible"]["unconverged"] == 3  # a sticking first step takes many iterations
    wrong = [d["expected"] for d in check["disagreements"]]
    for key, expected in (("feasible", "stick"), ("friction_infeasible", "slip")):
        counts = check[key]
        assert counts["agree"] + counts["unconverged"] + wrong.count(expected) == (
            counts["sampled"]
        ), key
    assert check["max_force_difference"] is None  # no feasible sample converged
    status, out, err = run(capfd, "workspace", "orientation", "--resolution", "7",
                           "--confirm", "3")  # fmt: skip
    assert status == 0, err
    assert "where the contact solver did not converge" in out and "--dt" not in out + err


def test_a_very_short_step_still_sticks(capfd):
    # the gap left by rounding (1e-16) must not set the velocity scale of a 1e-9 step
    status, out, err = run(capfd, "simulate", *HOME, "--dt", "1e-9", "--duration", "1e-8",
                           "--json")  # fmt: skip
    assert status == 0, err
    data = json.loads(out)
    assert data["sticks"] is True and data["first_step_relative_difference"] < 1e-6


BUNDLED = ["trifinger", "allegro", "g1"]


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_hands_home_grasps(capfd, name):
    """Each bundled hand's home grasp, held: no contact moves; forces equal where determinate.

    Forces on a cone's edge (``on_cone_edge``) are reported, not hidden: the home grasps are
    not chosen away from their cones' edges.
    """
    hand = load_hand(name)
    pose = [str(v) for v in hand.home_pose]
    status, out, err = run(capfd, "simulate", "--model", name, "--pose", *pose,
                           "--duration", "0.01", "--json")  # fmt: skip
    assert status == 0, err
    data = json.loads(out)
    assert data["statics_feasible"] is True
    assert data["first_slip"] is None and not any(data["separated"])
    if data["determinate"]:
        assert data["first_step_relative_difference"] < 1e-6
    assert data["sticks"] == (not any(data["on_cone_edge"]))


def test_workspace_confirm_agrees_away_from_the_cone_edges(capfd):
    status, out, err = run(capfd, "workspace", "orientation", "--resolution", "15",
                           "--confirm", "25", "--json")  # fmt: skip
    assert status == 0, err
    check = json.loads(out)["confirm"]
    for key in ("feasible", "friction_infeasible"):
        counts = check[key]
        assert counts["sampled"] >= 10, key  # both classes are present on this slice
        assert counts["far_from_edge"] >= 10
        assert counts["far_agree"] >= 0.99 * counts["far_from_edge"], key
    assert check["max_force_difference"] < 1e-6
    for disagreement in check["disagreements"]:
        assert abs(disagreement["friction_margin"]) <= check["threshold"]


def test_workspace_confirm_refuses_a_load_box(capfd):
    status, out, err = run(capfd, "workspace", "orientation", "--resolution", "5", "--confirm",
                           "3", "--load-box", "1", "0", "0", "0", "0", "0")  # fmt: skip
    assert status == 2 and "--confirm: simulates one load" in err


# Every bundled hand's home grasp is indeterminate (more unknowns than equations: the allegro's
# four fingers, the trifinger's and the g1's direct drives), so max-margin has room to move
# the forces off the cones' edges. The g1's grasp also has a contact force no joint and not
# the object feels: the engine picks its own member of that family (``determinate`` false).
AWAY_FROM_EDGES = ["trifinger", "allegro", "g1"]


@pytest.mark.parametrize("name", AWAY_FROM_EDGES)
def test_bundled_home_grasps_stick_strictly_inside_their_cones_with_max_margin(capfd, name):
    hand = load_hand(name)
    pose = [str(v) for v in hand.home_pose]
    argv = ["simulate", "--model", name, "--pose", *pose, "--duration", "0.01", "--json"]
    status, out, err = run(capfd, *argv)
    assert status == 0, err
    edge = json.loads(out)
    assert any(edge["on_cone_edge"])  # the default objective presses some onto an edge
    status, out, err = run(capfd, *argv, "--objective", "max-margin")
    assert status == 0, err
    data = json.loads(out)
    assert data["objective"] == "max-margin" and data["statics_feasible"] is True
    assert data["sticks"] is True and not any(data["on_cone_edge"])
    assert data["first_slip"] is None and not any(data["separated"])
    tolerance = data["tolerances"]["friction_margin"]
    assert min(data["first_step_friction_margins"]) > tolerance
    if data["determinate"]:
        assert data["first_step_relative_difference"] < 1e-6  # the engine's forces = ours
    else:
        assert name == "g1"
        assert_unfelt_difference(argv[:-1] + ["--objective", "max-margin"], data)


def assert_unfelt_difference(argv, data):
    """The engine's first-step forces differ from the statics' by forces nothing feels.

    ``A [lambda; e] = b`` of the grasp problem at that grasp: its contact columns (``G`` on top,
    ``J_h^T`` below) must map the difference to 0, to the 1e-6 the determinate grasps' forces
    agree to (relative to the contact forces and the rows' scale).
    """
    from parallelgrasp.cli import build_parser
    from parallelgrasp.commands.options import (
        design_from_args,
        hand_from_args,
        load_from_args,
        method_from_args,
    )
    from parallelgrasp.commands.statics import solve_grasp

    args = build_parser().parse_args(argv)
    hand = hand_from_args(args)
    _, statics = solve_grasp(hand, design_from_args(hand, args), load_from_args(args, hand),
                             method_from_args(hand, args), args)  # fmt: skip
    matrix = statics.problem.equality_system()[0][0]
    contact_columns = matrix[:, : matrix.shape[1] - statics.actuation.count]
    statics_forces = np.array(data["statics_contact_forces"])  # (n, 3), (t1, t2, n)
    np.testing.assert_allclose(statics_forces[:, [2, 0, 1]], statics.contact_wrenches[0],
                               atol=1e-12)  # fmt: skip  # the same grasp and forces
    difference = np.array(data["first_step_contact_forces"]) - statics_forces
    felt = contact_columns @ difference[:, [2, 0, 1]].ravel()  # (n, t1, t2): the problem's order
    scale = np.abs(contact_columns).max() * np.abs(statics_forces).max()
    assert np.abs(felt).max() < 1e-6 * scale, felt


def test_g1_home_grasp_leaves_its_cone_edges_with_max_margin(capfd):
    """The g1's statics with max-margin: strictly inside every cone (the engine: docs)."""
    hand = load_hand("g1")
    pose = [str(v) for v in hand.home_pose]
    margins = {}
    for chosen in ("min-torque", "max-margin"):
        status, out, err = run(capfd, "statics", "--model", "g1", "--pose", *pose,
                               "--objective", chosen, "--json")  # fmt: skip
        assert status == 0, err
        data = json.loads(out)
        assert data["feasible"] is True
        margins[chosen] = data["friction_margin"]  # the smallest over its contacts
    assert margins["min-torque"] < 1e-9 < margins["max-margin"]
