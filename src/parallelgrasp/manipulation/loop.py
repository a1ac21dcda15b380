"""The closed hand-object chain in Pinocchio: loop and actuator equations, and Newton on them.

Unknown: Pinocchio's configuration q of the whole model, the fingers' joints and the object's
free joint. Equations, ``F(q) = 0``:

- loop: ``tip_k(q) - contact_k(q) = 0`` for every finger (3 a finger, tip frame): the
  fingertip frame sits on the object's contact frame;
- actuators: ``T^T theta(q) - s = 0``: the actuator coordinates are the given ``s``.

The loop equations are Pinocchio's rigid contact constraints (``RigidConstraintModel``,
CONTACT_3D, one a finger, in the fingertip frame) with their Jacobian
(``getConstraintJacobian``) over the whole velocity vector; the actuator rows are ``T^T`` on
the finger joints. The unknowns are the hand's independent coordinates and the object's six
velocity coordinates: the Jacobian is taken through the velocity map ``V`` (``dq = V dr``:
``E`` of the position couplings on the finger joints, the identity on the object's free joint,
nothing on joints outside the fingers, which stay at rest). Steps are integrated on the
configuration manifold (``pinocchio.integrate``: SE(3) for the object) and each coupled joint
is then set from its leader, ``theta = E u + c``, so it follows to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParallelGraspError
from ..kinematics.ik import contact_constraints
from ..model import HandModel
from ..statics import Actuation

TOLERANCE = 1e-12  # [model length, rad] max |F| of a converged solve
# Newton steps longer than this (in the norm of Pinocchio's velocity vector: rad and model
# lengths) are shortened: a full step from far away may jump to another branch of solutions.
TRUST_RADIUS = 0.25
MAX_ITERATIONS = 30
# sigma_min / sigma_max of the equations' Jacobian below this: the solution is not isolated (a
# direct-kinematic singularity of the parallel robot, where det J_a^T = 0) or not a solution.
SINGULAR_RATIO = 1e-9
POLISHED = 1e-2  # below POLISHED * TOLERANCE no further step is tried
STATIONARY_STEP = 1e-10  # a Newton step this short: Gauss-Newton has stopped moving


class ForwardFailure(ParallelGraspError):
    """The forward problem has no solution near the start, or its Jacobian is singular there.

    Attributes:
        kind: ``"no solution"`` or ``"singular Jacobian"``.
        detail: what was seen.
    """

    def __init__(self, kind: str, detail: str) -> None:
        self.kind = kind
        self.detail = detail
        super().__init__(f"forward problem: {kind}: {detail}")


@dataclass(frozen=True)
class NewtonResult:
    """The end of a Newton solve.

    Attributes:
        q: Pinocchio's configuration where it stopped.
        converged: max |F| <= the tolerance.
        residual: ``(3 n + a,)`` F there (loop rows first, in each tip frame, then actuators).
        iterations: Newton steps taken.
        singular_ratio: sigma_min / sigma_max of the Jacobian there.
        stationary: the last Newton step was below ``STATIONARY_STEP``: a least-squares
            point (of an overdetermined system whose targets are not consistent).
    """

    q: np.ndarray
    converged: bool
    residual: np.ndarray
    iterations: int
    singular_ratio: float
    stationary: bool = False


class ClosedLoop:
    """The loop and actuator equations of a hand holding its object, for one configuration.

    Args:
        hand: the hand (its Pinocchio model includes the object's free joint).
        actuation: the actuators; ``actuation.coupling`` is the transmission T.
    """

    def __init__(self, hand: HandModel, actuation: Actuation) -> None:
        model = hand.model
        self.hand = hand
        self.actuation = actuation
        self.model = model
        self.data = model.createData()
        self.constraints = contact_constraints(hand)
        self._coupling_t = np.ascontiguousarray(actuation.coupling.T)
        joint = model.getJointId(hand.object_joint)
        self.object_q = slice(model.idx_qs[joint], model.idx_qs[joint] + 7)
        finger_v = [model.idx_vs[model.getJointId(name)] for name in hand.joint_names]
        coordinates = hand.coordinates
        self._coordinates = coordinates if hand.couplings else None
        count = coordinates.count
        self.velocity_map = np.zeros((model.nv, count + 6))
        self.velocity_map[np.ix_(finger_v, np.arange(count))] = coordinates.matrix
        object_v = model.idx_vs[joint]
        self.velocity_map[object_v : object_v + 6, count:] = np.eye(6)
        self.actuator_rows = np.zeros((actuation.count, count + 6))
        self.actuator_rows[:, :count] = actuation.coupling.T @ coordinates.matrix
        self.loop_rows = 3 * hand.finger_count
        self._jacobian = np.empty((self.loop_rows + actuation.count, count + 6))
        self._jacobian[self.loop_rows :] = self.actuator_rows

    @property
    def equation_count(self) -> int:
        """Rows of F: 3 a finger and one an actuator."""
        return len(self._jacobian)

    @property
    def unknown_count(self) -> int:
        """Columns of F's Jacobian: the hand's independent coordinates and the object's 6."""
        return self._jacobian.shape[1]

    def advance(self, q: np.ndarray, step: np.ndarray) -> np.ndarray:
        """The configuration q moved by ``step`` ``(unknown_count,)``, coupled joints on leaders."""
        import pinocchio as pin

        moved = pin.integrate(self.model, q, self.velocity_map @ step)
        if self._coordinates is not None:
            indices = self.hand.q_indices
            moved[indices] = self._coordinates.joint_angles(self._coordinates.of(moved[indices]))
        return moved

    def configuration(
        self, joint_angles: np.ndarray, position: np.ndarray, rotation: np.ndarray
    ) -> np.ndarray:
        """Pinocchio's q of finger joint angles ``(m,)`` and an object pose (p, R)."""
        import pinocchio as pin

        quaternion = pin.Quaternion(np.asarray(rotation, dtype=float)).coeffs()  # x, y, z, w
        return self.hand.configuration(joint_angles, np.concatenate([position, quaternion]))

    def split(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint angles ``(m,)``, object position ``(3,)`` and rotation ``(3, 3)`` of q."""
        import pinocchio as pin

        placement = pin.XYZQUATToSE3(q[self.object_q])
        return q[self.hand.q_indices].copy(), placement.translation.copy(), placement.rotation

    def evaluate(self, q: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """F(q) ``(3 n + a,)`` and its Jacobian ``(3 n + a, u + 6)`` for actuator coordinates.

        The Jacobian's columns are the unknowns of :meth:`advance`.

        Loop rows of finger k are in its fingertip frame: ``R_tip^T (tip_k - contact_k)``.
        """
        import pinocchio as pin

        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)  # runs the forward kinematics too
        residual = np.empty(self.equation_count)
        jacobian = self._jacobian.copy()
        for k, (constraint, constraint_data) in enumerate(self.constraints):
            constraint.calc(model, data, constraint_data)
            rows = slice(3 * k, 3 * k + 3)
            residual[rows] = constraint_data.c1Mc2.translation
            jacobian[rows] = (
                pin.getConstraintJacobian(model, data, constraint, constraint_data)
                @ self.velocity_map
            )
        residual[: self.loop_rows] *= -1.0  # c1Mc2 places the contact in the tip's frame
        residual[self.loop_rows :] = self._coupling_t @ q[self.hand.q_indices] - targets
        return residual, jacobian

    def loop_gaps(self, residual: np.ndarray) -> np.ndarray:
        """``(n,)`` |tip_k - contact_k| of a residual of :meth:`evaluate`."""
        return np.linalg.norm(residual[: self.loop_rows].reshape(-1, 3), axis=1)

    def newton(
        self,
        q: np.ndarray,
        targets: np.ndarray,
        tolerance: float = TOLERANCE,
        max_iterations: int = MAX_ITERATIONS,
        trust_radius: float = TRUST_RADIUS,
    ) -> NewtonResult:
        """Gauss-Newton on F(q) = 0 from q, steps shortened to ``trust_radius``.

        Square systems are solved directly, others in the least-squares sense (an
        overdetermined but consistent system: several fingers' cables for six DoF). After
        reaching the tolerance it polishes while the residual still halves.
        """
        previous, length = np.inf, np.inf
        kept, factor = None, None
        for iteration in range(max_iterations + 1):
            residual, jacobian = self.evaluate(q, targets)
            size = float(np.abs(residual).max())
            if kept is None or size < kept[1]:
                kept = (q, size, residual, jacobian, iteration)
            if size <= POLISHED * tolerance or (size <= tolerance and size > 0.5 * previous):
                break  # converged and polished (the residual no longer halves)
            if iteration == max_iterations:
                break
            previous = size
            step, factor = _step(jacobian, residual)
            length = float(np.sqrt(step @ step))
            if not np.isfinite(length):
                break
            if length > trust_radius:
                step *= trust_radius / length
            q = self.advance(q, step)
        q, size, residual, jacobian, _ = kept
        return NewtonResult(
            q, size <= tolerance, residual, iteration, _singular_ratio(jacobian, factor),
            bool(length < STATIONARY_STEP),
        )  # fmt: skip


def _step(jacobian: np.ndarray, residual: np.ndarray) -> tuple[np.ndarray, tuple | None]:
    """The Newton step ``-J^+ F`` and, for a square J, its LU factors and 1-norm.

    A square regular J is solved by LAPACK's ``dgesv`` directly (numpy's ``solve`` costs
    several times more for a 15 x 15 system); anything else in the least-squares sense.
    """
    from scipy.linalg import lapack

    if jacobian.shape[0] == jacobian.shape[1]:
        lu, _, solution, info = lapack.dgesv(jacobian, -residual)
        if info == 0:
            return solution, (lu, float(np.abs(jacobian).sum(axis=0).max()))
    return -np.linalg.lstsq(jacobian, residual, rcond=None)[0], None


def _singular_ratio(jacobian: np.ndarray, factor: tuple | None = None) -> float:
    """sigma_min / sigma_max over the rank a regular J has (min of its two sizes).

    ``factor``: the LU factors and 1-norm of the Jacobian of the last Newton step (within the
    last step of this one): LAPACK's ``dgecon`` estimates its reciprocal 1-norm condition,
    which is within a factor of the size of the 2-norm ratio. Only where that estimate does
    not clear ``SINGULAR_RATIO`` by the factor is the SVD of this J taken.
    """
    from scipy.linalg import lapack

    size = min(jacobian.shape)
    if factor is not None:
        rcond, info = lapack.dgecon(*factor)
        if info == 0 and rcond / size >= 10.0 * SINGULAR_RATIO:
            return float(rcond / size)
    values = np.linalg.svd(jacobian, compute_uv=False)
    return float(values[size - 1] / values[0]) if values[0] > 0 else 0.0
