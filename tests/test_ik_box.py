"""A finger's assembly-mode box ``[ik_lower, ik_upper]`` must hold a pose: refused in one line."""

import math

import pytest

from parallelgrasp.cli import main
from parallelgrasp.errors import ModelError
from parallelgrasp.model import load_hand
from parallelgrasp.model.hand import ik_box_problem

from .test_sidecar import paper_sidecar, write

PI = math.pi


def with_box(finger: int, lower, upper):
    """The paper's sidecar with one finger's box replaced."""
    document = paper_sidecar()
    document["fingers"][finger]["ik_lower"] = lower
    document["fingers"][finger]["ik_upper"] = upper
    return document


def test_a_box_with_lower_above_upper_is_refused(tmp_path):
    path = write(tmp_path, with_box(1, [-PI, PI, 0.0], [PI, 0.0, PI]))
    with pytest.raises(ModelError, match=r"fingers\[1\] \(f2\): ik_lower 3.14159 is above "
                       r"ik_upper 0 for joint 'finger2_joint2'"):  # fmt: skip
        load_hand(path)


def test_a_box_outside_the_joint_limits_is_refused(tmp_path):
    # the paper's flexion joints are limited to [0, pi]: a box of negative angles misses them
    path = write(tmp_path, with_box(0, [-PI, -3.0, 0.0], [PI, -2.0, PI]))
    with pytest.raises(ModelError, match=r"ik box \[-3, -2\] of joint 'finger1_joint2' misses"):
        load_hand(path)


def test_a_touching_box_is_accepted(tmp_path):
    # a box of one angle per joint (lower == upper) is not empty
    assert ik_box_problem(["a", "b"], [0.0, 1.0], [0.0, 1.0], [0.0, 0.0], [1.0, 1.0]) is None
    hand = load_hand(write(tmp_path, with_box(2, [-PI, 0.0, 0.0], [PI, PI, PI])))
    assert hand.fingers[2].ik_lower == (-PI, 0.0, 0.0)


def test_the_command_line_refuses_it_in_one_line(tmp_path, capfd):
    path = write(tmp_path, with_box(1, [-PI, PI, 0.0], [PI, 0.0, PI]))
    assert main(["info", "--model", str(path)]) == 2
    out, err = capfd.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and "is above ik_upper" in err
