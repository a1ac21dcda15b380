"""Robust feasibility over a box of loads, and the disturbance margin."""

import dataclasses
import functools
import json

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.errors import InvalidInput
from parallelgrasp.statics import (
    Load,
    LoadBox,
    disturbance_margin,
    robust_feasibility,
    solve_problem,
    solve_statics,
)
from parallelgrasp.statics.margin import margin_directions
from parallelgrasp.workspace import make_slice, map_workspace
from tests.builders import paper_hand

NOMINAL = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
FORCE_BOX = LoadBox(np.array([0.2, 0.2, 0.2, 0.0, 0.0, 0.0]))


@functools.cache
def slice_map(point="object", torque_limit=None):
    hand = paper_hand()
    return map_workspace(
        hand, make_slice(hand, "orientation", 31), load=Load(NOMINAL, point),
        torque_limit=torque_limit,
    )  # fmt: skip


def loads_feasible(statics, rows, wrenches, point="object"):
    """``(len(rows),)`` feasibility of grasp ``rows[i]`` under load ``wrenches[i]``."""
    problem = statics.problem.rows(np.asarray(rows))
    positions = problem.positions
    palm = [Load(w, point).about_palm(p[None])[0] for w, p in zip(wrenches, positions, strict=True)]
    problem = dataclasses.replace(problem, external_wrench=np.array(palm))
    return solve_problem(problem, statics.solver).feasible


def test_load_box_checks_its_input():
    with pytest.raises(InvalidInput, match="load box: half-widths must be finite and >= 0"):
        LoadBox(np.array([0.1, 0, 0, 0, 0, -1.0]))
    with pytest.raises(InvalidInput, match="expected 6 half-widths"):
        LoadBox(np.zeros(5))
    box = LoadBox(np.array([0.1, 0, 0.3, 0, 0, 0]))
    offsets = box.offsets()
    assert offsets.shape == (4, 6)
    assert {tuple(o) for o in offsets[:, [0, 2]]} == {(a, b) for a in (-0.1, 0.1) for b in
                                                      (-0.3, 0.3)}  # fmt: skip


def test_a_zero_box_gives_exactly_the_nominal_feasible_set():
    nominal = slice_map()
    hand = paper_hand()
    zero = map_workspace(
        hand, nominal.slice, load=nominal.load, grasps=nominal.grasps, load_box=LoadBox(np.zeros(6))
    )
    assert np.array_equal(zero.feasible, nominal.feasible)
    assert zero.feasible_count > 0


@pytest.mark.parametrize("point", ["object", "palm"])
def test_the_robust_set_is_inside_the_nominal_one_and_shrinks_as_the_box_grows(point):
    nominal = slice_map(point)
    hand = paper_hand()
    previous = nominal.feasible
    counts = []
    for scale in (0.05, 0.1, 0.2, 0.4):
        robust = map_workspace(
            hand, nominal.slice, load=nominal.load, grasps=nominal.grasps,
            load_box=LoadBox(scale * np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])),
        )  # fmt: skip
        assert not np.any(robust.feasible & ~previous)  # a bigger box holds no new grasp
        previous = robust.feasible
        counts.append(robust.feasible_count)
    assert counts[0] > counts[-1]  # and it does remove some (the test can fail)
    assert counts[0] <= nominal.feasible_count


