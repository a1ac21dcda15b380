"""Settling: where the object comes to rest for the actuators' inputs."""

import json

import numpy as np
import pytest

from parallelgrasp import load_hand
from parallelgrasp.cli import main
from parallelgrasp.kinematics import inverse_kinematics, poses_to_transforms
from parallelgrasp.manipulation import Conditions, forward
from parallelgrasp.manipulation.settle import settle
from parallelgrasp.statics import Load, hand_actuation, hand_design
from parallelgrasp.stiffness import (
    ForceSource,
    PositionHeld,
    SeriesElastic,
    grasp_stability,
)
from parallelgrasp.workspace import home_pose, make_slice, reachable_grasps

from .builders import paper_hand
from .test_stiffness import displaced, solved

GRAVITY = Load(np.array([0.0, 0, -1, 0, 0, 0]), "object")
ONE_MOTOR = [PositionHeld()] * 3 + [ForceSource()]


def home_start(hand):
    position, rotation = poses_to_transforms(np.array([home_pose(hand)]))
    return position[0], rotation[0]


def test_settle_with_every_actuator_held_is_the_forward_problem():
    hand = paper_hand()
    design = hand_design(hand)
    actuation = hand_actuation(hand, "cable", design.ratio)
    # grasps of the orientation slice within 0.6 rad of the home grasp: both solvers start there
    poses = make_slice(hand, "orientation", 9, pitch_range=(-0.6, 0.6), roll_range=(-0.6, 0.6))
    _, grasps = reachable_grasps(hand, poses.poses)
    rows = np.random.default_rng(2).choice(len(grasps.indices), 10, replace=False)
    conditions = Conditions(load=GRAVITY).for_hand(hand)
    for row in rows:
        targets = actuation.coupling.T @ grasps.joint_angles[row]
        settled = settle(hand, targets, [PositionHeld()] * 6, home_start(hand), design,
                         GRAVITY, actuation)  # fmt: skip
        answer = forward(hand, targets, None, conditions)
        np.testing.assert_allclose(settled.position, answer.solution.position, atol=1e-9)
        np.testing.assert_allclose(settled.rotation, answer.solution.rotation, atol=1e-9)
        np.testing.assert_allclose(settled.efforts, answer.statics.efforts[0], atol=1e-9)


def one_motor():
    return load_hand(params={"cable_motors": "1"})


def test_the_one_motor_hand_settles_at_an_equilibrium_of_the_six_motor_statics():
    hand = one_motor()
    assert [a.name for a in hand.actuators] == [
        "finger1_base_motor", "finger2_base_motor", "finger3_base_motor", "cable_motor",
    ]  # fmt: skip
    design = hand_design(hand)
    actuation = hand_actuation(hand, "cable", design.ratio)
    six = paper_hand()
    for tension, bases in ((3.0, (0.0, 2.0944, -2.0944)), (2.5, (0.02, 2.1, -2.08))):
        inputs = np.r_[bases, tension]
        settled = settle(hand, inputs, ONE_MOTOR, home_start(hand), design, GRAVITY, actuation)
        np.testing.assert_allclose(settled.coordinates[:3], bases, atol=1e-9)
        pose = settled.pose
        statics = solved(six, tuple(pose), load=GRAVITY)  # the paper's six-motor statics there
        efforts = statics.efforts[0]  # per finger: base, cable
        np.testing.assert_allclose(efforts[1::2], tension, rtol=1e-9)
        np.testing.assert_allclose(efforts[0::2], settled.efforts[:3], atol=1e-9)


def potential(hand, start_pose, x, design, inputs, models):
    """U along the loop: the springs, the force sources' work, the elastic springs, gravity."""
    angles, _, position = displaced(hand, start_pose, x)
    actuation = hand_actuation(hand, "cable", design.ratio)
    coordinates = actuation.coupling.T @ angles
    energy = 0.5 * np.sum(design.stiffness * (angles - design.rest_angles) ** 2)
    for model, u, s in zip(models, inputs, coordinates, strict=True):
        if isinstance(model, ForceSource):
            energy -= u * s
        elif isinstance(model, SeriesElastic):
            energy += 0.5 * model.spring * (u - s) ** 2
    return energy - GRAVITY.wrench[:3] @ position


def test_a_stable_settled_grasp_is_a_minimum_of_the_potential_along_its_free_motions():
    hand = one_motor()
    design = hand_design(hand, {"K2": 2.0, "K3": 4.0})  # eq. (14)'s springs leave it unstable
    actuation = hand_actuation(hand, "cable", design.ratio)
    models = [PositionHeld()] * 3 + [SeriesElastic(10.0)]
    position, rotation = home_start(hand)
    home = inverse_kinematics(hand, position[None], rotation[None]).joint_angles[0]
    cable = actuation.coupling[:, 3] @ home  # the cable's coordinate at the home grasp
    inputs = np.array([0.0, 2.0944, -2.0944, cable + 3.0 / 10.0])  # about 3 of tension
    settled = settle(hand, inputs, models, home_start(hand), design, GRAVITY, actuation)
    stability = grasp_stability(settled.statics(), models)
    assert stability.stable[0]
    free = int(stability.free_dof[0])
    assert free == 3
    scale = np.r_[np.full(3, stability.length_scale), np.ones(3)]
    h = 1e-4  # second differences: truncation and rounding ~1e-8, as in test_stiffness
    pose = tuple(settled.pose)
    centre = potential(hand, pose, np.zeros(6), design, inputs, models)
    for i in range(free):
        v = h * scale * stability.free_basis[0, :, i]
        ahead = potential(hand, pose, v, design, inputs, models)
        behind = potential(hand, pose, -v, design, inputs, models)
        assert abs(ahead - behind) / (2 * h) < 1e-6  # stationary
        assert (ahead - 2 * centre + behind) / h**2 > 0.5 * stability.eigenvalues[0, 0]


