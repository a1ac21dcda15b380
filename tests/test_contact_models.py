"""A contact model is one class: a third one, defined here alone, solved through every solver."""

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest
from scipy.optimize import linprog

from parallelgrasp.design.affine import BASIS, affine_statics
from parallelgrasp.statics import (
    ContactModel,
    PointContact,
    SoftContact,
    hand_design,
    in_cone,
    solve_problem,
    solve_statics,
)
from parallelgrasp.workspace import make_slice, reachable_grasps

from .builders import paper_hand


@dataclass(frozen=True)
class PyramidContact(ContactModel):
    """A point contact whose Coulomb cone is linearised: an inscribed pyramid of ``edges``.

    Facet i: ``mu cos(pi / edges) f_n - (cos a_i f_t1 + sin a_i f_t2) >= 0``, a_i = 2 pi i /
    edges: the polygon inscribed in the cone's circle, so its set lies inside the cone's.
    """

    name: ClassVar[str] = "pyramid"
    edges: int = 4

    def basis(self):
        return PointContact().basis()

    def cone(self, friction):
        angles = 2 * np.pi * np.arange(self.edges) / self.edges
        rows = np.c_[
            np.full(self.edges, friction * np.cos(np.pi / self.edges)),
            -np.cos(angles),
            -np.sin(angles),
        ]
        return np.zeros((0, 3)), rows


def facets_hold(wrenches, model, friction):
    """The pyramid's rows written out again here: every facet's value >= 0."""
    angles = 2 * np.pi * np.arange(model.edges) / model.edges
    value = (
        friction * np.cos(np.pi / model.edges) * wrenches[..., :1]
        - np.cos(angles) * wrenches[..., 1:2]
        - np.sin(angles) * wrenches[..., 2:3]
    )
    return (value >= -1e-9).all(axis=-1)


@pytest.fixture(scope="module")
def grasps():
    hand = paper_hand()
    return hand, reachable_grasps(hand, make_slice(hand, "orientation", 21).poses)[1]


def statics(hand, grasps, **options):
    return solve_statics(
        hand,
        grasps.joint_angles,
        grasps.screws,
        grasps.positions,
        grasps.contact_points,
        jacobians=grasps.jacobians,
        **options,
    )


def test_a_pyramid_contact_is_solved_by_the_square_and_the_conic_solver_alike(grasps):
    hand, grasps = grasps
    pyramid = PyramidContact(6)
    square = statics(hand, grasps, contact=pyramid)
    assert square.solver == "square"  # three force components, six actuators
    conic = solve_problem(square.problem, "conic")
    np.testing.assert_array_equal(square.feasible, conic.feasible)
    held = square.feasible
    np.testing.assert_allclose(
        square.actuation_torques[held], conic.actuation_torques[held], rtol=1e-9, atol=1e-9
    )
    assert facets_hold(square.contact_wrenches[held], pyramid, hand.friction).all()
    # the inscribed pyramid holds a subset of what the cone holds, and most of it at 64 edges
    point = statics(hand, grasps, contact=PointContact())
    assert held.any() and not (held & ~point.feasible).any()
    fine = statics(hand, grasps, contact=PyramidContact(64)).feasible
    assert fine.sum() >= 0.97 * point.feasible.sum() and fine.sum() > held.sum()


