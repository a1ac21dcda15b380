"""Position couplings of finger joints and the hand's independent coordinates.

A coupling (a URDF ``<mimic>``, SimpleTransmissions that share one actuator, a sidecar's
``couplings:`` entry) ties a joint's position to another's: ``theta_j = m theta_i + c``. It
removes a coordinate, unlike a tendon (``tau = T e``, :class:`.hand.Actuator`), which maps
efforts and leaves the joints free. Resolved, the couplings give the hand's independent
coordinates ``u`` and ``theta = E u + c``.

The model stays Pinocchio's full tree (every joint its own q and v) and the toolkit reduces it
with ``E`` itself, rather than through ``pinocchio.transformJointIntoMimic``: a mimic joint
has no velocity of its own in Pinocchio, so the per-joint Jacobian columns (each coupled
joint's screw, its limits, the coupling's reactions ``J_h^T lambda - tau`` that the statics
solve for) would be gone; and every array of the toolkit indexes joints by their q.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError


@dataclass(frozen=True)
class Coupling:
    """``theta_follower = multiplier * theta_leader + offset`` [rad, or m for a prismatic joint].

    Attributes:
        follower: the coupled joint.
        leader: the joint it follows (it may be in another finger).
        multiplier: m (non-zero).
        offset: c.
        origin: where it was read, for messages (``"<mimic>"``, ``"transmission X"``,
            ``"couplings[2]"``).
    """

    follower: str
    leader: str
    multiplier: float
    offset: float = 0.0
    origin: str = "<mimic>"


@dataclass(frozen=True)
class Coordinates:
    """The hand's independent coordinates: ``theta = E u + c``.

    Attributes:
        names: ``(u,)`` the joint whose angle each coordinate is (a leader, or a free joint).
        matrix: ``(m, u)`` E; row j has one non-zero entry, the multiplier from joint j's
            coordinate (1 for the coordinate's own joint).
        offset: ``(m,)`` c.
        columns: ``(u,)`` the index in the joint arrays of each coordinate's own joint.
    """

    names: tuple[str, ...]
    matrix: np.ndarray
    offset: np.ndarray
    columns: np.ndarray

    @property
    def count(self) -> int:
        """Number of independent coordinates u."""
        return len(self.names)

    def joint_angles(self, coordinates: np.ndarray) -> np.ndarray:
        """``(..., m)`` joint angles from coordinates ``(..., u)``."""
        return np.asarray(coordinates, dtype=float) @ self.matrix.T + self.offset

    def of(self, joint_angles: np.ndarray) -> np.ndarray:
        """``(..., u)`` the coordinates read from joint angles ``(..., m)`` (their own joints)."""
        return np.asarray(joint_angles, dtype=float)[..., self.columns]

    def box(self, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(u,)`` lower and upper bounds of u that keep every joint in ``[lower, upper]`` (m,)."""
        low = np.full(self.count, -np.inf)
        high = np.full(self.count, np.inf)
        for j, row in enumerate(self.matrix):
            i = int(np.flatnonzero(row)[0])
            a = (lower[j] - self.offset[j]) / row[i]
            b = (upper[j] - self.offset[j]) / row[i]
            low[i], high[i] = max(low[i], min(a, b)), min(high[i], max(a, b))
        return low, high


def _root(name: str, by_follower: dict[str, Coupling], source: str) -> tuple[str, float, float]:
    """The independent joint ``name`` follows, and the composed multiplier and offset."""
    multiplier, offset, seen = 1.0, 0.0, [name]
    while name in by_follower:
        coupling = by_follower[name]
        # theta = m_prev (m theta_leader + c) + c_prev
        offset += multiplier * coupling.offset
        multiplier *= coupling.multiplier
        name = coupling.leader
        if name in seen:
            cycle = " -> ".join(seen[seen.index(name) :] + [name])
            raise ModelError(source, f"mimic cycle: {cycle} (a coupling needs a leader)")
        seen.append(name)
    return name, multiplier, offset


def check_couplings(
    couplings: Sequence[Coupling], joint_names: Sequence[str], source: str
) -> tuple[Coupling, ...]:
    """The couplings of finger joints, each follower to its independent leader.

    Args:
        couplings: the couplings read, whose joints are all in the kinematic model.
        joint_names: ``(m,)`` the finger joints.
        source: for messages.

    Raises:
        ModelError: a joint coupled twice, a zero multiplier, a cycle, or a finger joint that
            follows a joint outside the fingers.
    """
    fingers = set(joint_names)
    by_follower: dict[str, Coupling] = {}
    for coupling in couplings:
        if coupling.follower in by_follower:
            other = by_follower[coupling.follower].origin
            raise ModelError(
                source, f"joint {coupling.follower!r} is coupled twice ({other} and "
                f"{coupling.origin})"
            )  # fmt: skip
        if not (np.isfinite(coupling.multiplier) and coupling.multiplier != 0):
            raise ModelError(
                source, f"{coupling.origin} of {coupling.follower!r}: multiplier must be a "
                f"non-zero number, got {coupling.multiplier!r}"
            )  # fmt: skip
        by_follower[coupling.follower] = coupling
    resolved = []
    for coupling in couplings:
        leader, multiplier, offset = _root(coupling.follower, by_follower, source)
        if coupling.follower not in fingers:
            continue  # a joint outside the fingers is held at rest: it moves no contact
        if leader not in fingers:
            raise ModelError(
                source, f"{coupling.origin}: finger joint {coupling.follower!r} follows "
                f"{leader!r}, which is in no finger (list it in a finger)"
            )  # fmt: skip
        resolved.append(Coupling(coupling.follower, leader, multiplier, offset, coupling.origin))
    return tuple(resolved)


def independent_coordinates(
    joint_names: Sequence[str], couplings: Sequence[Coupling]
) -> Coordinates:
    """E and c of resolved couplings (:func:`check_couplings`): a coordinate a free joint."""
    index = {name: j for j, name in enumerate(joint_names)}
    by_follower = {c.follower: c for c in couplings}
    free = [name for name in joint_names if name not in by_follower]
    column = {name: i for i, name in enumerate(free)}
    matrix = np.zeros((len(joint_names), len(free)))
    offset = np.zeros(len(joint_names))
    for name, j in index.items():
        coupling = by_follower.get(name)
        if coupling is None:
            matrix[j, column[name]] = 1.0
        else:
            matrix[j, column[coupling.leader]] = coupling.multiplier
            offset[j] = coupling.offset
    return Coordinates(tuple(free), matrix, offset, np.array([index[n] for n in free], dtype=int))
