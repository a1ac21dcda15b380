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


def object_rotations(hand: HandModel, positions: object, contacts: object) -> np.ndarray:
    """``(N, 3, 3)`` the rotations R that put the hand's contacts where they are, palm frame.

    ``c_k - p = R c~_k`` (eq. 9) for every contact: R maps the object-frame basis
    ``(c~_i, c~_j, c~_i x c~_j)`` of the two contacts spanning the largest area with the centre
    onto the same vectors at the pose, so it is exact for contacts that moved with the object
    (the IK's contact points, :func:`contact_points`).

    Args:
        hand: the hand (its ``contact_points``, object frame).
        positions: ``(N, 3)`` object centres p, palm frame.
        contacts: ``(N, n, 3)`` contact points c_k, palm frame.

    Raises:
        InvalidInput: every contact on one line through the centre (no rotation is fixed).
    """
    local = hand.contact_points
    i, j = _spanning_pair(local)
    if i < 0:
        raise InvalidInput(
            "contact_points", "every contact lies on one line through the object's centre"
        )
    arms = np.asarray(contacts, dtype=float) - np.asarray(positions, dtype=float)[:, None, :]
    at_pose = np.stack([arms[:, i], arms[:, j], cross(arms[:, i], arms[:, j])], axis=2)
    basis = np.stack([local[i], local[j], cross(local[i], local[j])], axis=1)
    return at_pose @ np.linalg.inv(basis)


def _spanning_pair(points: np.ndarray) -> tuple[int, int]:
    """The two rows of ``(n, 3)`` whose cross product is longest; ``(-1, -1)`` when all ~0."""
    areas = np.linalg.norm(cross(points[:, None, :], points[None, :, :]), axis=2)
    i, j = np.unravel_index(np.argmax(areas), areas.shape)
    scale = np.linalg.norm(points, axis=1).max() ** 2
    return (int(i), int(j)) if areas[i, j] > 1e-9 * scale else (-1, -1)


def surface_normals(hand: HandModel, positions: object, contacts: object) -> np.ndarray:
    """``(N, n, 3)`` unit inward surface normal at each contact, palm frame: ``R n~_k``.

    ``n~_k`` the hand's normals in the object frame (:attr:`HandModel.surface_normals`), R
    from the contacts (:func:`object_rotations`). A hand whose normals all point to the centre
    and that has no pads (:attr:`HandModel.radial_normals`) gets the centre's formula,
    ``(p - c_k) / |p - c_k|``: the same normals, to the last bit of the paper's.

    Args:
        hand: the hand.
        positions: ``(N, 3)`` object centres p, palm frame.
        contacts: ``(N, n, 3)`` contact points c_k (the hand's ``contact_points`` at the
            pose: the pad centres where the fingers have pads), palm frame.
    """
    positions = np.asarray(positions, dtype=float)
    contacts = np.asarray(contacts, dtype=float)
    if hand.radial_normals:
        inward = positions[:, None, :] - contacts
        return inward / np.linalg.norm(inward, axis=2, keepdims=True)
    return rotated_normals(hand, positions, contacts)


def surface_contacts(
    hand: HandModel, positions: object, contacts: object
) -> tuple[np.ndarray, np.ndarray]:
    """``(N, n, 3)`` contact points on the surface and ``(N, n, 3)`` inward normals, palm frame.

    The points are the hand's contact points (the pad centres ``o_k``) moved one pad radius
    along the inward normal, ``c_k = o_k + r_k n_k``: where the pad touches (the contact points
    themselves without pads).

    Args:
        hand: the hand.
        positions: ``(N, 3)`` object centres p, palm frame.
        contacts: ``(N, n, 3)`` the hand's contact points at the poses (the pad centres o_k),
            palm frame.
    """
    normals = surface_normals(hand, positions, contacts)
    points = np.asarray(contacts, dtype=float) + hand.pads[:, None] * normals
    return points, normals


def rotated_normals(hand: HandModel, positions: object, contacts: object) -> np.ndarray:
    """``(N, n, 3)`` ``R n~_k`` at every pose, whatever the normals (the general formula).

    Args:
        hand: the hand (its normals ``n~_k`` in the object frame).
        positions: ``(N, 3)`` object centres p, palm frame.
        contacts: ``(N, n, 3)`` the hand's contact points at the poses, palm frame (R is
            recovered from them, :func:`object_rotations`).
    """
    rotations = object_rotations(hand, positions, contacts)
    normals = np.einsum("nij,kj->nki", rotations, hand.surface_normals)
    return normals / np.linalg.norm(normals, axis=2, keepdims=True)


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
    the arithmetic on the small arrays of one grasp. In any frame (the result in the same).
    """
    a, b = np.asarray(a), np.asarray(b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)
