"""One grasp problem under every solver: square vs general, soft contact, provenance."""

import dataclasses
import functools
import json

import numpy as np
import pytest

from parallelgrasp import PAPER_LOAD, make_slice, map_workspace
from parallelgrasp.cli import main
from parallelgrasp.errors import InvalidInput
from parallelgrasp.screws import finger_jacobians
from parallelgrasp.statics import (
    PointContact,
    SoftContact,
    build_problem,
    contact_model,
    hand_actuation,
    hand_design,
    solve_problem,
    solve_statics,
)
from parallelgrasp.statics.contact import in_cone
from parallelgrasp.statics.reduction import reduce_equalities
from parallelgrasp.workspace import reachable_grasps

from . import conic_reference
from .builders import paper_hand, variant_hand

# The square solve and the null-space solve round differently; both errors grow like
# cond(A) |x| 1e-16 with cond <= 1e6 (the singular threshold): 1e-9 relative to max(1, |x|).
AGREEMENT = 1e-9
EQUILIBRIUM = 1e-9
GAMMAS = (0.0, 0.005, 0.02, 0.05, 0.1)
FULL_LIMIT = 2.0  # [torque] a full-actuation limit that blocks most of the orientation slice
# Where the barrier and clarabel may call a grasp differently: this close to the boundary, in
# the grasp's own units (its largest load or spring torque; conic_reference.depth). The
# barrier's phase I decides by the sign of a slack it finds to a gap of 1e-9 (barrier.minimise),
# clarabel to 1e-10: 1e-8 covers both. Measured at the resolution-61 slices: no grasp nearer
# the boundary than 1.9e-4, and no disagreement.
BOUNDARY = 1e-8


@functools.cache
def slice_grasps(name, resolution=None):
    hand = paper_hand()
    return hand, reachable_grasps(hand, make_slice(hand, name, resolution).poses)[1]


def solve(grasps, **options):
    hand = paper_hand()
    return solve_statics(
        hand,
        grasps.joint_angles,
        grasps.screws,
        grasps.positions,
        grasps.contact_points,
        jacobians=grasps.jacobians,
        **options,
    )


@pytest.mark.parametrize("name", ["orientation", "position"])
def test_general_path_equals_the_square_path_on_the_default_slices(name):
    _, grasps = slice_grasps(name)
    square = solve(grasps, solver="square")
    general = solve(grasps, solver="conic")
    assert square.solver == "square" and general.solver == "conic"
    assert square.feasible.sum() > 1000
    assert np.array_equal(square.feasible, general.feasible)
    assert np.array_equal(square.singular, general.singular)
    ok = ~square.singular
    for field in (
        "efforts",
        "actuation_torques",
        "joint_torques",
        "contact_wrenches",
        "fingertip_forces",
    ):
        ours, theirs = getattr(general, field)[ok], getattr(square, field)[ok]
        assert np.all(np.abs(ours - theirs) <= AGREEMENT * np.maximum(1.0, np.abs(theirs))), field
    assert general.equilibrium_residual()[general.feasible].max() < EQUILIBRIUM


def test_screw_jacobian_is_the_grasp_matrix_times_the_inverse_hand_jacobian():
    hand, grasps = slice_grasps("orientation", 31)
    for method in ("pinocchio", "closed_form"):
        jacobians, _ = finger_jacobians(hand, grasps.joint_angles, method)
        problem = build_problem(
            hand,
            grasps.joint_angles,
            jacobians,
            grasps.positions,
            grasps.contact_points,
            hand_design(hand),
            PAPER_LOAD,
            hand_actuation(hand),
            PointContact(),
        )
        screws = problem.grasp_matrix @ np.linalg.inv(problem.hand_jacobian).transpose(0, 2, 1)
        assert np.abs(screws - grasps.screws).max() < 1e-9, method


