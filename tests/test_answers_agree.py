"""Every command answers in JSON with one schema for shared concepts, and its text agrees.

Answers that agree: every command has ``--json``; the statics settings sit under
the same top-level keys everywhere; every number printed as text is a value of the JSON (to
the digits printed); no text prints nan or inf.
"""

import json
import math
import re

import numpy as np
import pytest

from parallelgrasp.cli import build_parser, main
from parallelgrasp.commands.options import SHARED_KEYS

HOME = ["--pose", "0", "0", "1.15", "0", "0", "0"]
GOAL = ["0.05", "0.02", "1.1", "0.1", "0.2", "-0.1"]
SLICE = ["orientation", "--resolution", "5"]
STEPS = ["--steps", "K2=2,K3=2,delta2=2,delta3=2,r=2"]
# the paper's actuator coordinates s = T^T theta at the home grasp, to the digits printed
NUMBER = re.compile(r"(?<![\w.^])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w])")
# references to the paper's equations are not values ("eq. 6", "eqs. (6)-(8)")
EQUATION = re.compile(r"eqs?\.\s*\(?\d+\)?(?:\s*-\s*\(?\d+\)?)?")
# wall-clock times ("0.85 s", "12.3 /s") differ between the text run and the JSON run
TIMING = re.compile(r"[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)? (?:s|/s)\b")
NAN_OR_INF = re.compile(r"(?<![\w])(?:nan|inf|infinity)(?![\w])", re.IGNORECASE)


def run(capfd, *argv):
    """Run in process; (status, stdout, stderr)."""
    status = main(list(argv))
    out, err = capfd.readouterr()
    return status, out, err


def both(capfd, *argv, expected=0):
    """The command's text and its JSON, each from its own run (both with status ``expected``)."""
    status, text, err = run(capfd, *argv)
    assert status == expected, err
    status, out, err = run(capfd, *argv, "--json")
    assert status == expected and err == "", err
    return text, json.loads(out)


def json_numbers(value) -> list[float]:
    """Every number of a JSON value, those written inside its strings included."""
    if isinstance(value, bool) or value is None:
        return []
    if isinstance(value, (int, float)):
        return [float(value)]
    if isinstance(value, str):
        return [float(t) for t in NUMBER.findall(value)]
    if isinstance(value, dict):
        value = list(value.values())
    return [v for item in value for v in json_numbers(item)]