def run(capsys, *argv):
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_settle_json_has_forward_s_keys_and_its_own(capsys):
    status, out, _ = run(capsys, "settle", "--set", "cable_motors=1", "--inputs", "0", "2.0944",
                         "-2.0944", "3", "--actuator-model", "position,position,position,force",
                         "--json")  # fmt: skip
    assert status == 0
    data = json.loads(out)
    for key in ("pose", "position", "rotation", "joint_names", "joint_angles", "actuator_names",
                "actuator_positions", "loop_residual", "feasible", "statics", "actuator_model",
                "actuator_efforts", "stable", "gradient_norm", "iterations"):  # fmt: skip
        assert key in data, key
    assert data["loop_residual"] < 1e-12 and data["gradient_norm"] < 1e-10
    assert "fingertip_forces" in data["statics"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--inputs", "1", "2"], "--inputs: expected 6 numbers"),
        (["--efforts", "1", "1", "1"], "--efforts: expected 6 numbers"),
        (["--actuators", "1", "inf", "1", "1", "1", "1"], "--actuators: contains NaN"),
        (["--inputs", "nan", "0", "0", "0", "0", "0"], "NaN"),
        (["--efforts", "0", "0", "0", "0", "0", "1e6"], "no equilibrium"),
        (["--actuators", "0", "0", "0", "0", "0", "0", "--actuator-model", "force"], "goes with"),
        (["--model", "romeo_left", "--efforts", "1"], "structure"),
    ],
)
def test_bad_settles_are_one_line_and_status_2(capsys, argv, message):
    status, _, err = run(capsys, "settle", *argv)
    assert status == 2 and message in err and len(err.strip().splitlines()) == 1


def test_workspace_motors_sweeps_the_one_motor_hand_from_neighbour_to_neighbour(capsys, tmp_path):
    plot = tmp_path / "motors.png"
    argv = ["workspace", "motors", "--set", "cable_motors=1", "--sweep", "cable_motor=1:2.5:16",
            "--inputs", "0", "2.0944", "-2.0944", "3", "--actuator-model",
            "position,position,position,force"]  # fmt: skip
    status, out, _ = run(capsys, *argv, "--json")
    assert status == 0
    data = json.loads(out)
    assert data["point_count"] == 16 and data["settled_count"] == 16  # all inside the boundary
    poses = np.array(data["poses"])
    assert np.all(np.diff(poses[:, 2]) < 0)  # the object sinks as the cable pulls harder
    # each point is the settle of its inputs alone (from the home grasp)
    hand = one_motor()
    design = hand_design(hand)
    actuation = hand_actuation(hand, "cable", design.ratio)
    for k in (0, 7, 15):
        inputs = np.array(data["inputs"][k])
        alone = settle(hand, inputs, ONE_MOTOR, home_start(hand), design, GRAVITY, actuation)
        np.testing.assert_allclose(alone.pose, poses[k], atol=1e-9)
    status, out, _ = run(capsys, *argv, "--plot", str(plot))
    assert status == 0 and plot.stat().st_size > 10_000 and "16 of 16 inputs settle" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["orientation", "--sweep", "a=1:2:3"], "goes with the motors slice"),
        (["motors", "--inputs", "1"], "needs --sweep"),
        (["motors", "--sweep", "x=1:2:3", "--inputs", *["0"] * 6], "unknown actuator 'x'"),
        (["motors", "--sweep", "finger1_base_motor=1:1:3", "--inputs", *["0"] * 6], "LO != HI"),
        (["motors", "--sweep", "finger1_base_motor=0:1:1", "--inputs", *["0"] * 6], "N must be"),
        (
            [
                "motors",
                "--resolution",
                "5",
                "--sweep",
                "finger1_base_motor=0:1:3",
                "--inputs",
                *["0"] * 6,
            ],
            "shapes a pose slice",
        ),
    ],
)
def test_bad_motor_sweeps_are_one_line(capsys, argv, message):
    status, _, err = run(capsys, "workspace", *argv)
    assert status == 2 and message in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "argv",
    [
        ["forward", "--model", "romeo_left", "--actuators", "0.5"],
        ["manipulate", "--model", "romeo_left", "--from", *["0"] * 6, "--to", *["0"] * 6],
        ["settle", "--model", "romeo_left", "--actuators", "0.5"],
    ],
    ids=["forward", "manipulate", "settle"],
)
def test_a_structure_is_answered_in_one_line(capsys, argv):
    status, _, err = run(capsys, *argv)
    assert status == 2 and "structure" in err and len(err.strip().splitlines()) == 1