def test_closed_form_jacobians_match_pinocchio_and_finite_differences():
    hand, grasps = slice_grasps("orientation", 15)
    angles = grasps.joint_angles
    closed, tips = finger_jacobians(hand, angles, "closed_form")
    pinocchio, pin_tips = finger_jacobians(hand, angles, "pinocchio")
    assert np.abs(closed - pinocchio).max() < 1e-12
    assert np.abs(tips - pin_tips).max() < 1e-12
    step = 1e-6  # central differences: truncation ~1e-12, rounding ~1e-10
    for j in range(hand.joint_count):
        shift = np.zeros(hand.joint_count)
        shift[j] = step
        ahead = finger_jacobians(hand, angles + shift, "closed_form")[1]
        behind = finger_jacobians(hand, angles - shift, "closed_form")[1]
        k, column = divmod(j, 3)
        numeric = (ahead[:, k] - behind[:, k]) / (2 * step)
        assert np.abs(numeric - closed[:, k, :3, column]).max() < 1e-7


@functools.cache
def soft_results(name):
    _, grasps = slice_grasps(name, 61 if name == "orientation" else 21)
    point = solve(grasps)
    return point, {gamma: solve(grasps, contact=SoftContact(gamma)) for gamma in GAMMAS}


@pytest.mark.parametrize("name", ["orientation", "position"])
def test_soft_contact_grows_the_feasible_set_from_the_point_contact_one(name):
    point, soft = soft_results(name)
    assert np.array_equal(soft[0.0].feasible, point.feasible)  # gamma = 0 is the point contact
    counts = [int(soft[g].feasible.sum()) for g in GAMMAS]
    assert counts == sorted(counts) and counts[-1] > counts[0]
    for smaller, larger in zip(GAMMAS, GAMMAS[1:], strict=False):
        assert not np.any(soft[smaller].feasible & ~soft[larger].feasible)


@pytest.mark.parametrize("name", ["orientation", "position"])
def test_soft_solutions_are_in_equilibrium_and_inside_their_cones(name):
    _, soft = soft_results(name)
    for gamma in GAMMAS[1:]:
        result = soft[gamma]
        ok = result.feasible
        assert result.contact_wrenches.shape[2] == 4
        assert result.equilibrium_residual()[ok].max() < EQUILIBRIUM
        assert result.fingertip_wrench_residual()[ok].max() < EQUILIBRIUM
        assert in_cone(result.contact_wrenches[ok], result.contact_model, result.friction).all()
        assert np.all(result.efforts[ok][:, result.problem.actuation.pull_only] > 0)
        assert np.abs(result.contact_wrenches[ok][..., 3]).max() > 0  # moments are used


@functools.cache
def barrier_case(name):
    """The resolution-61 orientation slice solved by the barrier (``solver="conic"``)."""
    if name == "soft":
        return soft_results("orientation")[1][0.05]
    _, grasps = slice_grasps("orientation", 61)
    return solve(grasps, actuation="full", torque_limit=FULL_LIMIT)


@pytest.mark.parametrize("name", ["full", "soft"])
def test_the_barrier_and_clarabel_agree_on_every_grasp_of_a_slice(name):
    result = barrier_case(name)
    problem = result.problem
    assert result.solver == "conic" and problem.batch == 2156  # 3721 poses, 2156 reached
    held, optimum = conic_reference.min_max_torques(problem)
    # both outcomes, many of each (full: 242 held, soft: 706)
    assert 200 < held.sum() < problem.batch - 200, held.sum()
    if name == "full":
        assert (result.limit_blocks & ~held).sum() > 100  # the limit is what decides many
    for i in np.flatnonzero(held != result.feasible):  # none at this slice
        assert abs(conic_reference.depth(problem, i)) < BOUNDARY, i
    both = held & result.feasible
    barrier = result.max_actuation_torque[both]
    # Phase II stops at a relative gap of 1e-9, clarabel at 1e-10: they agree to ~1e-9
    # (measured: 1.1e-10 full, 1.7e-10 soft); 1e-6 leaves room.
    np.testing.assert_allclose(barrier, optimum[both], rtol=1e-6)
    # The barrier's member is admissible: its largest torque is never below the optimum.
    assert np.all(barrier >= optimum[both] * (1 - 1e-9))


def at_limit(result, rows, factor, solver):
    """``(R,)`` grasps ``rows`` of ``result`` held with factor x their min-max torque as limit."""
    held = []
    for i in rows:
        limit = float(result.max_actuation_torque[i] * factor)
        problem = dataclasses.replace(result.problem.rows([i]), torque_limit=limit)
        held.append(bool(solve_problem(problem, solver).feasible[0]))
    return np.array(held)


