"""The equilibrium of the closed loop in the hand's own coordinates: the general settle.

Unknowns: the loop's configuration (the independent coordinates ``u``, ``theta = E u + c``,
and the object's pose, moved by :meth:`.loop.ClosedLoop.advance`), the loop's multipliers
``lambda`` (3 a contact, the contact forces in each fingertip frame) and the held actuators'
efforts ``e_held``. Equations, the KKT system of the potential on Pinocchio's closed-loop
constraint manifold:

- ``Q(r) + A(r)^T lambda = 0`` (``u + 6``): the generalised forces of the joints (``E^T tau``,
  ``tau = T e - K_s (theta - delta)``, each effort as its actuator model says) and of the load
  on the object (its force and moment about the centre, in the object's axes: the free
  joint's velocity is Pinocchio's LOCAL one), balanced by the contacts' reactions, ``A`` the
  loop's constraint Jacobian;
- ``g(r) = 0`` (``3 n``): every fingertip on its contact;
- ``T_held^T theta - u_held = 0`` (``h``): the held actuators at their inputs.

Where every force derives from a potential this is its stationary point on the manifold; a
couple or the palm-moment reading has no potential and the same equations are the KKT system.
Newton's Jacobian takes ``dQ/dr + d(A^T lambda)/dr`` by central differences of Pinocchio's
kinematics (the rest is exact); its restriction to the motions the constraints leave (the
null space of ``[A; T_held^T E]``) is the grasp's stiffness on them, whose eigenvalues decide
stability by the one rule of :func:`parallelgrasp.stiffness.is_stable`.

This path serves every hand: position couplings (a linkage, a mimic), fingers of any joint
count. :mod:`.settle` holds the fast path of hands whose fingers follow the contacts uniquely
to it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...errors import ParallelGraspError
from ...kinematics import contact_points, kinematic_failures
from ...kinematics.chains import LIMIT_SLACK
from ...model import HandModel
from ...statics import Actuation, Design, Load, spring_torques
from ...stiffness import ActuatorModel, is_stable, restricted_eigen
from ..loop import ClosedLoop

TOLERANCE = 1e-11  # max |residual| of a converged settle [model force, model length, rad]
DIFFERENCE_STEP = 1e-6  # [rad, model length x L] central differences: error ~1e-12 relative
RANK_TOLERANCE = 1e-9  # a constraint's singular value below this share of the largest: none
HALVINGS = 16  # line-search halvings of a step (to 1.5e-5 of it)
STEP_LIMIT = (0.1, 0.05, 0.1)  # a Newton step's largest |du| [rad], |dp| / L, |dphi| [rad]


class NoEquilibrium(ParallelGraspError):
    """No equilibrium was found from the start (the loop left its workspace, or Newton stalled)."""


@dataclass(frozen=True)
class LoopPoint:
    """A point of the general settle: configuration, multipliers and the held efforts."""

    q: np.ndarray
    multipliers: np.ndarray
    held_efforts: np.ndarray


class LoopEquilibrium:
    """The KKT equations of the loop for one set of actuator inputs.

    Args:
        hand, actuation, design, load: the grasp's mechanics.
        models: one actuator model an actuator.
        inputs: ``(a,)`` one an actuator: its input as its model says.
    """

    def __init__(
        self,
        hand: HandModel,
        actuation: Actuation,
        design: Design,
        load: Load,
        models: Sequence[ActuatorModel],
        inputs: np.ndarray,
    ) -> None:
        self.hand, self.actuation, self.design, self.load = hand, actuation, design, load
        self.models, self.inputs = tuple(models), np.asarray(inputs, dtype=float)
        self.loop = ClosedLoop(hand, actuation)
        self.held = np.array([m.holds_position for m in self.models], dtype=bool)
        coordinates = hand.coordinates
        self.coordinate_count = coordinates.count
        self.matrix = coordinates.matrix
        held_transmission = actuation.coupling[:, self.held]  # (m, h)
        self.held_rows = np.zeros((int(self.held.sum()), self.loop.unknown_count))
        self.held_rows[:, : self.coordinate_count] = held_transmission.T @ self.matrix
        self.held_columns = np.zeros((self.loop.unknown_count, int(self.held.sum())))
        self.held_columns[: self.coordinate_count] = self.matrix.T @ held_transmission
        self.loop_rows = self.loop.loop_rows
        self._zero_targets = np.zeros(actuation.count)
        # L of the scaled coordinates: the largest distance from the centre to a contact
        self.length_scale = float(np.linalg.norm(hand.contact_points, axis=1).max())
        self._assembly_box = (
            np.concatenate([f.ik_lower for f in hand.fingers]).astype(float),
            np.concatenate([f.ik_upper for f in hand.fingers]).astype(float),
        )

    def stability(self, settled) -> LoopStability:
        """The restricted stiffness and stability of a settle solved here."""
        return loop_stability(self, settled._point, self.length_scale)

    @property
    def size(self) -> int:
        """Unknowns and equations: ``u + 6 + 3 n + h``."""
        return self.loop.unknown_count + self.loop_rows + int(self.held.sum())

    def joint_angles(self, q: np.ndarray) -> np.ndarray:
        """``(m,)`` the finger joints of q."""
        return q[self.hand.q_indices]

    def efforts(self, q: np.ndarray, held_efforts: np.ndarray) -> np.ndarray:
        """``(a,)`` every actuator's effort: inputs, series-elastic springs, held unknowns."""
        coordinates = self.actuation.coupling.T @ self.joint_angles(q)
        efforts = np.array([m.effort(u, s) for m, u, s in
                            zip(self.models, self.inputs, coordinates, strict=True)])  # fmt: skip
        efforts[self.held] = held_efforts
        return efforts

    def generalised_force(self, q: np.ndarray, held_efforts: np.ndarray) -> np.ndarray:
        """``(u + 6,)`` Q: ``E^T tau`` on the coordinates, the load on the object (its axes)."""
        angles = self.joint_angles(q)
        torques = self.actuation.coupling @ self.efforts(q, held_efforts) + spring_torques(
            self.design, angles
        )
        _, position, rotation = self.loop.split(q)
        wrench = self.load.about_centre(position[None])[0]
        force, moment = wrench[:3], wrench[3:]
        return np.r_[self.matrix.T @ torques, rotation.T @ force, rotation.T @ moment]

    def loop_rows_of(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(3 n,)`` g and ``(3 n, u + 6)`` A: each fingertip's gap to its contact, tip frame."""
        residual, jacobian = self.loop.evaluate(q, self._zero_targets)
        return residual[: self.loop_rows], jacobian[: self.loop_rows]

    def balance(self, q: np.ndarray, state: LoopPoint, constraint: np.ndarray | None = None):
        """``(u + 6,)`` ``Q + A^T lambda`` at q with the state's multipliers.

        ``constraint``: A at q ``(3 n, u + 6)`` where the caller has it already.
        """
        if constraint is None:
            _, constraint = self.loop_rows_of(q)
        return self.generalised_force(q, state.held_efforts) + constraint.T @ state.multipliers

    def residual(self, state: LoopPoint) -> np.ndarray:
        """``(size,)`` the balance, the loop gaps and the held coordinates' gaps."""
        gaps, constraint = self.loop_rows_of(state.q)
        balance = self.balance(state.q, state, constraint)
        held = self.actuation.coupling[:, self.held].T @ self.joint_angles(state.q)
        return np.r_[balance, gaps, held - self.inputs[self.held]]

    def balance_derivative(self, state: LoopPoint, scale: np.ndarray) -> np.ndarray:
        """``(u + 6, u + 6)`` d(Q + A^T lambda)/dr by central differences, steps ``scale h``."""
        count = self.loop.unknown_count
        out = np.empty((count, count))
        for i in range(count):
            step = np.zeros(count)
            step[i] = DIFFERENCE_STEP * scale[i]
            ahead = self.balance(self.loop.advance(state.q, step), state)
            behind = self.balance(self.loop.advance(state.q, -step), state)
            out[:, i] = (ahead - behind) / (2.0 * step[i])
        return out

    def jacobian(self, state: LoopPoint, scale: np.ndarray) -> np.ndarray:
        """``(size, size)`` the KKT matrix ``[[dB/dr, A^T, E^T T_held], [A, 0, 0], [H, 0, 0]]``."""
        count, rows = self.loop.unknown_count, self.loop_rows
        _, constraint = self.loop_rows_of(state.q)
        out = np.zeros((self.size, self.size))
        out[:count, :count] = self.balance_derivative(state, scale)
        out[:count, count : count + rows] = constraint.T
        out[:count, count + rows :] = self.held_columns
        out[count : count + rows, :count] = constraint
        out[count + rows :, :count] = self.held_rows
        return out

    def start(self, q: np.ndarray) -> LoopPoint:
        """Multipliers and held efforts that balance q best (least squares)."""
        _, constraint = self.loop_rows_of(q)
        free = self.generalised_force(q, np.zeros(int(self.held.sum())))
        columns = np.concatenate([constraint.T, self.held_columns], axis=1)
        solution = np.linalg.lstsq(columns, -free, rcond=None)[0]
        return LoopPoint(q, solution[: self.loop_rows], solution[self.loop_rows :])

    def admissible(self, q: np.ndarray, joint_limits: bool) -> bool:
        """In the fingers' assembly-mode boxes (and limits), every fingertip above the palm."""
        angles = self.joint_angles(q)
        lower, upper = self._assembly_box
        if np.any(angles < lower - LIMIT_SLACK) or np.any(angles > upper + LIMIT_SLACK):
            return False
        _, position, rotation = self.loop.split(q)
        contacts = contact_points(self.hand, position[None], rotation[None])
        beyond, below = kinematic_failures(self.hand, angles[None], contacts)
        return not (below.any() or (joint_limits and beyond.any()))

    def free_motions(self, state: LoopPoint) -> np.ndarray:
        """``(u + 6, f)`` an orthonormal basis of the motions the loop and held inputs leave."""
        _, constraint = self.loop_rows_of(state.q)
        rows = np.concatenate([constraint, self.held_rows])
        _, values, vh = np.linalg.svd(rows, full_matrices=True)
        largest = values.max(initial=0.0)
        rank = int((values > RANK_TOLERANCE * max(largest, np.finfo(float).tiny)).sum())
        return vh[rank:].T


@dataclass(frozen=True)
class LoopStability:
    """The stiffness of a settled loop on its free motions, and its stability.

    Attributes:
        free_dof: motions the loop and the held actuators leave.
        free_basis: ``(6, free_dof)`` those motions as object displacements, orthonormal in
            the scaled coordinates ``(dp / L, dphi)``, palm frame (None where the fingers can
            move with the object fixed: a self-motion has no object displacement).
        restricted: ``(f, f)`` the stiffness on them (scaled coordinates).
        eigenvalues: ``(f,)`` ascending (real parts where complex).
        symmetric: every force derives from a potential (the load's reading says).
        stable: by :func:`parallelgrasp.stiffness.is_stable`; True where rigid.
    """

    free_dof: int
    free_basis: np.ndarray | None
    restricted: np.ndarray
    eigenvalues: np.ndarray
    symmetric: bool
    stable: bool


def loop_stability(
    equations: LoopEquilibrium, state: LoopPoint, length_scale: float
) -> LoopStability:
    """The restricted stiffness ``-Z^T d(Q + A^T lambda)/dr Z`` of a settled state.

    The free motions ``Z`` are expressed as object displacements ``(dp / L, dphi)`` in the palm
    frame and made orthonormal there, as :func:`parallelgrasp.stiffness.grasp_stability` does;
    where the fingers have self-motions (motions with the object fixed) the coordinates are
    ``(u [rad], v / L, omega)`` instead.
    """
    count = equations.coordinate_count
    scale = np.r_[np.ones(count), np.full(3, length_scale), np.ones(3)]
    free = equations.free_motions(state)
    symmetric = equations.load.has_potential
    if not free.shape[1]:
        return LoopStability(0, np.zeros((6, 0)), np.zeros((0, 0)), np.zeros(0), symmetric, True)
    stiffness = -equations.balance_derivative(state, scale)
    _, _, rotation = equations.loop.split(state.q)
    palm = np.zeros((6, equations.loop.unknown_count))
    palm[:3, count : count + 3] = rotation / length_scale
    palm[3:, count + 3 :] = rotation
    displaced = palm @ free  # (6, f): scaled object displacement of each free motion
    orthonormal, triangle = np.linalg.qr(displaced)
    basis: np.ndarray | None = orthonormal
    if free.shape[1] > 6 or np.abs(np.diag(triangle)).min() <= (
        RANK_TOLERANCE * np.abs(triangle).max()
    ):  # self-motions: orthonormal in (u, v / L, omega), back to the loop's coordinates
        motions = scale[:, None] * np.linalg.qr(free / scale[:, None])[0]
        basis = None
    else:
        motions = free @ np.linalg.inv(triangle)  # object displacement = orthonormal columns
    restricted = motions.T @ stiffness @ motions
    values, _ = restricted_eigen(restricted[None], symmetric)
    return LoopStability(
        free.shape[1], basis, restricted, values[0], symmetric, bool(is_stable(values)[0])
    )


def solve_equilibrium(
    equations: LoopEquilibrium,
    q: np.ndarray,
    length_scale: float,
    joint_limits: bool,
    max_iterations: int,
    start: LoopPoint | None = None,
) -> tuple[LoopPoint, np.ndarray, int]:
    """Newton on the KKT equations from configuration q (or a neighbour's point).

    Each step is limited (:data:`STEP_LIMIT`) and halved until it lowers max |residual| and
    keeps the loop admissible (:meth:`LoopEquilibrium.admissible`).

    Returns:
        The point, its residual ``(size,)`` and the Newton steps taken.

    Raises:
        NoEquilibrium: Newton stalls, or the start is not admissible.
    """
    if not equations.admissible(q, joint_limits):
        raise NoEquilibrium("settle: the start is outside the kinematic workspace")
    point = start if start is not None else equations.start(q)
    count = equations.coordinate_count
    scale = np.r_[np.ones(count), np.full(3, length_scale), np.ones(3)]
    residual = equations.residual(point)
    for iteration in range(max_iterations + 1):
        size = float(np.abs(residual).max())
        if size <= TOLERANCE:
            return point, residual, iteration
        if iteration == max_iterations:
            break
        step = np.linalg.lstsq(equations.jacobian(point, scale), -residual, rcond=None)[0]
        moved = _line_search(equations, point, _limited(step, count, length_scale), size,
                             joint_limits)  # fmt: skip
        if moved is None:
            break
        point, residual = moved
    raise NoEquilibrium(
        f"settle: no equilibrium found from the start (max residual "
        f"{np.abs(residual).max():.3g} after {iteration} Newton steps): start nearer (--near) "
        "or change the inputs"
    )


def _limited(step: np.ndarray, count: int, length_scale: float) -> np.ndarray:
    """The step shortened so that no part passes :data:`STEP_LIMIT`."""
    parts = (step[:count], step[count : count + 3] / length_scale, step[count + 3 : count + 6])
    factor = min(
        [1.0] + [limit / np.abs(part).max() for limit, part in zip(STEP_LIMIT, parts, strict=True)
                 if part.size and np.abs(part).max() > 0]
    )  # fmt: skip
    return step * factor


def _line_search(equations, point, step, size, joint_limits):
    """The longest of 1, 1/2, ... of the step that lowers max |residual| and stays admissible."""
    unknowns, rows = equations.loop.unknown_count, equations.loop_rows
    factor = 1.0
    for _ in range(HALVINGS):
        q = equations.loop.advance(point.q, factor * step[:unknowns])
        if equations.admissible(q, joint_limits):
            trial = LoopPoint(
                q,
                point.multipliers + factor * step[unknowns : unknowns + rows],
                point.held_efforts + factor * step[unknowns + rows :],
            )
            residual = equations.residual(trial)
            if np.abs(residual).max() < size:
                return trial, residual
        factor *= 0.5
    return None