def printed_tolerance(token: str) -> float:
    """Half a unit of the last digit printed: what rounding to that many digits can change."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def assert_text_agrees(text: str, data) -> None:
    """Every number of ``text`` is a JSON value to its printed digits; no nan or inf."""
    assert not NAN_OR_INF.search(text), NAN_OR_INF.search(text)
    values = np.array(json_numbers(data))
    for token in NUMBER.findall(TIMING.sub("", EQUATION.sub("", text))):
        x = float(token)
        # a value printed as 0.0000 may be any |v| below half a unit; also its sign is free
        tolerance = printed_tolerance(token) * (1 + 1e-9) + 1e-300
        close = np.abs(np.abs(values) - abs(x)) <= tolerance
        assert close.any(), f"{token} printed, no JSON value within {tolerance:g}"


def test_every_command_has_a_json_option():
    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    missing = [
        name
        for name, command in commands.items()
        if not any("--json" in a.option_strings for a in command._actions)
    ]
    assert missing == []


STATICS_COMMANDS = [
    ["info"],
    ["statics", *HOME],
    ["workspace", *SLICE],
    ["indices", *SLICE],
    ["explore", *SLICE, *STEPS],
    ["forward", "--actuators", "0", "1.5459504725223365", "2.0943951023931953",
     "1.5459504725223365", "-2.094395102393196", "1.5459504725223365"],
    ["manipulate", "--from", *HOME[1:], "--to", *GOAL, "--steps", "5"],
    ["view", "--resolution", "5", "--export", "{tmp}/page.html"],
    ["synthesize", "--vary", "palm_diameter=1.8:2.4:2", "--resolution", "5", "--out", "{tmp}/s",
     "--workers", "0"],
    ["simulate", *HOME, "--duration", "0.01"],
]  # fmt: skip


@pytest.mark.parametrize("argv", STATICS_COMMANDS, ids=lambda a: a[0])
def test_shared_keys_on_every_command_that_solves_statics(capfd, tmp_path, argv):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    status, out, err = run(capfd, *argv, "--json")
    assert status == 0 and err == "", err
    data = json.loads(out)
    assert set(SHARED_KEYS) <= set(data)
    assert data["actuation"] == "cable" and data["contact_model"] == "point"
    assert data["torsional_friction"] == 0.0 and data["torque_limit"] is None
    assert data["load_point"] == "object" and data["load"] == [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]
    assert data["objective"] == "min-torque"
    # a sweep picks the solver per geometry
    assert data["solver"] in ({"auto"} if argv[0] == "synthesize" else {"square", "conic"})
    parameters = data.get("parameters", {})
    for key in set(SHARED_KEYS) & set(parameters):  # where a command repeats them, the same
        assert parameters[key] == data[key], key


def test_shared_keys_follow_the_options(capfd):
    argv = [*HOME, "--load", "0", "0", "-2", "0", "0", "0", "--load-point", "palm"]
    argv += ["--actuation", "full", "--torque-limit", "5", "--contact", "soft"]
    argv += ["--torsional-friction", "0.1", "--objective", "max-margin"]
    status, out, err = run(capfd, "statics", *argv, "--json")
    assert status == 0, err
    data = json.loads(out)
    assert data["actuation"] == "full" and data["contact_model"] == "soft"
    assert data["torsional_friction"] == 0.1 and data["torque_limit"] == 5.0
    assert data["load"] == [0.0, 0.0, -2.0, 0.0, 0.0, 0.0] and data["load_point"] == "palm"
    assert data["solver"] == "conic" and data["objective"] == "max-margin"


@pytest.mark.parametrize(
    "argv",
    [
        ["statics", *HOME],
        ["statics", *HOME, "--load-box", "1", "1", "1", "0", "0", "0"],
        ["statics", *HOME, "--actuation", "full", "--torque-limit", "5"],
        ["info"],
        ["workspace", *SLICE],
        ["indices", *SLICE],
        ["explore", *SLICE, *STEPS],
        STATICS_COMMANDS[5],
        STATICS_COMMANDS[6],
        ["screws", *HOME],
        ["quality", *HOME],
        ["simulate", *HOME, "--duration", "0.01"],
        ["simulate", "--pose", "0", "0", "1.15", "0", "1.0", "0", "--load-point", "object"],
    ],
    ids=lambda a: " ".join(a[:1] + [o for o in a if o.startswith("--") and o != "--pose"]),
)
def test_text_numbers_are_json_values(capfd, argv):
    text, data = both(capfd, *argv)
    assert_text_agrees(text, data)


def test_text_and_json_agree_on_a_load_box_only_partly_held(capfd):
    # the home grasp's force margin (the largest ball of force offsets held) is about 1.97:
    # the box's vertices, 1.5 sqrt(3) = 2.6 away, need not all be held, its faces' centres are
    box = ["--load-box", "1.5", "1.5", "1.5", "0", "0", "0"]
    text, data = both(capfd, "statics", *HOME, *box)
    held = sum(data["load_box"]["vertex_feasible"])
    assert 0 < held < 8 and data["nominal_feasible"] is True
    assert data["feasible"] is False
    assert "feasible for every load of the box: False" in text
    assert "feasible: True" not in text


def test_the_number_check_can_fail():
    assert_text_agrees("took 0.85 s, 1.2e3 /s", {})  # timings are not compared
    with pytest.raises(AssertionError, match="no JSON value"):
        assert_text_agrees("force 6.07e-12", {"force_upper": 490.5})
    with pytest.raises(AssertionError):
        assert_text_agrees("cone-Jacobian index nan", {})


def test_printed_tolerance_is_half_the_last_digit():
    assert math.isclose(printed_tolerance("0.3333"), 5e-5)
    assert math.isclose(printed_tolerance("2.8141e+00"), 5e-5)
    assert math.isclose(printed_tolerance("6.59e-16"), 5e-19)
    assert printed_tolerance("121") == 0.5


def test_a_path_of_unsolvable_motor_positions_prints_no_nan(capfd, tmp_path):
    # the home grasp's CSV, its motor positions replaced by 9 rad everywhere: no forward
    # solution at any step, so no step length, torque or friction margin is defined
    good = tmp_path / "path.csv"
    status, _, err = run(capfd, "manipulate", "--from", *HOME[1:], "--to", *GOAL, "--steps", "2",
                         "--out", str(good))  # fmt: skip
    assert status == 0, err
    header = good.read_text().splitlines()[0]
    bad = tmp_path / "bad.csv"
    row = ",".join(["9"] * len(header.split(",")))
    bad.write_text("\n".join([header, row, row]) + "\n")
    # status 1: the command ran, and says the path does not hold
    text, data = both(capfd, "manipulate", "--actuator-path", str(bad), expected=1)
    assert data["largest_step"] is None and data["feasible_count"] == 0
    assert "largest step not defined" in text and "no grasp of the path was solved" in text
    assert_text_agrees(text, data)


@pytest.mark.parametrize(
    "argv",
    [["hands"], ["model"], ["screws", *HOME], ["quality", *HOME], ["model", "-o", "{tmp}/h.urdf"]],
    ids=lambda a: " ".join(a[:2]),
)
def test_the_other_commands_answer_one_json_object(capfd, tmp_path, argv):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    status, out, err = run(capfd, *argv, "--json")
    assert status == 0 and err == ""
    data = json.loads(out)  # one JSON value, nothing else on stdout
    assert data


def test_reproduce_json_lists_the_comparison_and_the_files(capfd, tmp_path, monkeypatch):
    # the job itself is test_report's (a minute): here only what the command prints of it
    from parallelgrasp.commands import reproduce

    row = {"quantity": "feasible %", "paper": 50.0, "ours": 49.5, "difference": -0.5,
           "kinematic_workspace": "real IK", "load": "object"}  # fmt: skip
    monkeypatch.setattr(reproduce, "reproduce", lambda *a, **k: {"comparison": [row]})
    monkeypatch.setattr(reproduce, "collapse_rows", lambda rows: rows)
    status, out, err = run(capfd, "reproduce", "--out", str(tmp_path / "o"), "--json")
    assert status == 0 and err == ""
    data = json.loads(out)
    assert data["comparison"] == [row] and data["report"].endswith("report.md")


def test_a_margin_whose_bounds_did_not_meet_prints_its_bracket():
    from parallelgrasp.commands.statics import margin_json, margin_text
    from parallelgrasp.statics import PAPER_LOAD, DisturbanceMargin

    # the case that showed it: a lower bound of 6.07e-12 against an upper one of 490.5
    margin = DisturbanceMargin(
        np.array([6.07e-12]), np.array([0.5]), np.array([np.nan]), "conic rays", 1e-3,
        np.array([490.5]), np.array([0.5]),
    )  # fmt: skip
    text, data = margin_text(margin, PAPER_LOAD), margin_json(margin, PAPER_LOAD)
    assert "between 6.07e-12 and 490.5 (the bounds did not converge)" in text
    assert data["force_converged"] is False and data["moment_converged"] is True
    assert "no cone-Jacobian index" in text
    assert_text_agrees(text, data)