def test_a_grasp_whose_min_max_torque_is_the_limit_is_infeasible_for_the_barrier():
    # docs/statics.md, "Feasible at a torque limit": the barrier decides strict feasibility. Its own
    # min-max torque as the limit, or within 1e-15 relative, is infeasible; 1e-9 above it
    # (beyond its phase I gap, 1e-9 in the load's units), feasible. Measured on these 20
    # grasps: infeasible up to 1e-12 above, feasible from 1e-10 above.
    _, grasps = slice_grasps("orientation", 21)
    free = solve(grasps, actuation="full")
    rows = np.flatnonzero(free.feasible)[::7][:20]
    assert rows.size == 20
    for factor in (1 - 1e-15, 1.0, 1 + 1e-15):
        assert not at_limit(free, rows, factor, "conic").any(), factor
    assert at_limit(free, rows, 1 + 1e-9, "conic").all()
    # Where no freedom is left (the square problem), the one solution's torques are compared
    # with the limit as they are: held just above it, where the barrier calls a grasp
    # infeasible, and lost just below.
    point = solve(grasps)
    rows = np.flatnonzero(point.feasible)[::7][:20]
    for solver in ("square", "conic"):
        assert at_limit(point, rows, 1 + 1e-12, solver).all(), solver
        assert not at_limit(point, rows, 1 - 1e-12, solver).any(), solver


def test_reduction_gives_a_solution_and_an_orthonormal_null_space():
    rng = np.random.default_rng(11)
    matrix = rng.normal(size=(200, 15, 18))
    rhs = rng.normal(size=(200, 15))
    matrix[0] = 0.0  # rank deficient
    x0, null, regular = reduce_equalities(matrix, rhs)
    assert not regular[0] and regular[1:].all()
    assert np.abs(np.einsum("nij,nj->ni", matrix, x0) - rhs)[1:].max() < 1e-12
    assert np.abs(matrix @ null)[1:].max() < 1e-12
    gram = np.swapaxes(null, 1, 2) @ null
    assert np.abs(gram[1:] - np.eye(3)).max() < 1e-12


def test_full_actuation_and_torque_limit_are_recorded_and_honoured():
    _, grasps = slice_grasps("orientation", 31)
    full = solve(grasps, actuation="full")
    assert full.actuation.name == "full" and full.solver == "conic" and full.torque_limit is None
    limit = float(np.median(full.max_actuation_torque[full.feasible]))
    limited = solve(grasps, actuation="full", torque_limit=limit)
    assert limited.torque_limit == limit
    assert np.array_equal(limited.limit_blocks, full.feasible & ~limited.feasible)
    assert limited.limit_blocks.sum() > 0
    assert np.all(limited.max_actuation_torque[limited.feasible] <= limit)


def test_contact_model_input_is_checked():
    with pytest.raises(InvalidInput, match="contact: expected one of point, soft"):
        contact_model("sticky")
    with pytest.raises(InvalidInput, match="torsional friction: need a number >= 0"):
        SoftContact(-1.0)
    with pytest.raises(InvalidInput, match="a point contact transmits no moment"):
        contact_model("point", 0.1)
    with pytest.raises(InvalidInput, match="contact: expected a ContactModel"):
        solve(slice_grasps("orientation", 15)[1], contact="soft")
    _, grasps = slice_grasps("orientation", 15)
    hand = paper_hand()
    with pytest.raises(InvalidInput, match="needs the fingertip Jacobians"):
        solve_statics(
            hand,
            grasps.joint_angles,
            grasps.screws,
            grasps.positions,
            grasps.contact_points,
            contact=SoftContact(0.1),
        )
    problem = solve(grasps).problem
    with pytest.raises(InvalidInput, match="solver: expected one of"):
        solve_problem(problem, "simplex")


