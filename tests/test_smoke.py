import numpy as np

from parallelgrasp import inverse_kinematics, screw_jacobian
from parallelgrasp.cli import main

from .builders import paper_hand, random_reachable_poses


def test_pinocchio_and_closed_form_screws_agree():
    hand = paper_hand()
    p, r = random_reachable_poses(hand, 200)
    ik = inverse_kinematics(hand, p, r)
    pin_screws, _ = screw_jacobian(hand, ik.joint_angles, "pinocchio")
    closed, _ = screw_jacobian(hand, ik.joint_angles, "closed_form")
    assert np.abs(pin_screws - closed).max() < 1e-9


def test_info_runs(capsys):
    assert main(["info"]) == 0
    assert "screw Jacobian" in capsys.readouterr().out
