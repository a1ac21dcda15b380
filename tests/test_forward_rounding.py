"""``forward`` accepts what round-off of its own printed output gives, and no more."""

import json
import re

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.commands.forward import PrintedFloat

FULL = ["--actuation", "full"]
# the home grasp's joint angles, the actuator coordinates of full actuation (s = theta)
HOME_ANGLES = ["0", "1.5459504725223365", "1.3683396233690868", "2.0943951023931953",
               "1.5459504725223365", "1.3683396233690868", "-2.094395102393196",
               "1.5459504725223365", "1.3683396233690868"]  # fmt: skip


def run(capfd, *argv):
    status = main(list(argv))
    out, err = capfd.readouterr()
    return status, out, err


def printed_angles(text: str) -> list[str]:
    """The joint angles as ``forward`` prints them (name=value, 6 decimals)."""
    line = next(line for line in text.splitlines() if line.startswith("joint angles"))
    return re.findall(r"=(-?\d+\.\d+)", line)


def test_printed_precision():
    assert PrintedFloat.parse("1.545950").rounding == pytest.approx(5e-7)
    assert PrintedFloat.parse("1.5e-3").rounding == pytest.approx(5e-5)
    assert PrintedFloat.parse("2").rounding == 0.0


@pytest.mark.parametrize("decimals", [6, 8])
def test_forward_takes_back_its_own_printed_angles(capfd, decimals):
    status, text, err = run(capfd, "forward", *FULL, "--actuators", *HOME_ANGLES)
    assert status == 0, err
    exact = json.loads(run(capfd, "forward", *FULL, "--actuators", *HOME_ANGLES, "--json")[1])
    typed = printed_angles(text) if decimals == 6 else [f"{v:.8f}" for v in exact["joint_angles"]]
    status, out, err = run(capfd, "forward", *FULL, "--actuators", *typed, "--json")
    assert status == 0 and err == "", err
    again = json.loads(out)
    rounding = 0.5 * 10.0**-decimals
    # the loop is closed as exactly as for exact coordinates (the rounding goes to the
    # actuator rows), and the coordinates are within sqrt(9) rounding of the ones typed
    assert again["loop_residual"] < 1e-12
    assert again["actuator_residual"] <= 3 * rounding
    assert again["actuator_residual"] > 0  # rounded angles are inconsistent: not exact
    # the pose moves by the order of the rounding (the Jacobian's scale is about 1)
    np.testing.assert_allclose(again["pose"], exact["pose"], atol=100 * rounding)


def test_coordinates_off_by_more_than_their_digits_are_refused(capfd):
    typed = [f"{float(v):.6f}" for v in HOME_ANGLES]
    typed[4] = f"{float(typed[4]) + 1e-3:.6f}"  # 2000 times the printed precision
    status, _, err = run(capfd, "forward", *FULL, "--actuators", *typed)
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert "they must be consistent" in err
