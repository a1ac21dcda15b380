"""The screw Jacobian J^T of eq. (3): one wrench column per finger joint.

Column ``$_kj = (f_kj, c_k x f_kj)`` is the wrench finger k applies to the object for a unit
torque at its joint j, moments about the palm origin. ``f_kj`` is the j-th column of
``J_k^-T`` with ``J_k`` the 3x3 fingertip linear-velocity Jacobian in palm axes, so that
``J_k^T f_kj = e_j`` (reciprocity with every other joint's twist, eq. 12).
"""

from __future__ import annotations

import numba
import numpy as np

from .errors import InvalidInput
from .kinematics import (
    as_batch,
    cross,
    fingertip_jacobians,
    resolve_method,
    urs_fingertips,
    urs_geometry,
)
from .model import HandModel

SINGULAR_CONDITION = 1e10  # cond(J_k) above this: the finger is singular (theta_3 = 0, w = 0)
# An inverse X of J with |J X - I|_F <= delta is within delta |J^-1|_2 of J^-1
# (X - J^-1 = J^-1 (J X - I)), and cond_2(J) <= |J|_F |X|_F / (1 - delta). The residual is
# computed, so delta is _RESIDUAL plus its rounding, about 3e-16 |J|_F |X|_F: X is within
# (_RESIDUAL + 3e-16 |J|_F |X|_F) |J^-1|_2 of J^-1, and the 1e-4 margin below covers the
# rounding in the condition bound.
_RESIDUAL = 1e-12
_SURELY_REGULAR = SINGULAR_CONDITION * (1.0 - 1e-4)


@numba.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def _adjugate_inverses(jacobians, residual, limit, inverses, settled):  # noqa: D103
    # (M, 3, 3) -> inverses adj(J) / det(J) and settled (M,): |J X - I|_F <= residual and
    # |J|_F |X|_F <= limit (both False where not finite)
    for m in numba.prange(len(jacobians)):
        a, inverse = jacobians[m], inverses[m]
        for row in range(3):
            for col in range(3):  # the cofactor of a[col, row], cyclic indices carry its sign
                r0, r1, c0, c1 = (col + 1) % 3, (col + 2) % 3, (row + 1) % 3, (row + 2) % 3
                inverse[row, col] = a[r0, c0] * a[r1, c1] - a[r0, c1] * a[r1, c0]
        det = a[0, 0] * inverse[0, 0] + a[0, 1] * inverse[1, 0] + a[0, 2] * inverse[2, 0]
        norm, inverse_norm = 0.0, 0.0
        for row in range(3):
            for col in range(3):
                inverse[row, col] /= det
                norm += a[row, col] * a[row, col]
                inverse_norm += inverse[row, col] * inverse[row, col]
        error = 0.0
        for row in range(3):
            for col in range(3):
                product = -1.0 if row == col else 0.0
                for k in range(3):
                    product += a[row, k] * inverse[k, col]
                error += product * product
        settled[m] = np.sqrt(error) <= residual and np.sqrt(norm * inverse_norm) <= limit