def test_the_vertices_decide_a_dense_sample_of_the_box():
    statics = slice_map().statics
    robust = robust_feasibility(statics, FORCE_BOX)
    rng = np.random.default_rng(3)
    held = np.flatnonzero(robust.feasible)
    lost = np.flatnonzero(statics.feasible & ~robust.feasible)
    assert held.size and lost.size
    for row in held[:: max(1, held.size // 6)]:  # every sampled interior load is held
        offsets = rng.uniform(-1, 1, (300, 6)) * FORCE_BOX.half_widths
        assert loads_feasible(statics, [row] * 300, NOMINAL + offsets).all()
    for row in lost[:: max(1, lost.size // 6)]:  # the failing vertex really fails
        vertex = robust.first_failing_vertex[row]
        assert not loads_feasible(statics, [row], [NOMINAL + robust.offsets[vertex]])[0]


def test_the_affine_square_path_agrees_with_the_conic_path_per_vertex():
    mapped = slice_map()
    g = mapped.grasps
    rows = np.arange(0, len(g.indices), 3)
    hand = paper_hand()
    args = (hand, g.joint_angles[rows], g.screws[rows], g.positions[rows], g.contact_points[rows])
    square = robust_feasibility(solve_statics(*args, jacobians=g.jacobians[rows]), FORCE_BOX)
    conic = robust_feasibility(
        solve_statics(*args, jacobians=g.jacobians[rows], solver="conic"), FORCE_BOX
    )
    assert square.method.startswith("square") and conic.method == "conic per vertex"
    assert square.feasible.sum() > 0
    assert np.array_equal(square.vertex_feasible, conic.vertex_feasible)


@pytest.mark.parametrize("torque_limit", [None, 3.0])
def test_the_margin_is_the_distance_to_the_nearest_load_not_held(torque_limit):
    statics = slice_map(torque_limit=torque_limit).statics
    parts = margin_directions(statics)
    margin = disturbance_margin(statics)
    rows = np.flatnonzero(statics.feasible)[::7]
    assert rows.size >= 5
    rng = np.random.default_rng(1)
    for part, offset in (("force", 0), ("moment", 3)):
        radius, direction = parts[part]
        assert np.array_equal(radius, getattr(margin, part))
        # 1e-7 relative: the radius is exact up to rounding; the ray crosses the boundary there
        for scale, expected in ((1 - 1e-7, True), (1 + 1e-7, False)):
            wrenches = np.tile(NOMINAL, (len(rows), 1))
            wrenches[:, offset : offset + 3] += scale * radius[rows, None] * direction[rows]
            assert np.array_equal(loads_feasible(statics, rows, wrenches), [expected] * len(rows))
        # bisection over loads on the ball's surface: no direction finds a nearer boundary
        for row in rows[:3]:
            directions = rng.normal(size=(64, 3))
            directions /= np.linalg.norm(directions, axis=1, keepdims=True)
            low, high = np.zeros(64), np.full(64, 4.0 * radius[row] + 1.0)
            for _ in range(40):
                middle = 0.5 * (low + high)
                wrenches = np.tile(NOMINAL, (64, 1))
                wrenches[:, offset : offset + 3] += middle[:, None] * directions
                ok = loads_feasible(statics, [row] * 64, wrenches)
                low, high = np.where(ok, middle, low), np.where(ok, high, middle)
            assert low.min() >= radius[row] * (1 - 1e-9)


def test_the_margin_is_zero_where_the_nominal_grasp_is_infeasible_and_bounds_hold():
    statics = slice_map().statics
    margin = disturbance_margin(statics)
    infeasible = ~statics.feasible
    assert infeasible.any()
    assert np.all(margin.force[infeasible] == 0) and np.all(margin.moment[infeasible] == 0)
    assert np.all(margin.force[statics.feasible] > 0)
    assert np.all(margin.cone_jacobian <= margin.force * (1 + 1e-12))  # a lower bound
    # a box whose vertices sit inside the force ball is held: the two agree
    rows = np.flatnonzero(statics.feasible)
    radius = margin.force[rows].min()
    box = LoadBox(np.r_[np.full(3, 0.999 * radius / np.sqrt(3)), np.zeros(3)])
    assert robust_feasibility(statics.rows(rows), box).feasible.all()


def test_workspace_json_keeps_its_keys_and_adds_the_load_box(capsys):
    base = ["workspace", "orientation", "--resolution", "21", "--json"]
    assert main(base) == 0
    plain = json.loads(capsys.readouterr().out)
    assert main(base + ["--load-box", "0.1", "0.1", "0.1", "0", "0", "0"]) == 0
    boxed = json.loads(capsys.readouterr().out)
    assert set(boxed) == set(plain) | {"load_box"}
    assert boxed["load_box"]["vertex_count"] == 8
    assert boxed["load_box"]["nominal_feasible_count"] == plain["feasible_count"]
    assert boxed["feasible_count"] <= plain["feasible_count"]
    assert main(base + ["--load-box", "0.1", "0", "0", "0", "0", "-1"]) == 2
    assert "--load-box: half-widths must be finite and >= 0" in capsys.readouterr().err