def test_statics_json_says_how_it_was_made(capsys):
    pose = ["--pose", "0.1", "0", "1.0", "0", "0.2", "0"]
    assert (
        main(["statics", *pose, "--contact", "soft", "--torsional-friction", "0.05", "--json"]) == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["contact_model"] == "soft" and out["torsional_friction"] == 0.05
    assert out["actuation"] == "cable" and out["solver"] == "conic"
    assert len(out["contact_wrenches"]) == 3 and len(out["contact_wrenches"][0]) == 4
    assert out["feasible"] and out["equilibrium_residual"] < EQUILIBRIUM
    assert main(["statics", *pose, "--json"]) == 0
    point = json.loads(capsys.readouterr().out)
    assert point["contact_model"] == "point" and len(point["contact_wrenches"][0]) == 3
    assert point["solver"] == "square"


def test_text_output_names_a_torque_limit_that_blocks(capsys):
    pose = ["--pose", "0.1", "0", "1.0", "0", "0.2", "0"]
    assert main(["statics", *pose, "--torque-limit", "1"]) == 0
    out = capsys.readouterr().out
    assert "infeasible because of the torque limit" in out and "feasible: False" in out
    assert main(["workspace", "orientation", "--resolution", "21", "--torque-limit", "2"]) == 0
    assert "infeasible only because of the torque limit" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--torsional-friction", "0.1"], "applies to --contact soft only"),
        (["--contact", "soft"], "needs --torsional-friction"),
        (["--contact", "soft", "--torsional-friction", "-1"], "torsional friction"),
    ],
)
def test_contact_flags_are_checked(capsys, flags, message):
    assert main(["statics", "--pose", "0", "0", "1.15", "0", "0", "0", *flags]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_indices_follow_the_actuation_and_contact(capsys):
    base = ["indices", "orientation", "--resolution", "15", "--json"]
    results = {}
    for name, extra in (
        ("cable", []),
        ("full", ["--actuation", "full"]),
        ("soft", ["--contact", "soft", "--torsional-friction", "0.05"]),
    ):
        assert main([*base, *extra]) == 0
        results[name] = json.loads(capsys.readouterr().out)
    assert results["full"]["parameters"]["actuation"] == "full"
    assert results["soft"]["parameters"]["contact_model"] == "soft"
    assert results["full"]["feasible_count"] > results["cable"]["feasible_count"]
    assert results["full"]["indices"]["det_ja"]["min"] is None  # J_a^T is 6 x 9: no det
    assert results["soft"]["feasible_count"] >= results["cable"]["feasible_count"]


@pytest.mark.parametrize("fingers", [4, 5])
def test_info_and_indices_work_for_more_fingers(capsys, fingers):
    assert main(["info", "--set", f"finger_count={fingers}"]) == 0
    assert "actuation" in capsys.readouterr().out
    assert (
        main(
            [
                "indices",
                "orientation",
                "--resolution",
                "11",
                "--set",
                f"finger_count={fingers}",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["feasible_count"] > 0


def test_workspace_records_contact_and_actuation():
    hand = variant_hand(finger_count=4)
    result = map_workspace(hand, make_slice(hand, "orientation", 11), contact=SoftContact(0.05))
    summary = result.summary()
    assert summary["contact_model"] == "soft" and summary["actuation"] == "cable"
    assert summary["parameters"]["torsional_friction"] == 0.05
    assert result.feasible_count > 0


def test_design_kernel_agrees_with_the_general_path_pair_by_pair():
    from parallelgrasp.design.affine import affine_statics
    from parallelgrasp.design.kernel import count_feasible

    hand, grasps = slice_grasps("orientation", 31)
    rows = np.random.default_rng(8).choice(len(grasps.indices), 40, replace=False)
    chosen = grasps.rows(rows)
    values = {"K2": [0.2, 1.5], "delta2": [0.0, 0.6], "K3": [0.8, 2.6], "delta3": [0.0, 0.4]}
    held = pairs = 0
    for ratio in (0.5, 1.0, 2.2):
        singles = [
            affine_statics(
                hand,
                chosen.joint_angles[[i]],
                chosen.screws[[i]],
                chosen.positions[[i]],
                chosen.contact_points[[i]],
                ratio,
                PAPER_LOAD,
                hand_design(hand),
            )
            for i in range(len(rows))
        ]
        counts = [count_feasible(a, *values.values())[0] for a in singles]
        for index in np.ndindex(2, 2, 2, 2):
            parameters = {name: values[name][k] for name, k in zip(values, index, strict=True)}
            design = hand_design(hand, {**parameters, "r": ratio})
            general = solve(chosen, design=design, solver="conic")
            kernel = np.array([c[index] for c in counts]) == 1
            assert np.array_equal(kernel, general.feasible), (ratio, parameters)
            held, pairs = held + int(kernel.sum()), pairs + len(kernel)
    assert 0.1 * pairs < held < 0.9 * pairs  # both outcomes are exercised
