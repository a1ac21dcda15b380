"""Which member of a statically indeterminate grasp's family the conic solver reports.

Where the equilibrium leaves freedom (full actuation, soft fingers, four or more fingers,
direct-drive hands) the grasp problem has a family of admissible solutions ``x = x0 + N y``
(:mod:`.reduction`); an objective picks one. Each is a small class whose :meth:`~Objective.
optimise` moves phase I's strictly feasible point (:mod:`.constraints`) to its optimum, in the
scaled problem, by the barrier method (:mod:`.barrier`), for every grasp at once:

- :class:`MinTorque` (``min-torque``): the smallest largest |actuation torque|, each in units
  of its actuator's limit where the limits differ [torque];
- :class:`MaxMargin` (``max-margin``): the largest smallest friction margin
  (:func:`.contact.friction_margin`, the margin the indices report: scale-free) within the
  torque limits;
- :class:`MinForce` (``min-force``): the smallest sum of squared contact normal forces that
  holds the load [force^2]: strictly convex in the normal forces, so they are unique.

Where the problem is square (no freedom) there is one solution and the three coincide.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..errors import InvalidInput
from . import barrier
from .constraints import Constraints, bounded_program, cone_block, torque_rows

if TYPE_CHECKING:  # the problem carries an objective: no import of it at run time
    from .problem import GraspProblem

# Phase II's bound t on the torques starts this share above the largest torque at phase I's
# point. Phase II Newton steps per grasp of the orientation slice (full actuation; soft
# fingers, gamma 0.05) with 0.001: 35, 36; 0.01: 32, 32; 0.03: 30, 30; 0.05: 30, 30. Nearer
# the largest torque, those torques' constraints are nearly active and the start is far from
# the central path.
START_SLACK = 0.03
# max-margin stops once an iteration lowers the largest tangential-to-normal ratio of the cone
# (|w_1:| / w_0, in [0, 1] inside it) by less than this; the margin is a smooth function of
# that ratio with a slope of at most mu (1 + mu^2) in magnitude, so it is then settled to ~1e-9.
RATIO_TOLERANCE = 1e-10
MAX_ITERATIONS = 40  # at most; on the 31 x 31 orientation slice 7 (full actuation), 5 (soft)


@dataclass(frozen=True)
class Objective:
    """What the conic solver optimises over a grasp's family (a base class).

    Subclasses set :attr:`name` (the command line's and the JSON's word) and implement
    :meth:`optimise`.
    """

    name: ClassVar[str] = ""

    def describe(self) -> str:
        """The objective's word: ``"min-torque"``, ``"max-margin"`` or ``"min-force"``."""
        return self.name

    def check(self, problem: GraspProblem) -> None:
        """Refuse a problem with freedom that the objective cannot optimise (none here)."""

    def optimise(self, y: np.ndarray, constraints: Constraints) -> np.ndarray:
        """``(B, d)`` the optimum from phase I's strictly feasible ``y (B, d)``, scaled problem."""
        raise NotImplementedError


@dataclass(frozen=True)
class MinTorque(Objective):
    """The smallest largest |actuation torque| (relative to the limits where they differ)."""

    name: ClassVar[str] = "min-torque"

    def optimise(self, y: np.ndarray, constraints: Constraints) -> np.ndarray:  # noqa: D102
        torque_offset, torque_matrix = constraints.torques
        limit = constraints.limit
        d = torque_matrix.shape[2]
        # rows: the linear rows, t - torque >= 0, t + torque >= 0, with a limit limit - t >= 0
        linear, offset, _ = torque_rows(constraints, 0.0, int(limit is not None), last=True)
        if limit is not None:
            linear[:, -1, d], offset[:, -1] = -1.0, limit
        cones, heads = cone_block(constraints, d + 1)
        program = barrier.ConeProgram(linear, offset, cones, heads)
        largest = np.abs(torque_offset + np.einsum("nad,nd->na", torque_matrix, y)).max(axis=1)
        start_t = largest + START_SLACK * np.maximum(largest, 1e-3)
        if limit is not None:
            start_t = np.minimum(start_t, 0.5 * (largest + limit))
        z, _ = barrier.minimise(program, np.c_[y, start_t], centred_start=True)
        return z[:, :d]