def finger_forces(jacobians: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``J_k^-1`` of square fingertip ``jacobians (N, n, 3, 3)`` (palm axes), NaN if singular.

    Row j of ``J_k^-1`` is column j of ``J_k^-T``: the force ``f_kj`` of a unit torque at
    joint j. A finger is singular where cond_2(J_k) > :data:`SINGULAR_CONDITION`. Compiled:
    the inverse is the adjugate over the determinant, kept where its residual proves it
    accurate and the finger regular (see ``_RESIDUAL``), which settles nearly every finger;
    the others (near-singular ones) take numpy's SVD condition number and LU inverse. A
    Jacobian that is not finite is singular.

    Returns:
        Forces ``(N, n, 3, 3)``, palm axes (row j: joint j), and singular ``(N, n)``.
    """
    flat = np.ascontiguousarray(jacobians, dtype=float).reshape(-1, 3, 3)
    inverses = np.empty_like(flat)
    settled = np.ones(len(flat), dtype=bool)
    if len(flat):
        _adjugate_inverses(flat, _RESIDUAL, _SURELY_REGULAR, inverses, settled)
    finite = np.isfinite(flat).all(axis=(1, 2))
    singular = ~finite
    rest = np.flatnonzero(~settled & finite)
    if rest.size:
        singular[rest] = np.linalg.cond(flat[rest]) > SINGULAR_CONDITION
        safe = np.where(singular[rest, None, None], np.eye(3), flat[rest])
        inverses[rest] = np.linalg.inv(safe)
    inverses[singular] = np.nan
    return inverses.reshape(jacobians.shape), singular.reshape(jacobians.shape[:-2])


def _assemble(forces: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Stack forces ``(N, n, s, 3)`` applied at ``(N, n, 3)`` into J^T ``(N, 6, n*s)``."""
    moments = cross(points[:, :, None, :], forces)
    batch = len(forces)
    screws = np.concatenate([forces, moments], axis=-1)  # (N, n, s, 6)
    return screws.reshape(batch, -1, 6).transpose(0, 2, 1)


def screws_from_jacobians(
    jacobians: np.ndarray, points: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """J^T from fingertip Jacobians and contact points.

    Args:
        jacobians: ``(N, n, 3, 3)`` fingertip linear Jacobians, palm axes.
        points: ``(N, n, 3)`` contact points, palm frame.

    Returns:
        J^T ``(N, 6, m)`` (NaN columns for a singular finger) and a singular mask ``(N,)``.
    """
    if jacobians.shape[-1] != 3:
        raise InvalidInput(
            "jacobians",
            f"a square fingertip Jacobian needs 3 joints per finger, got {jacobians.shape[-1]}",
        )
    forces, singular = finger_forces(jacobians)
    return _assemble(forces, points), singular.any(axis=1)


def finger_screws(
    hand: HandModel, jacobians: np.ndarray, points: np.ndarray
) -> tuple[np.ndarray | None, np.ndarray]:
    """J^T of the fingers that have one (three joints), NaN columns for the others.

    Args:
        hand: the hand.
        jacobians: ``(N, n, 3 or 6, s)`` fingertip Jacobians, palm axes (a finger of fewer
            joints in its first columns).
        points: ``(N, n, 3)`` contact points, palm frame.

    Returns:
        J^T ``(N, 6, m)`` (None when no finger has three joints) with NaN in the columns of
        fingers of two or four joints and of singular fingers; and ``(N,)`` whether a
        three-joint finger is singular.
    """
    counts = hand.finger_joint_counts
    three = [k for k, s in enumerate(counts) if s == 3]
    batch = len(jacobians)
    if not three:
        return None, np.zeros(batch, dtype=bool)
    square, singular = screws_from_jacobians(jacobians[:, three, :3, :3], points[:, three])
    screws = np.full((batch, 6, hand.joint_count), np.nan)
    columns = np.concatenate([hand.finger_columns[k] for k in three])
    screws[:, :, columns] = square
    return screws, singular


def finger_jacobians(
    hand: HandModel, joint_angles: object, method: str = "pinocchio"
) -> tuple[np.ndarray, np.ndarray]:
    """Fingertip Jacobians, linear and angular, from Pinocchio or in closed form.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` joint angles [rad].
        method: ``"pinocchio"`` (frame Jacobians, LOCAL_WORLD_ALIGNED) or ``"closed_form"``
            (the U-R-S finger of eqs. 10-11: joint 1 turns about +z through a_k, joints 2
            and 3 about z_k through a_k and b_k).

    Returns:
        ``(N, n, 6, s)`` rows: fingertip linear velocity then the distal link's angular
        velocity, palm axes, a column per joint of the finger; fingertips ``(N, n, 3)``.
    """
    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    if method == "pinocchio":
        return fingertip_jacobians(hand, joint_angles, angular=True)
    if method != "closed_form":
        raise InvalidInput("method", f"expected 'pinocchio' or 'closed_form', got {method!r}")
    geometry = urs_geometry(hand)
    tip, knuckle = urs_fingertips(geometry, joint_angles)
    t1 = joint_angles.reshape(len(joint_angles), -1, 3)[..., 0]
    up = np.broadcast_to([0.0, 0.0, 1.0], tip.shape)
    axis = np.stack([np.sin(t1), -np.cos(t1), np.zeros_like(t1)], axis=-1)
    linear = np.stack(
        [
            cross(up, tip - geometry.bases),
            cross(axis, tip - geometry.bases),
            cross(axis, tip - knuckle),
        ],
        axis=-1,
    )
    angular = np.stack([up, axis, axis], axis=-1)
    return np.concatenate([linear, angular], axis=2), tip


def screw_jacobian(
    hand: HandModel, joint_angles: object, method: str = "pinocchio"
) -> tuple[np.ndarray, np.ndarray]:
    """The screw Jacobian J^T of eq. (3), finger-major columns.

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` joint angles of grasps (IK solutions) [rad].
        method: ``"pinocchio"`` (frame Jacobians, any hand with three joints a finger),
            ``"closed_form"`` (eq. 12, the paper's U-R-S fingers) or ``"auto"`` (the closed
            form where the hand has one).

    Returns:
        J^T ``(N, 6, m)``, rows force then moment, palm frame, moments about the palm origin,
        NaN in the columns of a singular finger; and a singular mask ``(N,)``.
    """
    method = resolve_method(hand, method)
    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    if method == "closed_form":
        return closed_form_screws(hand, joint_angles)
    jacobians, tips = fingertip_jacobians(hand, joint_angles)
    return screws_from_jacobians(jacobians, tips)


def closed_form_screws(hand: HandModel, joint_angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (12) with the axes and signs of eqs. (10)-(11).

    ``$_k1 = -1/w_k (z_k, c_k x z_k)``,
    ``$_k2 = 1/(l d sin theta_3) (c_k - b_k, c_k x (c_k - b_k))``,
    ``$_k3 = -1/(l d sin theta_3) (c_k - a_k, c_k x (c_k - a_k))``,
    ``z_k = (sin theta_1, -cos theta_1, 0)``.

    Args:
        hand: a hand with the U-R-S closed form.
        joint_angles: ``(N, m)`` finger-major joint angles [rad].

    Returns:
        J^T ``(N, 6, m)``, palm frame, moments about the palm origin, and singular ``(N,)``.
    """
    geometry = urs_geometry(hand)
    theta = joint_angles.reshape(len(joint_angles), -1, 3)
    tip, knuckle = urs_fingertips(geometry, joint_angles)
    t1, t2, t3 = theta[..., 0], theta[..., 1], theta[..., 2]
    l, d = geometry.proximal, geometry.distal
    w = l * np.cos(t2) + d * np.cos(t2 + t3)
    scale = l * d * np.sin(t3)
    lever = np.abs(w) / (l + d)
    singular = (np.abs(np.sin(t3)) < 1e-9) | (lever < 1e-9)  # (N, n)
    with np.errstate(divide="ignore", invalid="ignore"):
        axis = np.stack([np.sin(t1), -np.cos(t1), np.zeros_like(t1)], axis=-1)
        f1 = -axis / w[..., None]
        f2 = (tip - knuckle) / scale[..., None]
        f3 = -(tip - geometry.bases) / scale[..., None]
    forces = np.stack([f1, f2, f3], axis=2)  # (N, n, 3, 3): joint j along axis 2
    forces = np.where(singular[..., None, None], np.nan, forces)
    return _assemble(forces, tip), singular.any(axis=1)


def coordinate_screws(hand: HandModel, screws: np.ndarray) -> np.ndarray:
    """``(N, 6, u)`` J^T E: a column per independent coordinate of a hand with couplings.

    Column i is the wrench the fingers apply for unit torques ``E[:, i]`` at the joints of
    coordinate i (a unit torque on the coordinate, shared as the coupling's multipliers); for a
    hand without couplings E = I and these are the joints' screws.

    Args:
        hand: the hand.
        screws: ``(N, 6, m)`` J^T, moments about the palm origin.
    """
    screws = np.asarray(screws, dtype=float)
    matrix = hand.coordinates.matrix
    columns = np.zeros(screws.shape[:2] + (matrix.shape[1],))
    for i in range(matrix.shape[1]):  # only the coordinate's own joints: a NaN screw elsewhere
        joints = np.flatnonzero(matrix[:, i])  # (a planar finger's) stays out of this column
        columns[..., i] = screws[..., joints] @ matrix[joints, i]
    return columns
