"""An independent conic solver for the grasp problem: clarabel on the problem's own matrices.

The program is written here from :meth:`GraspProblem.equality_system`, the contact model's cone
scales, the actuation's reductions and pull-only cables and the torque limits, never from the
barrier solver's rows, so that it can hold the barrier (``solver="conic"``) to account.

Variables ``x = (lambda, e, t)``: the contact wrench components (contact frames), the actuator
efforts and the objective. With ``r`` the first reductions (torque of actuator i on its first
joint ``r_i e_i``) and ``w`` the cone scales:

- ``A (lambda, e) = b`` (equilibrium);
- ``w * lambda_k`` in the second-order cone ``{w0 >= |w_1:|}`` of every contact k;
- ``e_i >= 0`` for every pull-only actuator; ``|r_i e_i| <= limit_i`` with a limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import clarabel
import numpy as np
import scipy.sparse as sparse

from parallelgrasp.statics import Load

# Clarabel's default tolerances are 1e-8; tighter ones make the optimum good to ~1e-10
# relative, so a 1e-6 comparison with the barrier tests the barrier, not clarabel.
TOLERANCE = 1e-10


@dataclass(frozen=True)
class Reference:
    """Clarabel's answer for one grasp.

    Attributes:
        feasible: clarabel solved the min-max program (False: it proved it infeasible).
        min_max_torque: the smallest largest |actuation torque| (NaN where infeasible).
        status: clarabel's status, for messages.
    """

    feasible: bool
    min_max_torque: float
    status: str


def _settings():
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = TOLERANCE
    return settings


@dataclass(frozen=True)
class Program:
    """Grasp i's constraints on ``x = (lambda, e)``, in units of its largest |b| (``scale``).

    ``equality x = rhs``; ``inequality x <= bound`` (torque limits, cables pulling);
    ``cone x`` in the second-order cone of each contact, ``q`` rows a contact.
    """

    equality: np.ndarray
    rhs: np.ndarray
    inequality: np.ndarray
    bound: np.ndarray
    cone: np.ndarray
    torque: np.ndarray  # (a, c + a): the actuation torques r_i e_i
    contacts: int
    components: int
    scale: float


def program(problem, i: int, system: tuple[np.ndarray, np.ndarray] | None = None) -> Program:
    """The constraints of grasp ``i`` of ``problem``, from its matrices alone.

    ``system``: the problem's ``equality_system()``, when the caller has it already.
    """
    matrix, rhs = problem.equality_system() if system is None else system
    n, q, a = problem.finger_count, problem.components, problem.actuation.count
    c = n * q
    scale = max(float(np.abs(rhs[i]).max()), 1e-300)
    torque = np.zeros((a, c + a))
    torque[np.arange(a), c + np.arange(a)] = problem.actuation.first_reduction
    pulls = np.flatnonzero(problem.actuation.pull_only)
    inequality = [np.zeros((len(pulls), c + a))]
    inequality[0][np.arange(len(pulls)), c + pulls] = -1.0  # -e_cable <= 0
    bound = [np.zeros(len(pulls))]
    if problem.limits is not None:  # -limit <= r_i e_i <= limit
        inequality += [torque, -torque]
        bound += [np.tile(problem.limits / scale, 2)]
    cone = np.zeros((c, c + a))
    cone[np.arange(c), np.arange(c)] = np.tile(np.diag(problem.cone()[0]), n)  # diag(S)
    return Program(
        matrix[i], rhs[i] / scale, np.vstack(inequality), np.concatenate(bound), cone, torque,
        n, q, scale,
    )  # fmt: skip


def _solve(prog: Program, extra: dict, objective_sign: float):
    """Clarabel on ``prog`` with one more variable z, minimising ``objective_sign * z``.

    ``extra`` gives z's column in the equality (``"equality"``), in the inequalities
    (``"inequality"``), in each cone's first row (``"cone"``), and more rows
    ``(matrix, bound)`` of ``[x, z] <= bound`` (``"rows"``).
    """
    size = prog.equality.shape[1] + 1
    equality = np.c_[prog.equality, extra.get("equality", np.zeros(len(prog.rhs)))]
    rows, bounds = extra.get("rows", (np.zeros((0, size)), np.zeros(0)))
    inequality = np.vstack(
        [np.c_[prog.inequality, extra.get("inequality", np.zeros(len(prog.bound)))], rows]
    )
    first = np.zeros(len(prog.cone))
    first[:: prog.components] = extra.get("cone", 0.0)
    cone = -np.c_[prog.cone, -first]  # s = -(cone x) + first z: (w0 l0 - z, w1 l1, ...)
    cones = [clarabel.ZeroConeT(len(prog.rhs)), clarabel.NonnegativeConeT(len(inequality))]
    cones += [clarabel.SecondOrderConeT(prog.components)] * prog.contacts
    objective = np.zeros(size)
    objective[-1] = objective_sign
    solver = clarabel.DefaultSolver(
        sparse.csc_matrix((size, size)), objective,
        sparse.csc_matrix(np.vstack([equality, inequality, cone])),
        np.concatenate([prog.rhs, prog.bound, bounds, np.zeros(len(prog.cone))]), cones,
        _settings(),
    )  # fmt: skip
    return solver.solve()


def _status(solution, what: str) -> bool:
    """True if solved, False if proved infeasible; anything else is a test failure."""
    if solution.status == clarabel.SolverStatus.Solved:
        return True
    if solution.status == clarabel.SolverStatus.PrimalInfeasible:
        return False
    raise AssertionError(f"{what}: clarabel ended with {solution.status}")


def min_max_torque(problem, i: int, system=None) -> Reference:
    """Clarabel's feasibility and min-max |actuation torque| of grasp ``i`` of ``problem``."""
    prog = program(problem, i, system)
    a = len(prog.torque)
    up = np.c_[prog.torque, -np.ones(a)]  # r e - t <= 0
    down = np.c_[-prog.torque, -np.ones(a)]  # -r e - t <= 0
    solution = _solve(prog, {"rows": (np.vstack([up, down]), np.zeros(2 * a))}, 1.0)
    if _status(solution, f"grasp {i}"):
        return Reference(True, solution.obj_val * prog.scale, str(solution.status))
    return Reference(False, float("nan"), str(solution.status))