@dataclass(frozen=True)
class MinForce(Objective):
    """The smallest sum of squared normal forces ``sum_k f_n,k^2`` [force^2].

    Its epigraph ``t >= |f_n|^2`` is the rotated cone ``|(t - 1, 2 f_n)| <= t + 1``, one more
    cone beside the contacts' (padded with zero rows to one size) inside every other
    constraint, with the search bounds of phase I.
    """

    name: ClassVar[str] = "min-force"

    def optimise(self, y: np.ndarray, constraints: Constraints) -> np.ndarray:  # noqa: D102
        return least_force(y, constraints)


def least_force(y: np.ndarray, constraints: Constraints) -> np.ndarray:
    """``(B, d)`` min ``sum (mu f_n)^2`` from the strictly feasible ``y (B, d)``."""
    base = bounded_program(constraints)[0]
    batch, d = y.shape
    mu_normal_offset, mu_normal_matrix = constraints.normals
    n = mu_normal_offset.shape[1]
    linear = np.concatenate([base.linear, np.zeros((batch, base.linear.shape[1], 1))], 2)
    contacts, p = base.cones.shape[1], base.cones.shape[2]
    rows = max(p, n + 2)
    cones = np.zeros((batch, contacts + 1, rows, d + 1))
    heads = np.zeros((batch, contacts + 1, rows))
    cones[:, :contacts, :p, :d], heads[:, :contacts, :p] = base.cones, base.cone_offset
    # on mu f_n: the same minimiser as f_n's (mu is one number for every contact)
    cones[:, contacts, 0, d], heads[:, contacts, 0] = 1.0, 1.0  # t + 1
    cones[:, contacts, 1, d], heads[:, contacts, 1] = 1.0, -1.0  # t - 1
    cones[:, contacts, 2 : n + 2, :d] = 2.0 * mu_normal_matrix
    heads[:, contacts, 2 : n + 2] = 2.0 * mu_normal_offset
    program = barrier.ConeProgram(linear, base.linear_offset, cones, heads)
    normal = mu_normal_offset + np.einsum("nkd,nd->nk", mu_normal_matrix, y)
    squares = (normal**2).sum(axis=1)
    start_t = squares + START_SLACK * np.maximum(squares, 1e-3)
    z, _ = barrier.minimise(program, np.c_[y, start_t], centred_start=True)
    return z[:, :d]


@dataclass(frozen=True)
class MaxMargin(Objective):
    """The largest smallest friction margin within the torque limits (scale-free).

    The margin of a contact, ``(w_0 - |w_1:|) / |(w_0 / mu, |w_1:|)|`` on ``w = S lambda``
    (:func:`.contact.friction_margin`), is ``(mu - mu rho) / sqrt(1 + (mu rho)^2)`` of the
    ratio ``rho = |w_1:| / w_0``, decreasing in it: the largest smallest margin is the
    smallest largest ratio, a generalised fractional program (affine denominators). It is
    solved by the Dinkelbach-type method of Crouzeix, Ferland and Schaible (1985): at the
    ratio ``r`` of the current point ``x_j``, ``min u`` subject to
    ``|w_1:| <= r w_0 + u w_0(x_j)`` for every contact (second-order cones) and every other
    constraint; the new point's largest ratio is the next ``r``, until it no longer falls.
    Each step is one barrier solve of the grasps still moving.

    The margin does not depend on the forces' size, so internal forces pressed harder never
    lower it: the torque limits (and phase I's search bound on normal forces, for an
    internal force no joint feels) bound the search. A problem with freedom and no torque
    limit is refused.
    """

    name: ClassVar[str] = "max-margin"

    def check(self, problem: GraspProblem) -> None:  # noqa: D102
        soc, rows = problem.cone()
        if problem.torque_limit is None:
            raise InvalidInput(
                "objective max-margin",
                "needs a torque limit (--torque-limit): without one, pressing the internal "
                "forces harder raises the margin without end",
            )
        if soc.shape[0] == 0 or rows.shape[0]:
            raise InvalidInput(
                "objective max-margin",
                "needs a contact model whose cone is one second-order cone (point, soft)",
            )

    def optimise(self, y: np.ndarray, constraints: Constraints) -> np.ndarray:  # noqa: D102
        y = y.copy()
        ratio = _ratios(constraints, y).max(axis=1)
        moving = np.arange(len(y))
        for _ in range(MAX_ITERATIONS):
            if not moving.size:
                break
            sub = constraints.take(moving)
            better = _dinkelbach_step(sub, y[moving], ratio[moving])
            new_ratio = _ratios(sub, better).max(axis=1)
            improved = new_ratio < ratio[moving]
            y[moving[improved]] = better[improved]
            settled = ~improved | (ratio[moving] - new_ratio <= RATIO_TOLERANCE)
            ratio[moving[improved]] = new_ratio[improved]
            moving = moving[~settled]
        # The largest margin is often held by a set of members (every force along its normal
        # under any squeeze; a contact that is not the bottleneck, anywhere in its narrowed
        # cone): the barrier's last point is inside that set, away from its boundaries. A
        # tie-break by least normal force was tried and dropped: it leaves such a contact with
        # almost no force (1e-8 on the trifinger's home grasp), in its cone only nominally.
        return y


