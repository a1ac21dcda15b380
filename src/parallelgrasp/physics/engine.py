"""One time step of the hand and object in frictional contact, by Pinocchio's NCP solver.

The step is Moreau's time-stepping at the velocity level: the free velocity
``v_free = v + dt M^-1 (tau - b(q, v))`` (``pinocchio.aba``), the Delassus operator
``G = J M^-1 J^T`` of the contacts (``pinocchio.ConstraintCholeskyDecomposition``), and
Pinocchio's ADMM solver for the nonlinear complementarity problem of Coulomb's friction
(De Saxce's formulation): contact impulses ``p`` in the cones and contact velocities
``sigma = G p + g``, ``g = J v_free``, in the dual cones, complementary. Then
``v+ = v_free + M^-1 J^T p`` and ``q+ = q (+) dt v+``.

The problem is solved with the drift divided by dt, so its unknowns are contact forces
``f = p / dt`` and the solver's tolerances are in force units whatever the step (the NCP is
positively homogeneous: scaling g scales p and sigma alike). A gap between the joined points
(left by the time integration, second order in dt) is taken back over :data:`GAP_STEPS`
steps by adding ``gap / (GAP_STEPS dt)`` to the drift (a gap below :data:`GAP_FLOOR` is
rounding: left alone, it would set the velocity scale of a very short step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SolverFailure
from .contacts import FrictionalContacts

GAP_STEPS = 10.0
GAP_FLOOR = 1e-12  # [model length]: a smaller gap is rounding, not a drift to take back
# the ADMM's tolerances, relative and absolute in force units: a first step reproduces an exact
# static solution to about 1e-12 (the comparison with the statics holds them to 1e-6). The absolute
# ones are this times the step's force scale (the bilateral solution's largest component, at
# least 1): grasps squeezed to their torque limits (forces 100 times the load) do not reach
# 1e-12 absolute in 5000 iterations, and reach 1e-12 of their own size in a few hundred
SOLVER_TOLERANCE = 1e-12
MAX_ITERATIONS = 5000
DELASSUS_DAMPING = 1e-12  # the Cholesky's regularisation: far below the forces' tolerance
# a contact force no joint and not the object feels (J^T f = 0) is left undetermined by rigid
# contacts: the constraint Jacobian's singular values below this fraction of its largest
RANK_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Step:
    """One time step's outcome.

    Attributes:
        velocity: ``(nv,)`` v+ at the end of the step.
        contact_forces: ``(n, 3)`` force on the object at each contact, in its contact frame
            ``(t1, t2, n)`` (the impulse over dt).
        contact_velocities: ``(n, 3)`` the NCP's sigma: the object's contact point relative to
            the fingertip's after the step, ``(t1, t2, n)`` (the gap correction included).
        free_speed: the largest ``|g_k|`` over contacts: the contact speed the step would
            reach without contact forces (the scale of the velocity tolerance).
        iterations: the solver's iterations.
        loop_gap: the largest distance between joined points at the step's start.
        undetermined: the dimension of the contact forces that neither the joints nor the
            object feel (``J^T f = 0``): 0 where the forces are determinate.
        contact_frames: ``(n, 4, 4)`` palm from each contact frame (on the fingertip) at the
            step's start: rotation columns ``(t1, t2, n)``, translation the contact point.
    """

    velocity: np.ndarray
    contact_forces: np.ndarray
    contact_velocities: np.ndarray
    free_speed: float
    iterations: int
    loop_gap: float
    undetermined: int
    contact_frames: np.ndarray


class ContactStepper:
    """Time steps of a Pinocchio model (gravity off) held by frictional point contacts."""

    def __init__(self, model, contacts: FrictionalContacts, dt: float) -> None:
        import pinocchio as pin

        self.model = model
        self.data = model.createData()
        self.contacts = contacts
        self.dt = float(dt)
        self.size = 3 * contacts.count
        self.solver = pin.ADMMConstraintSolver(self.size)
        self.settings = pin.ADMMSolverSettings()
        for name in ("absolute", "relative"):
            setattr(self.settings, f"{name}_feasibility_tol", SOLVER_TOLERANCE)
            setattr(self.settings, f"{name}_complementarity_tol", SOLVER_TOLERANCE)
        self.settings.max_iterations = MAX_ITERATIONS
        self.result = pin.ADMMSolverResult()
        self.cholesky = pin.ConstraintCholeskyDecomposition(
            model, self.data, contacts.models, contacts.datas
        )

    def step(self, time: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> Step:
        """One step from (q, v) under generalized forces tau ``(nv,)`` (no gravity).

        Raises:
            SolverFailure: the NCP solver did not converge, or gave non-finite forces.
        """
        import pinocchio as pin

        model, data, contacts, dt = self.model, self.data, self.contacts, self.dt
        v_free = v + dt * pin.aba(model, data, q, v, tau)
        pin.crba(model, data, q)
        pin.computeJointJacobians(model, data, q)
        gaps, frames = self._gaps_and_frames()
        self.cholesky.compute(model, data, contacts.models, contacts.datas, DELASSUS_DAMPING)
        delassus = self.cholesky.getDelassusOperatorCholeskyExpression().matrix()
        jacobian = pin.getConstraintsJacobian(model, data, contacts.models, contacts.datas)
        loop_gap = float(np.linalg.norm(gaps, axis=1).max())
        gaps = np.where(np.linalg.norm(gaps, axis=1, keepdims=True) > GAP_FLOOR, gaps, 0.0)
        drift = (jacobian @ v_free + gaps.ravel() / (GAP_STEPS * dt)) / dt
        forces, iterations = self._solve(time, delassus, drift)
        mass = np.triu(data.M) + np.triu(data.M, 1).T  # crba fills the upper triangle
        velocity = v_free + np.linalg.solve(mass, jacobian.T @ (dt * forces))
        sigma = delassus @ forces + drift  # /dt: back to a velocity below
        return Step(
            velocity=velocity,
            contact_forces=forces.reshape(-1, 3),
            contact_velocities=(dt * sigma).reshape(-1, 3),
            free_speed=float(np.linalg.norm(dt * drift.reshape(-1, 3), axis=1).max()),
            iterations=iterations,
            loop_gap=loop_gap,
            undetermined=_null_dimension(jacobian),
            contact_frames=frames,
        )

    def _gaps_and_frames(self) -> tuple[np.ndarray, np.ndarray]:
        """``(n, 3)`` each object point in its fingertip's frame, ``(n, 4, 4)`` palm from it.

        The kinematics of ``self.data`` must be those of the step's q.
        """
        contacts = self.contacts
        gaps = np.empty((contacts.count, 3))
        frames = np.empty((contacts.count, 4, 4))
        for k, (constraint, constraint_data) in enumerate(
            zip(contacts.models, contacts.datas, strict=True)
        ):
            constraint.calc(self.model, self.data, constraint_data)
            inner = constraint_data.extract()
            gaps[k] = inner.c1Mc2.translation  # the object's point, in the fingertip's frame
            frames[k] = inner.oMc1.homogeneous
        return gaps, frames

    def _solve(self, time: float, delassus: np.ndarray, drift: np.ndarray):
        """``(3n,)`` the NCP's contact forces and the solver's iterations.

        Raises:
            SolverFailure: the solver did not converge, or gave non-finite forces.
        """
        import pinocchio as pin

        # the bilateral solution sets the forces' scale, and with it the absolute tolerances
        scale = max(1.0, float(np.abs(np.linalg.solve(delassus, drift)).max()))
        for name in ("absolute_feasibility_tol", "absolute_complementarity_tol"):
            setattr(self.settings, name, SOLVER_TOLERANCE * scale)
        self.result.clearConstraintImpulseGuess()
        converged = self.solver.solve(
            pin.DelassusOperatorDense(delassus),
            drift,
            self.contacts.models,
            self.contacts.datas,
            self.settings,
            self.result,
        )
        forces = np.array(self.result.retrieveConstraintImpulses())
        iterations = int(self.result.iterations)
        if not (converged and self.result.converged) or not np.all(np.isfinite(forces)):
            raise SolverFailure(
                "Pinocchio's ADMM contact solver",
                time,
                iterations,
                f"at dt = {self.dt:g} (tolerance {SOLVER_TOLERANCE:g}, at most "
                f"{self.settings.max_iterations} iterations)",
            )
        return forces, iterations


def _null_dimension(jacobian: np.ndarray) -> int:
    """Rows of the constraint Jacobian ``(3n, nv)`` beyond its numerical rank."""
    values = np.linalg.svd(jacobian, compute_uv=False)
    return int(len(jacobian) - np.sum(values > RANK_TOLERANCE * values.max()))