def min_max_torques(problem) -> tuple[np.ndarray, np.ndarray]:
    """``(N,)`` clarabel's feasibility and min-max |actuation torque| (NaN: infeasible)."""
    system = problem.equality_system()
    answers = [min_max_torque(problem, i, system) for i in range(problem.batch)]
    return np.array([a.feasible for a in answers]), np.array([a.min_max_torque for a in answers])


def depth(problem, i: int, cap: float = 1.0) -> float:
    """The largest s (<= cap) with every cone, cable and limit met with slack s, scaled units.

    Positive: grasp i is strictly feasible, s from the boundary; negative: infeasible, every
    constraint must be relaxed by -s to be met. Slack in the cones is on ``mu f_n``, as the
    barrier's phase I measures it; units of the grasp's largest load or spring torque.
    """
    prog = program(problem, i)
    size = prog.equality.shape[1] + 1
    top = np.zeros((1, size))
    top[0, -1] = 1.0  # s <= cap: without a limit, squeezing could deepen without end
    solution = _solve(
        prog,
        {"inequality": np.ones(len(prog.bound)), "cone": 1.0, "rows": (top, np.array([cap]))},
        -1.0,
    )
    # Always feasible (s can be made negative enough); "almost solved" is close enough for a
    # distance that is only measured (clarabel's reduced accuracy is about 1e-8).
    solved = (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved)
    assert solution.status in solved, f"grasp {i}'s depth: clarabel ended with {solution.status}"
    return -solution.obj_val


def ray_length(problem, i: int, axes, direction, cap: float, system=None) -> float:
    """Clarabel's largest t (<= cap) such that grasp i holds its load offset by ``t u``.

    The exact answer a bisection on "is the load held?" converges to, found as one program:
    ``A x = b - t (D u, 0)``, ``D u`` the offset ``u`` along the load components ``axes`` in the
    problem's load reading (moments about the object centre or the palm origin), palm frame.

    Args:
        problem: the grasps.
        i: the grasp.
        axes: three load components (0-2 the force, 3-5 the moment).
        direction: ``(3,)`` unit offset u.
        cap: the largest t asked for [load units].
        system: the problem's ``equality_system()``, when the caller has it already.
    """
    prog = program(problem, i, system)
    offset = np.zeros(6)
    offset[list(axes)] = direction
    moved = Load(offset, problem.load.point).about_palm(problem.positions[i : i + 1])[0]
    column = np.zeros(len(prog.rhs))
    column[:6] = moved / prog.scale  # b = (-F_ext, c_tau): -t D u on the left is + t D u here
    size = prog.equality.shape[1] + 1
    top = np.zeros((1, size))
    top[0, -1] = 1.0
    solution = _solve(prog, {"equality": column, "rows": (top, np.array([cap]))}, -1.0)
    assert _status(solution, f"grasp {i}'s ray")  # t = 0 is held when the grasp is
    return -solution.obj_val