def _ratios(constraints: Constraints, y: np.ndarray) -> np.ndarray:
    """``(B, n)`` each contact's ``|w_1:| / w_0`` at ``y (B, d)`` (inf where ``w_0 <= 0``)."""
    offset, matrix = constraints.cones
    w = offset + np.einsum("nkpd,nd->nkp", matrix, y)
    tail = np.linalg.norm(w[..., 1:], axis=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(w[..., 0] > 0, tail / w[..., 0], np.inf)


def _dinkelbach_step(constraints: Constraints, y: np.ndarray, ratio: np.ndarray) -> np.ndarray:
    """``min u``: every contact's ``|w_1:| <= r w_0 + u w_0(y)`` inside every other constraint."""
    base = bounded_program(constraints)[0]
    batch, d = y.shape
    offset, matrix = constraints.cones
    heads_now = offset[..., 0] + np.einsum("nkd,nd->nk", matrix[..., 0, :], y)  # w_0(x_j) > 0
    linear = np.concatenate([base.linear, np.zeros((batch, base.linear.shape[1], 1))], 2)
    cones = np.zeros((*matrix.shape[:3], d + 1))
    cones[..., :d] = matrix
    heads = offset.copy()
    cones[..., 0, :d] *= ratio[:, None, None]
    heads[..., 0] *= ratio[:, None]
    cones[..., 0, d] = heads_now
    program = barrier.ConeProgram(linear, base.linear_offset, cones, heads)
    # u = 0 puts the contact of the largest ratio on its shrunk cone: start a little above
    start_u = np.full(batch, START_SLACK) * np.maximum(ratio, 1e-3)
    z, _ = barrier.minimise(program, np.c_[y, start_u], centred_start=True)
    return z[:, :d]


DEFAULT_OBJECTIVE = MinTorque()  # what the solver reported before objectives were a choice
OBJECTIVES: dict[str, type[Objective]] = {cls.name: cls for cls in (MinTorque, MaxMargin, MinForce)}


def objective(name: str) -> Objective:
    """The objective of a word (the command line's and the JSON's).

    Raises:
        InvalidInput: an unknown word.
    """
    if name not in OBJECTIVES:
        raise InvalidInput("objective", f"expected one of {', '.join(OBJECTIVES)}, got {name!r}")
    return OBJECTIVES[name]()


def check_objective(value: object) -> Objective:
    """``value`` itself when it is a concrete objective (one with its word).

    Raises:
        InvalidInput: anything else, the bare base class among them (a word is read by
            :func:`objective`).
    """
    if not isinstance(value, Objective) or not value.describe():
        raise InvalidInput(
            "objective", f"expected an Objective (MinTorque(), MaxMargin(), MinForce()), got "
            f"{value!r}"
        )  # fmt: skip
    return value