def test_a_pyramid_contact_under_full_actuation_is_the_linear_program_of_its_rows(grasps):
    """The barrier with linear cone rows only (no second-order cone) against scipy's LP."""
    hand, grasps = grasps
    pyramid = PyramidContact(4)
    result = statics(hand, grasps, contact=pyramid, actuation="full", torque_limit=2.5)
    assert result.solver == "conic"
    problem = result.problem
    matrix, rhs = problem.equality_system()
    n, a = problem.finger_count, problem.actuation.count
    rows = np.random.default_rng(3).choice(len(rhs), 40, replace=False)
    agreed = 0
    for i in rows:
        # x = (lambda, e, t): min t, A x = b, -t <= e <= t, every facet >= 0, t <= limit
        size = 3 * n + a + 1
        facets = np.zeros((n * pyramid.edges, size))
        facet_rows = pyramid.cone(problem.friction)[1]
        for k in range(n):
            facets[k * pyramid.edges : (k + 1) * pyramid.edges, 3 * k : 3 * k + 3] = -facet_rows
        box = np.zeros((2 * a, size))
        box[:a, 3 * n : 3 * n + a], box[a:, 3 * n : 3 * n + a] = np.eye(a), -np.eye(a)
        box[:, -1] = -1.0
        solution = linprog(
            np.r_[np.zeros(size - 1), 1.0],
            A_ub=np.vstack([facets, box]),
            b_ub=np.zeros(len(facets) + 2 * a),
            A_eq=np.c_[matrix[i], np.zeros(len(rhs[i]))],
            b_eq=rhs[i],
            bounds=[(None, None)] * (size - 1) + [(0, 2.5)],
            method="highs",
        )
        optimum = solution.fun if solution.status == 0 else None
        if optimum is not None and optimum < 2.5 * (1 - 1e-6):
            assert result.feasible[i]
            assert result.max_actuation_torque[i] == pytest.approx(optimum, rel=1e-6)
            agreed += 1
        elif optimum is None:
            assert not result.feasible[i]
    assert agreed > 10  # most of the sample is held: the comparison is exercised


def test_the_one_cone_test_reads_the_model():
    wrench = np.array([[1.0, 0.55, 0.2]])  # |f_t| = 0.585 < 0.7: in the cone; a facet at 0.495
    assert in_cone(wrench, PointContact(), 0.7).all()
    assert not in_cone(wrench, PyramidContact(4), 0.7).any()
    assert in_cone(np.array([[1.0, 0.0, 0.0, 0.01]]), SoftContact(0.05), 0.7).all()
    assert not in_cone(np.array([[1.0, 0.0, 0.0, 0.06]]), SoftContact(0.05), 0.7).any()  # > gamma
    assert not in_cone(np.array([[np.nan, 0.0, 0.0]]), PointContact(), 0.7).any()


def test_affine_rows_are_the_problem_s_solution_and_cone(grasps):
    """The design search's rows, evaluated at a design, against the grasp problem solved there."""
    hand, grasps = grasps
    parameters = {"K2": 0.45, "delta2": 0.11, "K3": 2.38, "delta3": 0.0, "r": 0.63}
    design = hand_design(hand, parameters)
    affine = affine_statics(
        hand,
        grasps.joint_angles,
        grasps.screws,
        grasps.positions,
        grasps.contact_points,
        parameters["r"],
        statics(hand, grasps).problem.load,
        hand_design(hand),
        jacobians=grasps.jacobians,
    )
    x = np.array([1.0, 0.45, 0.45 * 0.11, 2.38, 0.0])
    assert len(x) == len(BASIS)
    values = affine.coefficients @ x  # (N, Q)
    solved = statics(hand, grasps, design=design)
    np.testing.assert_array_equal(affine.valid, ~solved.singular)
    ok = affine.valid
    c, a, n = affine.cable_count, affine.actuator_count, affine.finger_count
    cables = solved.problem.actuation.pull_only
    np.testing.assert_allclose(values[ok, :c], solved.efforts[ok][:, cables], atol=1e-9)
    np.testing.assert_allclose(values[ok, c : c + a], solved.actuation_torques[ok], atol=1e-9)
    cone = solved.contact_wrenches @ solved.problem.cone()[0].T  # (N, n, 3): w = S lambda
    np.testing.assert_allclose(values[ok, c + a : c + a + n], cone[ok, :, 0], atol=1e-9)
    tails = values[ok, c + a + n :].reshape(-1, n, 2)
    np.testing.assert_allclose(tails, cone[ok, :, 1:], atol=1e-9)
    feasible = affine.evaluate(np.array([[0.45, 0.11, 2.38, 0.0]]))[0][:, 0]
    np.testing.assert_array_equal(feasible, solved.feasible)
