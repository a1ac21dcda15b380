"""The grasp's mobility: how many DoF the object keeps, and what each finger does to it.

The hand and the object form a closed chain: the palm, the object and the finger links are
bodies, the finger joints revolute (or prismatic) pairs and each point contact a spherical
pair (three rotations: the fingertip stays on its contact point). Grubler's count for it is
``M = 6 (bodies - 1 - pairs) + sum of pair freedoms = 6 - 3 n + sum_k s_k``. At a pose the
velocity constraints ``J_k theta_k' = v + omega x (c_k - p)`` (``3 n`` rows in the joint rates
and the object twist) give the instantaneous mobility ``m + 6 - rank``: the count is only the
generic value, the rank is what the pose has.

A finger of ``s_k`` joints whose 3 x s_k Jacobian ``J_k`` has rank ``r_k`` < 3 leaves
``3 - r_k`` directions ``u`` with ``J_k^T u = 0``: the object may not move its contact along
them, and a contact force along them reaches no joint (a constraint wrench that no motor
controls: the structure carries it). A finger with ``s_k > r_k`` is redundant: ``s_k - r_k``
self-motions that move no fingertip (balanced by its motors, its springs or a coupling).

Position couplings (``theta = E u + c``) take coordinates away: the joint rates are ``E u'``,
the count is ``6 - 3 n + u`` and the system ``3 n x (u + 6)``. A grasp whose object keeps no
DoF is a structure: with the contacts held it stands at the configuration built for it, and
its statics are indeterminate (the couplings' reactions among the unknowns).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RANK_TOLERANCE = 1e-9  # singular values below this x the largest count as zero


@dataclass(frozen=True)
class FingerMobility:
    """What one finger does to the object at a pose.

    Attributes:
        joints: s_k.
        rank: rank of its 3 x s_k fingertip Jacobian J_k.
        constrained: ``(3 - rank, 3)`` unit directions u (palm frame) with J_k^T u = 0: the
            object's contact may not move along them and a force along them reaches no joint.
        self_motions: ``s_k - rank``, joint motions that move no fingertip.
    """

    joints: int
    rank: int
    constrained: np.ndarray
    self_motions: int


@dataclass(frozen=True)
class Mobility:
    """The mobility of one grasp (point contacts).

    Attributes:
        grubler: the generic count ``6 - 3 n + u`` (``u = sum s_k`` without couplings).
        constraint_rank: rank of the ``3 n x (u + 6)`` velocity constraint system at the pose.
        mobility: ``u + 6 - constraint_rank``, the DoF of the closed chain at the pose.
        object_dof: how many independent twists the object has in the grasp (0 to 6).
        self_motions: ``mobility - object_dof``: joint motions that leave the object still.
        fingers: per finger, :class:`FingerMobility`.
        coordinates: u, the independent joint coordinates.
    """

    grubler: int
    constraint_rank: int
    mobility: int
    object_dof: int
    self_motions: int
    fingers: tuple[FingerMobility, ...]
    coordinates: int = 0

    @property
    def is_structure(self) -> bool:
        """The object keeps no DoF with the contacts held: the grasp is a structure."""
        return self.object_dof == 0


def _rank(matrix: np.ndarray) -> int:
    values = np.linalg.svd(matrix, compute_uv=False)
    return int(np.sum(values > RANK_TOLERANCE * max(values.max(initial=0.0), 1e-300)))


def grasp_mobility(
    jacobians: np.ndarray,
    joint_counts: tuple[int, ...],
    contact_points: np.ndarray,
    position: np.ndarray,
    coordinates: np.ndarray | None = None,
) -> Mobility:
    """The mobility of one grasp from its fingertip Jacobians.

    Args:
        jacobians: ``(n, 3 or 6, s)`` fingertip Jacobians at the pose, palm axes; finger k
            uses its first ``joint_counts[k]`` columns.
        joint_counts: ``(n,)`` joints of each finger s_k.
        contact_points: ``(n, 3)`` the contacts c_k, palm frame.
        position: ``(3,)`` the object's centre p, palm frame (the twist's reference point).
        coordinates: ``(m, u)`` E of the hand's position couplings; None: every joint free.
    """
    n, m = len(joint_counts), int(sum(joint_counts))
    system = np.zeros((3 * n, m + 6))
    fingers = []
    start = 0
    for k, s in enumerate(joint_counts):
        jk = np.asarray(jacobians[k, :3, :s], dtype=float)
        system[3 * k : 3 * k + 3, start : start + s] = jk
        lever = np.asarray(contact_points[k], dtype=float) - np.asarray(position, dtype=float)
        cross = np.array(
            [[0, -lever[2], lever[1]], [lever[2], 0, -lever[0]], [-lever[1], lever[0], 0]]
        )
        system[3 * k : 3 * k + 3, m : m + 3] = -np.eye(3)
        system[3 * k : 3 * k + 3, m + 3 :] = cross  # -(omega x r) = r x omega
        start += s
        u, values, _ = np.linalg.svd(jk)
        rank = int(np.sum(values > RANK_TOLERANCE * max(values.max(initial=0.0), 1e-300)))
        fingers.append(FingerMobility(s, rank, u[:, rank:].T.copy(), s - rank))
    if coordinates is not None:  # joint rates E u': the coupled columns add up
        e = np.asarray(coordinates, dtype=float)
        system = np.concatenate([system[:, :m] @ e, system[:, m:]], axis=1)
        m = e.shape[1]
    rank = _rank(system)
    _, values, vt = np.linalg.svd(system)
    null = vt[rank:].T  # (u + 6, d) coordinate rates and object twists meeting every constraint
    object_dof = _rank(null[m:]) if null.size else 0
    mobility = m + 6 - rank
    return Mobility(
        grubler=6 - 3 * n + m,
        constraint_rank=rank,
        mobility=mobility,
        object_dof=object_dof,
        self_motions=mobility - object_dof,
        fingers=tuple(fingers),
        coordinates=m,
    )
