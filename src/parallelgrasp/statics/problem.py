"""The grasp problem: one formulation of the statics of N grasps, for every solver.

Unknowns: the contact wrenches ``lambda`` (``q`` components a contact, in its contact frame,
see :mod:`.contact`) and the actuator efforts ``e``. Equations:

- object equilibrium ``G lambda + F_ext = 0``, ``G`` the grasp matrix (moments about the
  palm origin);
- joint equilibrium ``J_h^T lambda = T e + c_tau``, ``J_h`` the hand Jacobian (the
  contact-frame velocity components of each fingertip per joint rate), ``T`` the
  motor-to-joint transmission, ``c_tau = -K (theta - delta)`` the springs. A hand with
  position couplings (``theta = E u + c``) holds it only along its coordinates,
  ``E^T (J_h^T lambda - T e - c_tau) = 0``: the rest of each coupled joint's torque is the
  coupling's reaction, which the equations leave free (a family: the conic solver).

Constraints: every contact wrench in its cone, every cable pulling (``e > 0``) and, with a
limit, every ``|actuation torque| <= T_max``. With point contacts, fingers whose ``J_h`` block
is square and as many actuators as the object's six DoF, the problem is square: the paper's
screw Jacobian ``J^T = G J_h^-T`` gives the unique solution (:mod:`.square`). Otherwise the
efforts and wrenches form a family and feasibility is the existence of a member inside the
cones (:mod:`.general`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..kinematics import as_batch, cross
from ..model import HandModel
from .contact import ContactModel, surface_frames
from .load import Load
from .objectives import DEFAULT_OBJECTIVE, Objective, check_objective
from .springs import Design, spring_torques
from .transmission import Actuation, TorqueLimit, actuator_limits, collapsed_limit, joint_fingers


@dataclass(frozen=True)
class GraspProblem:
    """The statics of N grasps under one actuation, contact model, load and torque limit.

    Attributes:
        grasp_matrix: ``(N, 6, n q)`` G; column ``(d, c_k x d)`` for a force component along
            ``d`` of contact k, ``(0, n_k)`` for its moment about the normal; palm frame.
        hand_jacobian: ``(N, n q, m)`` J_h, rows in the order of G's columns.
        transmission: ``(m, a)`` T.
        spring_torques: ``(N, m)`` c_tau.
        external_wrench: ``(N, 6)`` F_ext, moments about the palm origin.
        frames: ``(N, n, 3, 3)`` rows ``(n_k, t1_k, t2_k)`` of each contact frame, n_k the
            surface's inward normal (:func:`.contact.surface_frames`).
        contact_points: ``(N, n, 3)`` on the surface (a pad's centre is ``r n_k`` away);
            positions ``(N, 3)`` object centres; palm frame.
        actuation: the actuators (names, pull-only cables, reductions, fingers).
        contact: the contact model (``q = contact.solved_components``).
        friction: Coulomb coefficient mu of every contact (the design's).
        load: the load, as given (its reading of the moment).
        torque_limit: limit on |actuation torque|: one number for every actuator, or a
            tuple, one an actuator, where they differ (:attr:`limits` gives the vector);
            None for none.
        screws: ``(N, 6, m)`` the paper's J^T where the caller has it (the square fast
            path), else None.
        jacobians: ``(N, n, 6, s)`` the fingertip Jacobians J_h was made from (linear then
            angular rows, palm axes; angular rows zero where only screws were known), those of
            the contact points (:func:`pad_contacts`).
        spring_stiffness: ``(m,)`` K of ``c_tau = -K (theta - delta)``: ``dc_tau / dtheta``.
        finger_joints: ``(n,)`` joints of each finger (for the square test); empty: unknown,
            the joints split evenly.
        coordinates: ``(m, u)`` E of a hand with position couplings (the joint rows are
            projected on it), None for a hand whose every joint is a coordinate.
        objective: which member of the family the conic solver reports where the equations
            leave freedom (:mod:`.objectives`); no effect where the problem is square.
    """

    grasp_matrix: np.ndarray
    hand_jacobian: np.ndarray
    transmission: np.ndarray
    spring_torques: np.ndarray
    external_wrench: np.ndarray
    frames: np.ndarray
    contact_points: np.ndarray
    positions: np.ndarray
    actuation: Actuation
    contact: ContactModel
    friction: float
    load: Load
    torque_limit: TorqueLimit = None
    screws: np.ndarray | None = None
    finger_joints: tuple[int, ...] = ()
    jacobians: np.ndarray | None = None
    spring_stiffness: np.ndarray | None = None
    coordinates: np.ndarray | None = None
    objective: Objective = DEFAULT_OBJECTIVE

    @property
    def limits(self) -> np.ndarray | None:
        """``(a,)`` each actuator's limit on |actuation torque|, None for no limit."""
        return actuator_limits(self.torque_limit, self.actuation.count)

    def rows(self, rows: np.ndarray) -> GraspProblem:
        """The problem of some grasps."""
        per_grasp = (
            "grasp_matrix",
            "hand_jacobian",
            "spring_torques",
            "external_wrench",
            "frames",
            "contact_points",
            "positions",
        )
        values = {name: getattr(self, name)[rows] for name in per_grasp}
        for name in ("screws", "jacobians"):
            if getattr(self, name) is not None:
                values[name] = getattr(self, name)[rows]
        return dataclasses.replace(self, **values)

    @property
    def batch(self) -> int:
        """Number of grasps N."""
        return len(self.grasp_matrix)

    @property
    def finger_count(self) -> int:
        """Number of contacts n."""
        return self.frames.shape[1]

    @property
    def components(self) -> int:
        """Unknown wrench components per contact q."""
        return self.contact.solved_components

    @property
    def is_square(self) -> bool:
        """Force-only contacts of three components, square J_h blocks, six actuators.

        Then the equilibrium equations are square and eq. (6) applies.
        """
        q, m = self.components, self.hand_jacobian.shape[2]
        fingers = self.finger_joints or (m / self.finger_count,) * self.finger_count
        return (
            q == 3
            and self.coordinates is None
            and not self.contact.transmits_moment
            and all(s == 3 for s in fingers)
            and self.actuation.count == 6
        )

    def cone(self) -> tuple[np.ndarray, np.ndarray]:
        """The contact model's cone ``S (p, q)``, ``L (r, q)`` at this problem's friction."""
        return self.contact.cone(self.friction)

    def joint_rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The joint equilibrium along the coordinates: ``J_h E``, ``E^T T``, ``E^T c_tau``.

        Returns:
            ``(N, n q, u)``, ``(u, a)`` and ``(N, u)``; ``u = m`` (E = I) without couplings.
        """
        if self.coordinates is None:
            return self.hand_jacobian, self.transmission, self.spring_torques
        e = self.coordinates
        return self.hand_jacobian @ e, e.T @ self.transmission, self.spring_torques @ e

    def joint_residual(self, wrenches: np.ndarray, joint_torques: np.ndarray) -> np.ndarray:
        """``(N, u)`` ``E^T (J_h^T lambda - tau)`` of wrenches ``(N, n q)``, torques ``(N, m)``."""
        residual = np.einsum("nji,nj->ni", self.hand_jacobian, wrenches) - joint_torques
        return residual if self.coordinates is None else residual @ self.coordinates

    def equality_system(self) -> tuple[np.ndarray, np.ndarray]:
        """``A (N, 6 + u, n q + a)`` and ``b (N, 6 + u)`` with ``A [lambda; e] = b``.

        ``u`` the coordinates (``m`` joints without couplings).
        """
        jacobian, transmission, springs = self.joint_rows()
        batch, u, a = self.batch, transmission.shape[0], self.actuation.count
        c = self.grasp_matrix.shape[2]
        matrix = np.zeros((batch, 6 + u, c + a))  # filled block by block: no concatenations
        matrix[:, :6, :c] = self.grasp_matrix
        matrix[:, 6:, :c] = jacobian.transpose(0, 2, 1)
        matrix[:, 6:, c:] = -transmission
        return matrix, np.concatenate([-self.external_wrench, springs], axis=1)


def contact_directions(frames: np.ndarray, model: ContactModel) -> tuple[np.ndarray, np.ndarray]:
    """``(N, n, q, 3)`` the force and the moment (None: none) of each component, palm axes.

    Args:
        frames: ``(N, n, 3, 3)`` rows ``(n_k, t1_k, t2_k)`` of each contact frame.
        model: the contact model (its :meth:`~.contact.ContactModel.basis`).
    """
    basis = model.basis()

    def rotated(rows):  # (q, 3) contact-frame rows to palm axes: one GEMM, (N, n, q, 3)
        return np.moveaxis(np.tensordot(rows, frames, axes=([1], [2])), 0, 2)

    return rotated(basis[:, 0]), rotated(basis[:, 1]) if model.transmits_moment else None


def grasp_matrix(frames: np.ndarray, contact_points: np.ndarray, model: ContactModel) -> np.ndarray:
    """``(N, 6, n q)`` G from contact frames ``(N, n, 3, 3)`` and points ``(N, n, 3)``.

    Column ``(d, c_k x d + u)`` for a component of force d and moment u at contact k.
    """
    forces, moments = contact_directions(frames, model)
    torques = cross(contact_points[:, :, None, :], forces)
    if moments is not None:
        torques += moments
    wrenches = np.concatenate([forces, torques], axis=3)  # (N, n, q, 6)
    batch, n, q = wrenches.shape[:3]  # explicit: an empty batch (N = 0) has no -1 to infer
    return wrenches.reshape(batch, n * q, 6).transpose(0, 2, 1)


def hand_jacobian(
    hand: HandModel, jacobians: np.ndarray, frames: np.ndarray, model: ContactModel
) -> np.ndarray:
    """``(N, n q, m)`` J_h from fingertip Jacobians ``(N, n, 6, s)`` and contact frames.

    Row ``d . v_k + u . omega_k`` for a component of force d and moment u of contact k: the
    power of a unit component. A finger of ``s_k`` joints reads the first ``s_k`` columns of
    its Jacobian.
    """
    forces, moments = contact_directions(frames, model)
    batch, n, q = forces.shape[:3]
    fingers = joint_fingers(hand)
    rows = np.zeros((batch, n, q, hand.joint_count))
    for k in range(n):
        columns = np.flatnonzero(fingers == k)
        own = jacobians[:, k, :, : columns.size]
        rows[:, k][..., columns] = forces[:, k] @ own[:, :3]
        if moments is not None:
            rows[:, k][..., columns] += moments[:, k] @ own[:, 3:]
    return rows.reshape(batch, n * q, hand.joint_count)


def pad_contacts(
    hand: HandModel, frames: np.ndarray, centres: np.ndarray, jacobians: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The real contact points of fingertip pads and the Jacobians of those points.

    A pad of radius r centred at ``o_k`` touches the surface at ``c_k = o_k + r n_k`` (n_k the
    inward normal: from the pad's centre toward the object); the contact is the point of the
    fingertip body there (a spherical pair at ``c_k``: the pad does not roll), whose velocity
    is ``v_o + omega x (c_k - o_k) = v_o + omega x r n_k``. The contact force f then acts at
    ``c_k`` in ``G`` (moment ``c_k x f``), and the joints feel its moment about the pad
    centre, ``r n_k x f`` (that of the tangential force: the normal part is parallel), through
    the shifted rows.

    Args:
        hand: the hand (its pad radii).
        frames: ``(N, n, 3, 3)`` contact frames (row 0 the inward normal), palm axes.
        centres: ``(N, n, 3)`` pad centres, palm frame.
        jacobians: ``(N, n, 6, s)`` the pad centres' Jacobians, linear then angular rows.

    Returns:
        ``(N, n, 3)`` contact points and ``(N, n, 6, s)`` their Jacobians.

    Raises:
        InvalidInput: Jacobians without angular rows (a pad needs the fingertip's rotation).
    """
    radii = hand.pads
    if not np.any(jacobians[:, radii != 0, 3:]) and len(jacobians):
        raise InvalidInput(
            "jacobians",
            "fingertip pads need the fingertip Jacobians' angular rows "
            "(parallelgrasp.screws.finger_jacobians), not Jacobians made from screws",
        )
    offsets = radii[None, :, None] * frames[:, :, 0]  # r n_k: from the pad centre to the contact
    shifted = jacobians.copy()
    angular = np.moveaxis(jacobians[:, :, 3:], 2, 3)  # (N, n, s, 3) each joint's omega
    shifted[:, :, :3] += np.moveaxis(cross(angular, offsets[..., None, :]), 3, 2)
    return centres + offsets, shifted


def contact_jacobians(
    hand: HandModel, positions: object, contacts: object, jacobians: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The contact points on the surface and their fingertip Jacobians, as the problem has them.

    Args:
        hand: the hand.
        positions: ``(N, 3)`` object centres, palm frame.
        contacts: ``(N, n, 3)`` the hand's contact points at the poses (pad centres where the
            fingers have pads), palm frame.
        jacobians: ``(N, n, 6, s)`` their fingertip Jacobians.

    Returns:
        ``(N, n, 3)`` and ``(N, n, 6, s)``: unchanged without pads (:func:`pad_contacts`).
    """
    contacts = np.asarray(contacts, dtype=float)
    jacobians = np.asarray(jacobians, dtype=float)
    if not np.any(hand.pads):
        return contacts, jacobians
    return pad_contacts(hand, surface_frames(hand, positions, contacts), contacts, jacobians)


def check_screws(hand: HandModel, batch: int, screws: object) -> None:
    """Refuse screws that are not ``(batch, 6, m)`` (``None`` passes: there are none)."""
    if screws is not None and np.shape(screws) != (batch, 6, hand.joint_count):
        raise InvalidInput(
            "screws", f"expected shape ({batch}, 6, {hand.joint_count}), got {np.shape(screws)}"
        )


def build_problem(
    hand: HandModel,
    joint_angles: object,
    jacobians: np.ndarray,
    positions: object,
    contact_points: object,
    design: Design,
    load: Load,
    actuation: Actuation,
    contact: ContactModel,
    torque_limit: TorqueLimit | object = None,
    screws: np.ndarray | None = None,
    objective: Objective = DEFAULT_OBJECTIVE,
) -> GraspProblem:
    """The grasp problem of N grasps.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` [rad].
        jacobians: ``(N, n, 6, s)`` fingertip Jacobians, linear then angular rows, palm axes
            (:func:`parallelgrasp.screws.finger_jacobians`).
        positions: ``(N, 3)`` object centres, palm frame.
        contact_points: ``(N, n, 3)`` the hand's contact points at the pose, palm frame (the
            pad centres where the fingers have pads: :func:`pad_contacts` moves them).
        design: springs (and the ratio ``actuation`` was built with).
        load: the external wrench.
        actuation: the actuators (:func:`.transmission.hand_actuation`).
        contact: the contact model.
        torque_limit: limit on |actuation torque|: a number for every actuator or a
            sequence, one an actuator; None for none.
        screws: ``(N, 6, m)`` J^T for the square fast path, when known.
        objective: the member of an indeterminate grasp's family to report
            (:mod:`.objectives`); the smallest largest torque by default.

    Raises:
        InvalidInput: arrays of the wrong shape, a bad limit or one of the wrong length, an
            objective that is not an :class:`~.objective.Objective`.
    """
    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    positions = as_batch(positions, "position", (3,))
    contacts = as_batch(contact_points, "contact_points", (hand.finger_count, 3))
    batch = len(joint_angles)
    jacobians = np.asarray(jacobians, dtype=float)
    if jacobians.shape[:3] != (batch, hand.finger_count, 6) or (
        jacobians.shape[3] < hand.max_joints
    ):
        raise InvalidInput(
            "jacobians",
            f"expected shape ({batch}, {hand.finger_count}, 6, {hand.max_joints}), got "
            f"{jacobians.shape}",
        )
    check_screws(hand, batch, screws)
    check_objective(objective)
    frames = surface_frames(hand, positions, contacts)
    if np.any(hand.pads):
        contacts, jacobians = pad_contacts(hand, frames, contacts, jacobians)
        screws = None  # made at the pad centres: the square path would apply them there
    return GraspProblem(
        grasp_matrix=grasp_matrix(frames, contacts, contact),
        hand_jacobian=hand_jacobian(hand, jacobians, frames, contact),
        transmission=actuation.coupling,
        spring_torques=spring_torques(design, joint_angles),
        external_wrench=load.about_palm(positions),
        frames=frames,
        contact_points=contacts,
        positions=positions,
        actuation=actuation,
        contact=contact,
        friction=float(design.friction),
        load=load,
        torque_limit=collapsed_limit(actuator_limits(torque_limit, actuation.count)),
        screws=None if screws is None else np.asarray(screws, dtype=float),
        finger_joints=hand.finger_joint_counts,
        jacobians=jacobians,
        spring_stiffness=np.asarray(design.stiffness, dtype=float),
        coordinates=hand.coordinates.matrix if hand.couplings else None,
        objective=objective,
    )