def min_force(problem, i: int, system=None) -> tuple[bool, float, np.ndarray]:
    """Clarabel's smallest sum of squared normal forces of grasp ``i`` (a quadratic program).

    Returns whether it is feasible, the optimum [force^2] and the normal forces ``(n,)``.
    """
    prog = program(problem, i, system)
    size = prog.equality.shape[1]
    normals = np.arange(prog.contacts) * prog.components  # lambda's first component a contact
    weights = np.zeros(size)
    weights[normals] = 2.0  # 1/2 x^T P x = sum f_n^2
    cones = [clarabel.ZeroConeT(len(prog.rhs)), clarabel.NonnegativeConeT(len(prog.bound))]
    cones += [clarabel.SecondOrderConeT(prog.components)] * prog.contacts
    solver = clarabel.DefaultSolver(
        sparse.diags(weights).tocsc(), np.zeros(size),
        sparse.csc_matrix(np.vstack([prog.equality, prog.inequality, -prog.cone])),
        np.concatenate([prog.rhs, prog.bound, np.zeros(len(prog.cone))]), cones, _settings(),
    )  # fmt: skip
    solution = solver.solve()
    if not _status(solution, f"grasp {i}'s smallest forces"):
        return False, float("nan"), np.full(prog.contacts, np.nan)
    x = np.array(solution.x)
    return True, solution.obj_val * prog.scale**2, x[normals] * prog.scale


def _margin_slack(prog: Program, friction: float, margin: float) -> float:
    """The largest s (<= 1) with every contact's ``w_0 - |w_1:| - m |(w_0 / mu, w_1:)| >= s``.

    The friction margin of :func:`parallelgrasp.statics.friction_margin` written as it is
    defined, with two more variables a contact: ``a_k >= |w_1:|``, ``b_k >= |(w_0/mu, w_1:)|``
    and ``w_0 - a_k - m b_k >= s``. Positive: some member has every contact's margin above m;
    negative: none has. Always feasible (s can be as negative as needed), so clarabel always
    answers; scaled units.
    """
    n, q = prog.contacts, prog.components
    base = prog.equality.shape[1]
    size = base + 2 * n + 1
    blocks = prog.cone.reshape(n, q, base)  # rows of w = S lambda_k
    pad = lambda rows: np.c_[rows, np.zeros((len(rows), 2 * n + 1))]  # noqa: E731
    top = np.zeros((1, size))
    top[0, -1] = 1.0  # s <= 1
    rows, cone_rows = [pad(prog.inequality), top], []
    for k in range(n):
        a, b = base + k, base + n + k
        row = np.zeros(size)  # -w_0 + a + m b + s <= 0
        row[:base], row[a], row[b], row[-1] = -blocks[k, 0], 1.0, margin, 1.0
        rows.append(row[None])
        tail = np.zeros((q, size))  # (a, w_1:)
        tail[0, a], tail[1:, :base] = 1.0, blocks[k, 1:]
        size_rows = np.zeros((q + 1, size))  # (b, w_0 / mu, w_1:)
        size_rows[0, b] = 1.0
        size_rows[1, :base] = blocks[k, 0] / friction
        size_rows[2:, :base] = blocks[k, 1:]
        cone_rows += [tail, size_rows]
    inequality = np.vstack(rows)
    cones = [clarabel.ZeroConeT(len(prog.rhs)), clarabel.NonnegativeConeT(len(inequality))]
    cones += [clarabel.SecondOrderConeT(q), clarabel.SecondOrderConeT(q + 1)] * n
    bound = np.concatenate([prog.bound, [1.0], np.zeros(n)])
    objective = np.zeros(size)
    objective[-1] = -1.0
    solver = clarabel.DefaultSolver(
        sparse.csc_matrix((size, size)), objective,
        sparse.csc_matrix(np.vstack([pad(prog.equality), inequality, -np.vstack(cone_rows)])),
        np.concatenate([prog.rhs, bound, np.zeros(sum(len(c) for c in cone_rows))]), cones,
        _settings(),
    )  # fmt: skip
    solution = solver.solve()
    solved = (clarabel.SolverStatus.Solved, clarabel.SolverStatus.AlmostSolved)
    assert solution.status in solved, f"margin {margin}: clarabel ended with {solution.status}"
    return -solution.obj_val


def max_margin(problem, i: int, width: float = 1e-8) -> tuple[float, float]:
    """Bounds ``(held, lost)`` on the largest smallest friction margin of grasp ``i``.

    A bisection on the margin, each step one clarabel program (:func:`_margin_slack`: the
    sign of its optimum says whether the margin is held), until the bounds are ``width`` apart.
    """
    prog = program(problem, i)
    mu = problem.friction
    held, lost = 0.0, mu  # a held grasp has margin >= 0; no contact's exceeds mu
    if _margin_slack(prog, mu, held) < 0:
        return float("nan"), float("nan")
    while lost - held > width:
        middle = 0.5 * (held + lost)
        if _margin_slack(prog, mu, middle) >= 0:
            held = middle
        else:
            lost = middle
    return held, lost
