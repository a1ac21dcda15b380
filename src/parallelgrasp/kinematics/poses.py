"""Object poses: batches of positions and rotations, and the contact points they put in the palm.

``R = Rz(yaw) Ry(pitch) Rx(roll)``; every function takes a leading batch axis N.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInput
from ..model import HandModel


def as_batch(array: object, name: str, tail: tuple[int, ...]) -> np.ndarray:
    """Convert to a finite float array of shape ``(N, *tail)`` (a single item gets N = 1).

    Args:
        array: ``(N, *tail)`` or ``tail``, in whatever frame the caller's argument is.
        name: the argument's name, for the error message.
        tail: the shape of one item, e.g. ``(6,)`` for a pose.

    Raises:
        InvalidInput: another shape, or a value that is not finite.
    """
    values = np.asarray(array, dtype=float)
    if values.shape == tail:
        values = values[None]
    if values.ndim != len(tail) + 1 or values.shape[1:] != tail:
        shape = ", ".join(["N", *map(str, tail)])
        raise InvalidInput(name, f"expected shape ({shape}), got {values.shape}")
    if not np.all(np.isfinite(values)):
        raise InvalidInput(name, "contains NaN or infinite values")
    return values


def rotation_matrices(yaw: np.ndarray, pitch: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)``, batched.

    Args:
        yaw: ``(N,)`` angle about z [rad].
        pitch: ``(N,)`` angle about y [rad].
        roll: ``(N,)`` angle about x [rad].

    Returns:
        ``(N, 3, 3)`` rotation matrices, palm frame from object frame.
    """
    yaw, pitch, roll = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (yaw, pitch, roll))
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    rotation = np.empty(np.broadcast(yaw, pitch, roll).shape + (3, 3))
    rotation[..., 0, 0] = cy * cp
    rotation[..., 0, 1] = cy * sp * sr - sy * cr
    rotation[..., 0, 2] = cy * sp * cr + sy * sr
    rotation[..., 1, 0] = sy * cp
    rotation[..., 1, 1] = sy * sp * sr + cy * cr
    rotation[..., 1, 2] = sy * sp * cr - cy * sr
    rotation[..., 2, 0] = -sp
    rotation[..., 2, 1] = cp * sr
    rotation[..., 2, 2] = cp * cr
    return rotation


def poses_to_transforms(poses: object) -> tuple[np.ndarray, np.ndarray]:
    """Poses to p ``(N, 3)`` and R ``(N, 3, 3)``: p in the palm frame, R palm from object.

    Args:
        poses: ``(N, 6)`` ``[px, py, pz, yaw, pitch, roll]``, angles [rad].
    """
    poses = as_batch(poses, "pose", (6,))
    return poses[:, :3].copy(), rotation_matrices(poses[:, 3], poses[:, 4], poses[:, 5])


def check_rotations(rotations: object, tolerance: float = 1e-9) -> np.ndarray:
    """Validate rotation matrices ``(N, 3, 3)``: orthonormal with determinant +1.

    Args:
        rotations: ``(N, 3, 3)`` or ``(3, 3)``, object orientations (palm from object).
        tolerance: largest ``|R^T R - I|`` accepted.
    """
    rotations = as_batch(rotations, "rotation", (3, 3))
    error = np.abs(np.einsum("nji,njk->nik", rotations, rotations) - np.eye(3)).max(axis=(1, 2))
    bad = np.flatnonzero((error > tolerance) | (np.linalg.det(rotations) < 0))
    if bad.size:
        raise InvalidInput(
            "rotation",
            f"matrix {bad[0]} is not a proper rotation (|R^T R - I| = {error[bad[0]]:.2e})",
        )
    return rotations


def contact_points(hand: HandModel, positions: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Eq. (9): ``c_k = p + R c~_k``, ``(N, n, 3)`` in the palm frame.

    Args:
        hand: the hand (``c~_k``: its contact points in the object frame).
        positions: ``(N, 3)`` object positions p, palm frame.
        rotations: ``(N, 3, 3)`` object orientations R, palm from object.
    """
    return positions[:, None, :] + np.einsum("nij,kj->nki", rotations, hand.contact_points)


def euler_angles(rotations: object) -> np.ndarray:
    """``(N, 3)`` yaw, pitch, roll of ``(N, 3, 3)`` rotations (palm from object) [rad].

    ``R = Rz(yaw) Ry(pitch) Rx(roll)``, the axes of the palm frame.

    The inverse of :func:`rotation_matrices` for pitch in [-pi/2, pi/2] (at pitch = +-pi/2
    only yaw - roll, or yaw + roll, is defined; roll is then 0).
    """
    rotations = check_rotations(rotations)
    pitch = np.arctan2(-rotations[:, 2, 0], np.hypot(rotations[:, 0, 0], rotations[:, 1, 0]))
    locked = np.hypot(rotations[:, 0, 0], rotations[:, 1, 0]) < 1e-12
    yaw = np.where(
        locked,
        np.arctan2(-rotations[:, 0, 1], rotations[:, 1, 1]),
        np.arctan2(rotations[:, 1, 0], rotations[:, 0, 0]),
    )
    roll = np.where(locked, 0.0, np.arctan2(rotations[:, 2, 1], rotations[:, 2, 2]))
    return np.stack([yaw, pitch, roll], axis=1)


def transforms_to_poses(positions: object, rotations: object) -> np.ndarray:
    """Poses ``(N, 6)`` ``[px, py, pz, yaw, pitch, roll]`` from p ``(N, 3)`` and R ``(N, 3, 3)``.

    Args:
        positions: ``(N, 3)`` object positions p, palm frame.
        rotations: ``(N, 3, 3)`` object orientations R, palm from object.
    """
    positions = as_batch(positions, "position", (3,))
    return np.concatenate([positions, euler_angles(rotations)], axis=1)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` of broadcast ``(..., 3)`` arrays, as numpy's ``cross`` computes it.

    The same products and differences, without numpy's axis bookkeeping, which costs more than
    the arithmetic on the small arrays of one grasp.
    """
    a, b = np.asarray(a), np.asarray(b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)
