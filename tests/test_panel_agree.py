"""The viewer's panel and the figures describe the hand they show, not the paper's."""

import re

import numpy as np

from parallelgrasp import load_hand, make_slice, map_workspace
from parallelgrasp.cli import main
from parallelgrasp.plots.figures import describe_design, describe_slice
from parallelgrasp.statics import hand_design
from parallelgrasp.viewer.panel import _statics_table, actuator_columns, legend_html

from .builders import paper_hand
from .test_margin_limits import home_statics


def cells_per_row(table: str) -> list[int]:
    return [len(re.findall(r"<t[hd][ >]", row)) for row in table.split("</tr>") if "<t" in row]


def test_fingers_of_different_joints_keep_their_columns_aligned():
    hand = load_hand("g1")  # a three-joint thumb and two two-joint fingers
    assert sorted(set(hand.finger_joint_counts)) == [2, 3]
    per_finger, labels = actuator_columns(hand, "cable")
    assert len(labels) == max(len(p) for p in per_finger) == 3
    table = _statics_table(hand, home_statics(hand, None), 0)
    counts = cells_per_row(table)
    assert len(set(counts)) == 1  # every finger's F_n lands under F_n
    assert "cable" not in table  # a direct drive: no cable column


def test_labels_are_each_fingers_own_names():
    hand = paper_hand()
    _, labels = actuator_columns(hand, "cable")
    assert labels == ["base torque", "cable torque"]
    table = _statics_table(hand, home_statics(hand, None), 0)
    assert table.count("pulls") == 3 and len(set(cells_per_row(table))) == 1


def test_a_direct_drive_legend_names_no_cable_and_no_ratio():
    hand = load_hand("trifinger")
    design = hand_design(hand, {})
    load = home_statics(hand, None).problem.load
    direct = legend_html(design, load, None, None, 1.0, 1.0, cables=False)
    assert "cable" not in direct and "r = " not in direct
    cabled = legend_html(design, load, None, None, 1.0, 1.0)
    assert "cable would push" in cabled and "r = " in cabled


def test_a_slice_title_gives_the_slices_own_position():
    hand = load_hand("trifinger")
    workspace_slice = make_slice(hand, "orientation", 3)
    result = map_workspace(hand, workspace_slice, method="pinocchio")
    x, y, z = workspace_slice.poses[0, :3]
    assert not np.isclose(z, 1.15)  # not the paper's slice height
    assert f"p = ({x + 0.0:.4g}, {y + 0.0:.4g}, {z:.4g})" in describe_slice(result)


def test_text_of_a_direct_drive_hand_names_no_cable(capfd):
    hand = load_hand("trifinger")
    result = map_workspace(hand, make_slice(hand, "orientation", 3), method="pinocchio")
    caption = describe_design(result)
    # "no cables" is the one mention: not "cable actuation", no ratio r, no cable state
    assert "cable actuation" not in caption and "r = " not in caption
    assert "direct drive: no cables" in caption
    home = [repr(float(v)) for v in hand.home_pose]
    assert main(["statics", "--model", "trifinger", "--pose", *home]) == 0
    text = capfd.readouterr().out
    assert "cable actuation" not in text and "cables pull" not in text and "PUSHES" not in text
    assert "r=" not in text and "direct drive: no cables" in text
    paper = map_workspace(paper_hand(), make_slice(paper_hand(), "orientation", 3))
    assert "cable actuation" in describe_design(paper) and "r = 1" in describe_design(paper)
