"""Robust feasibility: a grasp that holds every load of a box, the actuation adapting per load.

The motors are torque-controlled, so for each load of the box the grasp may use its own
efforts. The loads ``w`` a grasp holds form the set ``{w : A x = b(w), x in C}`` with ``C``
convex (cones, pulling cables, torque limits) and ``b`` affine in ``w``: the projection of a
convex set, hence convex. A convex set that holds the ``2^k`` vertices of a box holds the whole
box, so checking the vertices is exact (not a sample).

Two ways, one formulation:

- square problems (eq. 6): the efforts and contact wrenches are affine in the load. One
  6 x 6 solve per grasp for the nominal load and the ``k`` unit loads along the box's
  non-zero axes gives every vertex by combination (:func:`.square.square_solution`);
- every other problem: the general conic solver (:mod:`.general`) per vertex, all vertices
  of all grasps in one batch.

Both use the one feasibility test of :func:`.result.assess`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .conic import solve_conic
from .load import Load, LoadBox, unit_loads
from .problem import GraspProblem
from .result import StaticsResult, assess
from .square import square_solution


@dataclass(frozen=True)
class RobustFeasibility:
    """Which grasps hold every load of a box.

    Attributes:
        box: the half-widths.
        offsets: ``(V, 6)`` the vertices' offsets from the nominal load, in its reading (palm
            axes, the moment about its ``point``).
        vertex_feasible: ``(N, V)`` boolean, per grasp and vertex: the grasp holds the load
            at vertex v.
        feasible: ``(N,)`` nominal feasible and every vertex feasible.
        nominal_feasible: ``(N,)`` feasible under the nominal load alone.
        method: ``"nominal"`` (a zero box), ``"square, affine in the load"`` or ``"conic
            per vertex"``.
    """

    box: LoadBox
    offsets: np.ndarray
    vertex_feasible: np.ndarray
    feasible: np.ndarray
    nominal_feasible: np.ndarray
    method: str

    def rows(self, rows: np.ndarray) -> RobustFeasibility:
        """The robust feasibility of some grasps."""
        return dataclasses.replace(
            self,
            vertex_feasible=self.vertex_feasible[rows],
            feasible=self.feasible[rows],
            nominal_feasible=self.nominal_feasible[rows],
        )

    @property
    def first_failing_vertex(self) -> np.ndarray:
        """``(N,)`` index of the first vertex the grasp does not hold; -1 if it holds all."""
        failing = ~self.vertex_feasible
        return np.where(failing.any(axis=1), failing.argmax(axis=1), -1)

    def describe(self, load: Load) -> dict[str, object]:
        """The box, its vertex loads and how they were checked (for JSON)."""
        return {
            "half_widths": self.box.half_widths,
            "vertex_count": len(self.offsets),
            "vertices": [v.wrench for v in self.box.vertices(load)],
            "load_point": load.point,
            "method": self.method,
        }


def load_directions(problem: GraspProblem, axes: np.ndarray) -> np.ndarray:
    """``(N, 6, k)`` unit loads along ``axes`` in the problem's load reading, palm frame."""
    point = problem.load.point
    columns = [load.about_palm(problem.positions) for load in unit_loads(axes, point)]
    return np.stack(columns, axis=2) if columns else np.zeros((problem.batch, 6, 0))


def with_loads(problem: GraspProblem, loads: list[Load]) -> GraspProblem:
    """The problem of every grasp under every load, rows grasp-major ``(N V)``."""
    count = len(loads)
    stacked = problem.rows(np.repeat(np.arange(problem.batch), count))
    wrenches = np.stack([load.about_palm(problem.positions) for load in loads], axis=1)
    return dataclasses.replace(stacked, external_wrench=wrenches.reshape(-1, 6))


def _square_vertices(problem: GraspProblem, box: LoadBox) -> np.ndarray:
    """``(N, V)`` vertex feasibility of a square problem by combining unit-load responses."""
    solution = square_solution(problem, load_directions(problem, box.axes))
    coefficients = box.signs * box.half_widths[box.axes]  # (V, k)
    batch, count = problem.batch, len(coefficients)
    efforts = solution.efforts[:, None] + np.einsum(
        "nak,vk->nva", solution.efforts_per_load, coefficients
    )
    wrenches = solution.wrenches[:, None] + np.einsum(
        "nqck,vk->nvqc", solution.wrenches_per_load, coefficients
    )
    solved = np.repeat(~solution.singular, count)
    test = assess(
        problem,
        efforts.reshape(batch * count, efforts.shape[-1]),
        wrenches.reshape(batch * count, problem.finger_count, wrenches.shape[-1]),
        solved,
    )
    return test.feasible.reshape(batch, count)


def robust_feasibility(nominal: StaticsResult, box: LoadBox | None) -> RobustFeasibility:
    """Which of the grasps solved in ``nominal`` hold every load of ``box``.

    The solver is the nominal result's: the square fast path (affine combination) where it
    solved the square problem, the conic solver per vertex otherwise.

    Args:
        nominal: the statics under the nominal load (its problem, load and solver are used).
        box: the half-widths around the nominal load; None or zero for the nominal load only.
    """
    problem = nominal.problem
    box = box if box is not None else LoadBox(np.zeros(6))
    held = nominal.feasible.copy()
    if box.is_zero:
        return RobustFeasibility(box, np.zeros((1, 6)), held[:, None], held, held, "nominal")
    if nominal.solver == "square":
        vertices, method = _square_vertices(problem, box), "square, affine in the load"
    else:
        loads = box.vertices(problem.load)
        solved = solve_conic(with_loads(problem, loads))
        vertices = solved.feasible.reshape(problem.batch, len(loads))
        method = "conic per vertex"
    return RobustFeasibility(
        box, box.offsets(), vertices, held & vertices.all(axis=1), held, method
    )
