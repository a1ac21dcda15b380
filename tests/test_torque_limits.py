"""Per-actuator torque limits through the grasp problem, its solvers, the CLI and JSON, and the
spring overrides that follow the model (``--K4``, ``--spring NAME=VALUE``)."""

import json

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.errors import InvalidInput, UnknownParameter
from parallelgrasp.statics import (
    actuator_limits,
    check_torque_limit,
    hand_design,
    limit_text,
    solve_statics,
    uniform_torque_limit,
)
from parallelgrasp.workspace import orientation_slice, reachable_grasps

from .builders import paper_hand

PAPER_POSE = ["--pose", "0.1", "0", "1.0", "0", "0.2", "0"]


@pytest.fixture(scope="module")
def grasps():
    return reachable_grasps(paper_hand(), orientation_slice(15).poses, "closed_form")[1]


def _solve(grasps, **options):
    return solve_statics(
        paper_hand(), grasps.joint_angles, grasps.screws, grasps.positions,
        grasps.contact_points, jacobians=grasps.jacobians, **options,
    )  # fmt: skip


def _limits(free, seed):
    """Per-actuator limits between the 30 % and 90 % quantiles of each actuator's torques."""
    rng = np.random.default_rng(seed)
    torques = np.abs(free.actuation_torques[free.feasible])
    return tuple(
        float(np.quantile(torques[:, i], rng.uniform(0.3, 0.9))) for i in range(torques.shape[1])
    )


def test_limit_values_are_checked_and_described():
    assert check_torque_limit(2) == 2.0 and check_torque_limit([1, 2]) == (1.0, 2.0)
    assert check_torque_limit(None) is None
    np.testing.assert_array_equal(actuator_limits(0.5, 3), [0.5, 0.5, 0.5])
    np.testing.assert_array_equal(actuator_limits((1, 2, 3), 3), [1, 2, 3])
    with pytest.raises(InvalidInput, match="expected one number or 3"):
        actuator_limits((1, 2), 3)
    for bad in (0, -1, float("nan"), [1, -2], []):
        with pytest.raises(InvalidInput, match="torque limit"):
            check_torque_limit(bad)
    with pytest.raises(InvalidInput, match="the design kernel takes one limit"):
        uniform_torque_limit((1.0, 2.0), "the design kernel")
    assert limit_text(0.36) == "0.36" and limit_text((2.45, 1.4)) == "(2.45, 1.4) per actuator"


def test_square_and_conic_agree_pair_by_pair_under_per_actuator_limits(grasps):
    free = _solve(grasps)
    assert free.solver == "square" and free.feasible.sum() > 20
    limits = _limits(free, 7)
    square = _solve(grasps, torque_limit=limits)
    conic = _solve(grasps, torque_limit=limits, solver="conic")
    assert square.solver == "square" and conic.solver == "conic"
    assert square.torque_limit == limits and conic.torque_limit == limits
    # the test done independently: every actuator against its own limit
    expected = (np.abs(free.actuation_torques) <= np.array(limits)).all(axis=1) & free.feasible
    np.testing.assert_array_equal(square.feasible, expected)
    np.testing.assert_array_equal(conic.feasible, square.feasible)
    np.testing.assert_array_equal(conic.limit_blocks, square.limit_blocks)
    assert square.limit_blocks.sum() > 0 and square.feasible.sum() > 0
    # one limit for all, and a list of that value: the same problem
    one = _solve(grasps, torque_limit=max(limits))
    same = _solve(grasps, torque_limit=[max(limits)] * 6)
    assert same.torque_limit == max(limits)
    np.testing.assert_array_equal(one.feasible, same.feasible)


def test_redundant_actuation_honours_each_actuators_own_limit(grasps):
    free = _solve(grasps, actuation="full")
    limits = np.full(9, 1.5 * float(np.median(free.max_actuation_torque[free.feasible])))
    limits[0::3] = 0.1  # weak base motors (those of the free solutions need up to ~0.2)
    limited = _solve(grasps, actuation="full", torque_limit=limits)
    held = limited.feasible
    assert 0 < held.sum() < free.feasible.sum()
    assert not np.any(held & ~free.feasible)
    assert np.all(np.abs(limited.actuation_torques[held]) <= limits * (1 + 1e-7))
    assert np.all(limited.equilibrium_residual()[held] < 1e-8)
    # Doubling every limit can only add grasps.
    looser = _solve(grasps, actuation="full", torque_limit=2 * limits)
    assert not np.any(held & ~looser.feasible) and looser.feasible.sum() >= held.sum()
    # Where the limits alone make a grasp infeasible, the result says so.
    lost = free.feasible & ~held
    assert lost.any() and np.all(limited.limit_blocks[lost])


def test_cli_per_actuator_limit_text_and_json(capsys):
    limit = "10,10,10,10,10,0.1"  # only the sixth actuator (finger 3's cable) is tight
    assert main(["statics", *PAPER_POSE, "--torque-limit", limit]) == 0
    out = capsys.readouterr().out
    assert "torque limit (10, 10, 10, 10, 10, 0.1) per actuator" in out
    reason = next(line for line in out.splitlines() if line.startswith("infeasible because"))
    assert "finger3_cable_motor" in reason and "above 0.1" in reason
    assert "finger1" not in reason  # the others are within their limits
    assert main(["statics", *PAPER_POSE, "--torque-limit", limit, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["parameters"]["torque_limit"] == [10, 10, 10, 10, 10, 0.1]
    assert out["torque_limit_blocks"] and not out["within_torque_limit"]
    for bad, message in (("1,2", "expected one number or 6"), ("1,x", "numbers separated")):
        assert main(["statics", *PAPER_POSE, "--torque-limit", bad]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0]
    assert main(["statics", *PAPER_POSE, "--actuation", "full", "--torque-limit", "1,2,3"]) == 2
    assert "expected one number or 9 (one an actuator of --actuation full)" in (
        capsys.readouterr().err
    )


def test_spring_overrides_follow_the_model(capsys):
    from parallelgrasp.model import load_hand

    hand = paper_hand()
    with pytest.raises(UnknownParameter, match="'K4'"):
        hand_design(hand, {"K4": 1.0})
    assert main(["statics", *PAPER_POSE, "--K4", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown parameter 'K4'" in err[0]
    assert main(["statics", *PAPER_POSE, "--spring", "K3=1.5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["parameters"]["K3"] == 1.5
    for flags, message in (
        (["--spring", "K3"], "expected NAME=VALUE"),
        (["--spring", "K3=1", "--K3", "2"], "K3 given twice"),
        (["--spring", "K3=abc"], "K3: invalid float"),
        (["--spring", "stiffness=1"], "unknown parameter 'stiffness'"),
    ):
        assert main(["statics", *PAPER_POSE, *flags]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], (flags, err)
    allegro = load_hand("allegro")  # four joints a finger: K4 and delta4 exist
    design = hand_design(allegro, {"K4": 0.25, "delta4": 0.3})
    fourth = np.array([len(c) == 4 for c in allegro.finger_columns]).repeat(4)
    position = np.concatenate([np.arange(4)] * 4)
    np.testing.assert_array_equal(design.stiffness, np.where(position == 3, 0.25, 0.0))
    assert fourth.all() and design.describe()["K4"] == 0.25
    np.testing.assert_array_equal(design.rest_angles[position == 3], 0.3)
