"""Statics of the grasp with joint springs and cable underactuation (eqs. 3-8, 13).

``W = J^T tau`` is the wrench the fingers apply to the object; equilibrium is
``W + F_ext = 0``. Joint torques ``tau = C e + c_tau`` with actuator efforts ``e``, the
coupling ``C`` of the URDF transmissions and spring torques ``c_tau = -K (theta - delta)``.
With one actuator per object DoF, ``J_a^T = J^T C`` is square (eq. 6) and
``e = J_a^-T (-F_ext - J^T c_tau)`` is unique.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .errors import InvalidInput, InvalidParameter, UnknownParameter
from .kinematics import as_batch
from .model import HandModel

# cond(J_a^T) above this: a singular configuration. A solve in double precision leaves a
# residual of about 1e-16 cond(J_a^T) |F_ext| (the torques grow like cond |F_ext|), so beyond
# 1e6 the equilibrium of a unit load could no longer be promised to 1e-9.
SINGULAR_CONDITION = 1e6
LOAD_POINTS = ("object", "palm")


@dataclass(frozen=True)
class Load:
    """The external wrench F_ext on the object.

    Attributes:
        wrench: ``(6,)`` force then moment.
        point: ``"object"``: the force acts at the object's centre (as gravity does) and the
            moment is a pure couple; ``"palm"``: the moment is about the palm origin, the
            paper's literal reading of ``F = (0, 0, -1, 0, 0, 0)``.
    """

    wrench: np.ndarray
    point: str = "object"

    def __post_init__(self) -> None:
        wrench = np.asarray(self.wrench, dtype=float)
        if wrench.shape != (6,):
            raise InvalidInput(
                "load", f"expected 6 values FX FY FZ MX MY MZ, got shape {wrench.shape}"
            )
        if not np.all(np.isfinite(wrench)):
            raise InvalidInput("load", "contains NaN or infinite values")
        if self.point not in LOAD_POINTS:
            raise InvalidInput("load point", f"expected 'object' or 'palm', got {self.point!r}")
        object.__setattr__(self, "wrench", wrench)

    def about_palm(self, positions: np.ndarray) -> np.ndarray:
        """``(N, 6)`` wrench with moments about the palm origin, for object positions ``(N, 3)``."""
        wrench = np.broadcast_to(self.wrench, (len(positions), 6)).copy()
        if self.point == "object":
            wrench[:, 3:] += np.cross(positions, wrench[:, :3])
        return wrench

    def describe(self) -> str:
        """One line naming the load and where its moment is taken."""
        values = ", ".join(f"{v:g}" for v in self.wrench)
        where = (
            "force at the object centre"
            if self.point == "object"
            else "moment about the palm origin"
        )
        return f"F_ext = ({values}), {where}"


PAPER_LOAD = Load(np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), "object")


@dataclass(frozen=True)
class Design:
    """Spring and transmission parameters; the design space of Sec. III.B.

    Attributes:
        stiffness: ``(m,)`` spring constants K [torque/rad].
        rest_angles: ``(m,)`` spring rest angles delta [rad].
        ratio: cable transmission ratio r = r_3 / r_2.
        friction: Coulomb coefficient mu.
    """

    stiffness: np.ndarray
    rest_angles: np.ndarray
    ratio: float
    friction: float

    def describe(self) -> dict[str, float]:
        """Values shared by every finger, ``{"K2": 0.5, ..., "r": 1, "mu": 0.7}``."""
        return {
            **_per_joint(self.stiffness, "K"),
            **_per_joint(self.rest_angles, "delta"),
            "r": self.ratio,
            "mu": self.friction,
        }


def _per_joint(values: np.ndarray, prefix: str) -> dict[str, float]:
    out = {}
    for j in range(3):
        column = values[j::3]
        if column.size and np.all(column == column[0]):
            out[f"{prefix}{j + 1}"] = float(column[0])
    return out


DESIGN_NAME = re.compile(r"^(K|delta)(\d+)$")


def hand_design(hand: HandModel, overrides: Mapping[str, float | None] | None = None) -> Design:
    """The model's design with overrides applied to every finger.

    Args:
        hand: the hand whose model values are the defaults.
        overrides: ``K<j>`` / ``delta<j>`` for joint j of each finger (1-based), ``r`` (or
            ``ratio``) and ``mu``; ``None`` values are ignored.

    Raises:
        UnknownParameter, InvalidParameter: bad names or values.
    """
    stiffness, rest = hand.stiffness.copy(), hand.rest_angles.copy()
    ratio, friction = hand.transmission_ratio, hand.friction
    s = hand.joints_per_finger
    known = (
        [f"K{j}" for j in range(1, s + 1)] + [f"delta{j}" for j in range(1, s + 1)] + ["r", "mu"]
    )
    for name, value in (overrides or {}).items():
        if value is None:
            continue
        value = float(value)
        if not math.isfinite(value):
            raise InvalidParameter(name, value, "not finite")
        match = DESIGN_NAME.match(name)
        if name in ("r", "ratio"):
            if value <= 0:
                raise InvalidParameter("r", value, "a transmission ratio must be positive")
            ratio = value
        elif name == "mu":
            if value <= 0:
                raise InvalidParameter("mu", value, "a friction coefficient must be positive")
            friction = value
        elif match and 1 <= int(match.group(2)) <= s:
            j = int(match.group(2)) - 1
            if match.group(1) == "K":
                if value < 0:
                    raise InvalidParameter(name, value, "a stiffness must be >= 0")
                stiffness[j::s] = value
            else:
                lower, upper = hand.lower[j::s], hand.upper[j::s]
                if np.any(value < lower) or np.any(value > upper):
                    raise InvalidParameter(
                        name, value, f"outside the joint limits [{lower.max():g}, {upper.min():g}]"
                    )
                rest[j::s] = value
        else:
            raise UnknownParameter(name, known)
    return Design(stiffness, rest, ratio, friction)


@dataclass(frozen=True)
class StaticsResult:
    """Statics of N grasps; rows where ``singular`` is True hold NaN.

    Attributes:
        actuation_torques: ``(N, a)`` torque each actuator puts on its first joint (for the
            paper's hand: per finger the base torque and the cable torque a_tau_k2).
        joint_torques: ``(N, m)`` total joint torques tau = a_tau + c_tau.
        fingertip_forces: ``(N, n, 3)`` force of each finger on the object, palm frame.
        contact_normals: ``(N, n, 3)`` unit inward normals n_k = (p - c_k)/|p - c_k|.
        normal_forces: ``(N, n)`` n_k . F_k.
        tangential_forces: ``(N, n)`` |F_k - (n_k . F_k) n_k|.
        cable_positive: ``(N, n)`` every cable of the finger pulls (positive effort).
        in_friction_cone: ``(N, n)`` |F_perp| <= mu F_n and F_n > 0 (eq. 8).
        feasible: ``(N,)`` non-singular, every cable pulls, every force in its cone.
        singular: ``(N,)`` cond(J_a^T) above ``SINGULAR_CONDITION`` or a singular finger.
        det_ja: ``(N,)`` det(J_a^T).
        screws: ``(N, 6, m)`` J^T, moments about the palm origin.
        contact_points: ``(N, n, 3)`` palm frame.
        external_wrench: ``(N, 6)`` F_ext, moments about the palm origin.
        friction: mu used.
        load_point: where the load's moment is taken (``"object"`` or ``"palm"``).
    """

    actuation_torques: np.ndarray
    joint_torques: np.ndarray
    fingertip_forces: np.ndarray
    contact_normals: np.ndarray
    normal_forces: np.ndarray
    tangential_forces: np.ndarray
    cable_positive: np.ndarray
    in_friction_cone: np.ndarray
    feasible: np.ndarray
    singular: np.ndarray
    det_ja: np.ndarray
    screws: np.ndarray
    contact_points: np.ndarray
    external_wrench: np.ndarray
    friction: float
    load_point: str

    def equilibrium_residual(self) -> np.ndarray:
        """``(N,)`` max |J^T tau + F_ext|; NaN on singular rows."""
        wrench = np.einsum("nij,nj->ni", self.screws, self.joint_torques)
        return np.abs(wrench + self.external_wrench).max(axis=1)

    def fingertip_wrench_residual(self) -> np.ndarray:
        """``(N,)`` max |sum_k (F_k, c_k x F_k) - J^T tau|: the fingertip wrenches add up."""
        forces = self.fingertip_forces
        total = np.concatenate(
            [forces.sum(axis=1), np.cross(self.contact_points, forces).sum(axis=1)], axis=1
        )
        return np.abs(total - np.einsum("nij,nj->ni", self.screws, self.joint_torques)).max(axis=1)

    @property
    def max_actuation_torque(self) -> np.ndarray:
        """``(N,)`` max_i |actuation torque i|."""
        return np.abs(self.actuation_torques).max(axis=1)

    @property
    def friction_margin(self) -> np.ndarray:
        """``(N,)`` min over fingers of (mu F_n - |F_perp|) / |F_k|: > 0 inside every cone."""
        magnitude = np.linalg.norm(self.fingertip_forces, axis=2)
        with np.errstate(divide="ignore", invalid="ignore"):
            margin = (self.friction * self.normal_forces - self.tangential_forces) / magnitude
        return margin.min(axis=1)


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents ``(..., 3)`` completing each unit normal to an orthonormal frame."""
    helper = np.where(np.abs(normals[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    first = np.cross(normals, helper)
    first /= np.linalg.norm(first, axis=-1, keepdims=True)
    return first, np.cross(normals, first)


def spring_torques(design: Design, joint_angles: np.ndarray) -> np.ndarray:
    """``(N, m)`` c_tau = -K (theta - delta)."""
    return -design.stiffness * (joint_angles - design.rest_angles)


def cable_columns(hand: HandModel) -> np.ndarray:
    """``(a,)`` True for the actuators that are cables (sign-constrained, pull only)."""
    return np.array([a.is_cable for a in hand.actuators])


def actuator_fingers(hand: HandModel) -> np.ndarray:
    """``(a,)`` index of the finger each actuator belongs to (by its first joint)."""
    s = hand.joints_per_finger
    return np.array([a.joint_indices[0] // s for a in hand.actuators])


def solve_statics(
    hand: HandModel,
    joint_angles: object,
    screws: np.ndarray,
    positions: object,
    contact_points: object,
    design: Design | None = None,
    load: Load = PAPER_LOAD,
) -> StaticsResult:
    """Solve eq. (6) for the actuation, then joint torques, fingertip forces and cones.

    Args:
        hand: the hand (coupling from its transmissions).
        joint_angles: ``(N, m)`` grasp joint angles [rad].
        screws: ``(N, 6, m)`` J^T from :func:`parallelgrasp.screws.screw_jacobian`.
        positions: ``(N, 3)`` object positions p, palm frame.
        contact_points: ``(N, n, 3)`` contact points c_k, palm frame.
        design: springs, ratio and mu; the model's own when omitted.
        load: the external wrench.
    """
    design = design or hand_design(hand)
    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    positions = as_batch(positions, "position", (3,))
    contacts = as_batch(contact_points, "contact_points", (hand.finger_count, 3))
    screws = np.asarray(screws, dtype=float)
    batch, m, n, s = len(joint_angles), hand.joint_count, hand.finger_count, hand.joints_per_finger
    if screws.shape != (batch, 6, m):
        raise InvalidInput("screws", f"expected shape ({batch}, 6, {m}), got {screws.shape}")
    coupling = hand.coupling_matrix(design.ratio)
    if coupling.shape[1] != 6:
        raise InvalidInput(
            "actuation", f"{coupling.shape[1]} actuators: the square solve of eq. (6) needs 6"
        )
    finger_singular = ~np.all(np.isfinite(screws), axis=(1, 2))
    screws_safe = np.where(np.isfinite(screws), screws, 0.0)
    ja = screws_safe @ coupling  # (N, 6, 6)
    singular = finger_singular | (np.linalg.cond(ja) > SINGULAR_CONDITION)
    det_ja = np.where(finger_singular, np.nan, np.linalg.det(ja))
    ja = np.where(singular[:, None, None], np.eye(6), ja)

    external = load.about_palm(positions)
    springs = spring_torques(design, joint_angles)
    rhs = -external - np.einsum("nij,nj->ni", screws_safe, springs)
    effort = np.linalg.solve(ja, rhs[..., None])[..., 0]  # (N, a)
    joint_torques = effort @ coupling.T + springs

    first_reduction = np.array([a.reductions[0] for a in hand.actuators])
    actuation = effort * first_reduction
    force_columns = screws_safe[:, :3, :].reshape(batch, 3, n, s)
    forces = np.einsum("nikj,nkj->nki", force_columns, joint_torques.reshape(batch, n, s))
    inward = positions[:, None, :] - contacts
    normals = inward / np.linalg.norm(inward, axis=2, keepdims=True)
    normal_forces = np.einsum("nki,nki->nk", normals, forces)
    tangential = np.linalg.norm(forces - normal_forces[..., None] * normals, axis=2)

    cables = cable_columns(hand)
    owner = actuator_fingers(hand)
    pulling = (effort > 0) | ~cables
    cable_positive = np.stack([pulling[:, owner == k].all(axis=1) for k in range(n)], axis=1)
    in_cone = (normal_forces > 0) & (tangential <= design.friction * normal_forces)
    feasible = ~singular & cable_positive.all(axis=1) & in_cone.all(axis=1)

    def masked(array: np.ndarray) -> np.ndarray:
        shape = (batch,) + (1,) * (array.ndim - 1)
        return np.where(singular.reshape(shape), np.nan, array)

    return StaticsResult(
        actuation_torques=masked(actuation),
        joint_torques=masked(joint_torques),
        fingertip_forces=masked(forces),
        contact_normals=normals,
        normal_forces=masked(normal_forces),
        tangential_forces=masked(tangential),
        cable_positive=cable_positive & ~singular[:, None],
        in_friction_cone=in_cone & ~singular[:, None],
        feasible=feasible,
        singular=singular,
        det_ja=det_ja,
        screws=screws,
        contact_points=contacts,
        external_wrench=external,
        friction=design.friction,
        load_point=load.point,
    )
