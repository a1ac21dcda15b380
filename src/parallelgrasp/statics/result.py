"""The solution of a grasp problem, with how it was made, and the one feasibility test."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .contact import ContactModel, friction_margin, in_cone
from .problem import GraspProblem, contact_directions
from .transmission import Actuation


def rows_of(value: object, rows: np.ndarray) -> object:
    """``value[rows]`` for per-grasp arrays and objects with ``rows``; anything else as is."""
    if isinstance(value, np.ndarray):
        return value[rows]
    if hasattr(value, "rows"):
        return value.rows(rows)
    return value


@dataclass(frozen=True)
class Feasibility:
    """The feasibility test of eq. (8) and the actuators, shared by every solver.

    Attributes:
        cable_positive: ``(N, n)`` every cable of the finger pulls (effort > 0).
        in_friction_cone: ``(N, n)`` the contact wrench is inside its cone (eq. 8).
        within_limit: ``(N,)`` every |actuation torque| <= its actuator's torque limit.
        feasible: ``(N,)`` solved, non-singular, all of the above.
        limit_blocks: ``(N,)`` feasible but for the torque limit.
        friction_blocks: ``(N,)`` infeasible by friction alone: solved, every cable pulling,
            within the torque limit, and some contact wrench outside its cone.
    """

    cable_positive: np.ndarray
    in_friction_cone: np.ndarray
    within_limit: np.ndarray
    feasible: np.ndarray
    limit_blocks: np.ndarray
    friction_blocks: np.ndarray


def assess(
    problem: GraspProblem, efforts: np.ndarray, wrenches: np.ndarray, solved: np.ndarray
) -> Feasibility:
    """Test solved efforts ``(N, a)`` and contact wrenches ``(N, n, q)`` (NaN: unsolved)."""
    actuation = problem.actuation
    with np.errstate(invalid="ignore"):
        pulling = (efforts > 0) | ~actuation.pull_only
        torques = np.abs(actuation.torques(efforts))
        limits = problem.limits
        within = (
            np.ones(len(efforts), dtype=bool) if limits is None else (torques <= limits).all(axis=1)
        )
    cables = (
        np.stack(
            [pulling[:, actuation.owner == k].all(axis=1) for k in range(problem.finger_count)],
            axis=1,
        )
        & solved[:, None]
    )
    cones = in_cone(wrenches, problem.contact, problem.friction) & solved[:, None]
    pulled = solved & cables.all(axis=1)
    held = pulled & cones.all(axis=1)
    slides = pulled & within & ~cones.all(axis=1)
    return Feasibility(cables, cones, within & solved, held & within, held & ~within, slides)


@dataclass(frozen=True)
class StaticsResult:
    """Statics of N grasps, and how they were obtained.

    Rows that are singular, or (for the conic solver) have no admissible solution, hold NaN.

    Attributes:
        actuation_torques: ``(N, a)`` torque each actuator puts on its first joint (for the
            paper's hand: per finger the base torque and the cable torque a_tau_k2).
        efforts: ``(N, a)`` actuator efforts e (a_tau = T e).
        joint_torques: ``(N, m)`` total joint torques tau = T e + c_tau.
        contact_wrenches: ``(N, n, q)`` per contact ``(f_n, f_t1, f_t2[, m_n])`` in its
            contact frame (``q = contact_model.components``).
        fingertip_forces: ``(N, n, 3)`` force of each finger on the object, palm frame.
        contact_normals: ``(N, n, 3)`` unit inward normals n_k = (p - c_k)/|p - c_k|.
        normal_forces: ``(N, n)`` n_k . F_k.
        tangential_forces: ``(N, n)`` |F_k - (n_k . F_k) n_k|.
        cable_positive, in_friction_cone, within_limit: ``(N, n)``, ``(N, n)``, ``(N, a)``;
            feasible, limit_blocks, friction_blocks: ``(N,)``; see :class:`Feasibility`.
        singular: ``(N,)`` the grasp is singular (:mod:`.singular`: cond_2 of the
            equilibrium equations above ``SINGULAR_CONDITION``), the same for every solver.
        det_ja: ``(N,)`` det(J_a^T) where J_a^T is square (the paper's hand), else NaN.
        screws: ``(N, 6, m)`` J^T, moments about the palm origin, when the grasp has one.
        contact_points: ``(N, n, 3)`` palm frame.
        external_wrench: ``(N, 6)`` F_ext, moments about the palm origin.
        friction: mu used.
        load_point: where the load's moment is taken (``"object"`` or ``"palm"``).
        actuation: the actuators (:class:`.transmission.Actuation`).
        contact_model: the contact model (:class:`.contact.ContactModel`).
        torque_limit: the limit on |actuation torque|: one number, or a tuple one an
            actuator where they differ; None for none.
        solver: ``"square"`` (eq. 6) or ``"conic"`` (the general grasp problem).
        problem: the grasp problem solved.
    """

    actuation_torques: np.ndarray
    efforts: np.ndarray
    joint_torques: np.ndarray
    contact_wrenches: np.ndarray
    fingertip_forces: np.ndarray
    contact_normals: np.ndarray
    normal_forces: np.ndarray
    tangential_forces: np.ndarray
    cable_positive: np.ndarray
    in_friction_cone: np.ndarray
    within_limit: np.ndarray
    feasible: np.ndarray
    limit_blocks: np.ndarray
    friction_blocks: np.ndarray
    singular: np.ndarray
    det_ja: np.ndarray
    screws: np.ndarray | None
    contact_points: np.ndarray
    external_wrench: np.ndarray
    friction: float
    load_point: str
    actuation: Actuation
    contact_model: ContactModel
    torque_limit: float | tuple[float, ...] | None
    solver: str
    problem: GraspProblem

    def rows(self, rows: np.ndarray) -> StaticsResult:
        """The statics of some grasps (every per-grasp array indexed)."""
        return StaticsResult(
            **{f.name: rows_of(getattr(self, f.name), rows) for f in dataclasses.fields(self)}
        )

    def equilibrium_residual(self) -> np.ndarray:
        """``(N,)`` max of |G lambda + F_ext| and |E^T (J_h^T lambda - tau)|; NaN where unsolved.

        ``E`` the identity without couplings: every joint balanced.
        """
        problem = self.problem
        q, n = problem.components, problem.finger_count
        wrenches = self.contact_wrenches[..., :q].reshape(len(self.feasible), n * q)
        body = np.einsum("nij,nj->ni", problem.grasp_matrix, wrenches) + self.external_wrench
        joints = problem.joint_residual(wrenches, self.joint_torques)  # along the coordinates
        residual = np.maximum(np.abs(body).max(axis=1), np.abs(joints).max(axis=1))
        if (
            self.screws is not None
            and not problem.contact.transmits_moment
            and problem.coordinates is None  # J^T tau omits the couplings' reactions
        ):
            # the paper's form too, J^T tau + F_ext (a soft finger's moments are not in J^T)
            # where a finger has no screws (a rank-deficient finger's are NaN) only the
            # grasp problem's own form is defined
            screw_wrench = np.einsum("nij,nj->ni", self.screws, self.joint_torques)
            screw_residual = np.abs(screw_wrench + self.external_wrench).max(1)
            defined = np.isfinite(self.screws).all(axis=(1, 2))
            residual = np.where(defined, np.maximum(residual, screw_residual), residual)
        return residual

    def fingertip_wrench_residual(self) -> np.ndarray:
        """``(N,)`` max |sum_k (F_k, c_k x F_k + m_k n_k) + F_ext|: the contact wrenches add up."""
        forces = self.fingertip_forces
        moments = np.cross(self.contact_points, forces).sum(axis=1)
        if self.contact_model.transmits_moment:
            q = self.contact_model.solved_components
            couples = contact_directions(self.problem.frames, self.contact_model)[1]
            moments += np.einsum("nkq,nkqi->ni", self.contact_wrenches[..., :q], couples)
        total = np.concatenate([forces.sum(axis=1), moments], axis=1)
        return np.abs(total + self.external_wrench).max(axis=1)

    @property
    def max_actuation_torque(self) -> np.ndarray:
        """``(N,)`` max_i |actuation torque i|."""
        return np.abs(self.actuation_torques).max(axis=1)

    def over_limit(self) -> np.ndarray:
        """``(N, a)`` each |actuation torque| minus its actuator's limit (> 0: over it).

        All -inf without a limit; NaN where unsolved.
        """
        limits = self.problem.limits
        torques = np.abs(self.actuation_torques)
        if limits is None:
            return np.where(np.isnan(torques), np.nan, -np.inf)
        return torques - limits

    @property
    def friction_margin(self) -> np.ndarray:
        """``(N,)`` :func:`.contact.friction_margin` of the contact wrenches."""
        return friction_margin(self.contact_wrenches, self.contact_model, self.friction)

    def describe(self) -> dict[str, object]:
        """How the result was made: actuation, contact model, load (reading), limit, solver."""
        return {
            "actuation": self.actuation.name,
            "contact_model": self.contact_model.name,
            "torsional_friction": float(self.contact_model.torsional_friction),
            **self.contact_model.parameters(),
            "load": [float(v) for v in self.problem.load.wrench],
            "load_point": self.load_point,
            "torque_limit": self.torque_limit,
            "solver": self.solver,
            "objective": self.problem.objective.describe(),
        }


def assemble(
    problem: GraspProblem,
    efforts: np.ndarray,
    wrenches: np.ndarray,
    singular: np.ndarray,
    solved: np.ndarray,
    solver: str,
    det_ja: np.ndarray | None = None,
    limit_blocks: np.ndarray | None = None,
) -> StaticsResult:
    """A result from efforts ``(N, a)`` and solved wrench components ``(N, n, q)``.

    ``limit_blocks``: the grasps that only the torque limit makes infeasible, when the solver
    found them itself (a conic solver has no solution to test where the limit bites).
    """
    batch, n = problem.batch, problem.finger_count
    efforts = np.where(solved[:, None], efforts, np.nan)
    wrenches = np.where(solved[:, None, None], wrenches, np.nan)
    report = np.zeros((batch, n, problem.contact.components))
    report[..., : wrenches.shape[2]] = wrenches
    report[~solved] = np.nan
    joint_torques = efforts @ problem.transmission.T + problem.spring_torques
    directions = contact_directions(problem.frames, problem.contact)[0]
    forces = (wrenches[..., None, :] @ directions)[..., 0, :]  # sum_q lambda_q d_q
    normal = wrenches[..., 0]  # a contact model's first component is its normal force
    tangential = np.linalg.norm(forces - normal[..., None] * problem.frames[:, :, 0], axis=2)
    test = assess(problem, efforts, report, solved)
    return StaticsResult(
        actuation_torques=problem.actuation.torques(efforts),
        efforts=efforts,
        joint_torques=joint_torques,
        contact_wrenches=report,
        fingertip_forces=forces,
        contact_normals=problem.frames[:, :, 0],
        normal_forces=normal,
        tangential_forces=tangential,
        cable_positive=test.cable_positive,
        in_friction_cone=test.in_friction_cone,
        within_limit=test.within_limit,
        feasible=test.feasible & ~singular,
        limit_blocks=(test.limit_blocks if limit_blocks is None else limit_blocks) & ~singular,
        friction_blocks=test.friction_blocks & ~singular,
        singular=singular,
        det_ja=np.full(batch, np.nan) if det_ja is None else det_ja,
        screws=problem.screws,
        contact_points=problem.contact_points,
        external_wrench=problem.external_wrench,
        friction=problem.friction,
        load_point=problem.load.point,
        actuation=problem.actuation,
        contact_model=problem.contact,
        torque_limit=problem.torque_limit,
        solver=solver,
        problem=problem,
    )
