"""Inverse and forward kinematics of the closed hand-object chain, batched over N.

Two paths produce the same arrays: the closed form of the paper's U-R-S finger (eqs. 9-11)
and a numeric one through Pinocchio for any hand whose fingers have three joints.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput, ModelError
from ..model import HandModel

# Finger status codes of an IK solution.
REACHED = 0
OUT_OF_REACH = 1
JOINT_LIMIT = 2
BELOW_PALM = 3
NO_CONVERGENCE = 4
STATUS_TEXT = {
    REACHED: "reached",
    OUT_OF_REACH: "out of reach (the contact is farther than the finger can stretch)",
    JOINT_LIMIT: "needs a joint angle outside its limits",
    BELOW_PALM: "fingertip below the palm plane",
    NO_CONVERGENCE: "no solution in the assembly mode within the joint limits",
}
LIMIT_SLACK = 1e-12  # [rad] rounding slack on joint limits and the palm plane


def as_batch(array: object, name: str, tail: tuple[int, ...]) -> np.ndarray:
    """Convert to a finite float array of shape ``(N, *tail)`` (a single item gets N = 1)."""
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
    """Poses ``(N, 6)`` ``[px, py, pz, yaw, pitch, roll]`` to p ``(N, 3)`` and R ``(N, 3, 3)``."""
    poses = as_batch(poses, "pose", (6,))
    return poses[:, :3].copy(), rotation_matrices(poses[:, 3], poses[:, 4], poses[:, 5])


def check_rotations(rotations: object, tolerance: float = 1e-9) -> np.ndarray:
    """Validate rotation matrices ``(N, 3, 3)``: orthonormal with determinant +1."""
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
    """Eq. (9): ``c_k = p + R c~_k``, ``(N, n, 3)`` in the palm frame."""
    return positions[:, None, :] + np.einsum("nij,kj->nki", rotations, hand.contact_points)


# ---------------------------------------------------------------------------------------------
# Closed form for the paper's U-R-S finger


@dataclass(frozen=True)
class URSGeometry:
    """Dimensions of U-R-S fingers, as read from the model.

    Attributes:
        bases: ``(n, 3)`` base points a_k, palm frame.
        azimuths: ``(n,)`` azimuth of each base [rad], in (-pi, pi].
        proximal: ``(n,)`` proximal link lengths l_k.
        distal: ``(n,)`` distal link lengths d_k.
    """

    bases: np.ndarray
    azimuths: np.ndarray
    proximal: np.ndarray
    distal: np.ndarray


def urs_fingertips(geometry: URSGeometry, joint_angles: np.ndarray) -> tuple[np.ndarray, ...]:
    """Eqs. (10)-(11): fingertips c_k and distal joint centres b_k, each ``(N, n, 3)``."""
    theta = joint_angles.reshape(len(joint_angles), -1, 3)
    t1, t2, t3 = theta[..., 0], theta[..., 1], theta[..., 2]
    radial = np.stack([np.cos(t1), np.sin(t1), np.zeros_like(t1)], axis=-1)
    up = np.array([0.0, 0.0, 1.0])
    l, d = geometry.proximal, geometry.distal
    knuckle = (
        geometry.bases + (l * np.cos(t2))[..., None] * radial + (l * np.sin(t2))[..., None] * up
    )
    w = l * np.cos(t2) + d * np.cos(t2 + t3)
    h = l * np.sin(t2) + d * np.sin(t2 + t3)
    tip = geometry.bases + h[..., None] * up + w[..., None] * radial
    return tip, knuckle


@functools.lru_cache(maxsize=32)
def urs_geometry(hand: HandModel) -> URSGeometry:
    """Read a, l, d from the model and check that its fingers follow eqs. (10)-(11).

    Raises:
        ModelError: the fingers are not U-R-S fingers of the paper's form.
    """
    import pinocchio as pin

    model = hand.model
    if hand.joints_per_finger != 3:
        raise ModelError(hand.source, "the closed form needs fingers of three joints")
    proximal, distal = [], []
    for finger, tip_id in zip(hand.fingers, hand.tip_frame_ids, strict=True):
        proximal.append(
            np.linalg.norm(
                model.jointPlacements[model.getJointId(finger.joint_names[2])].translation
            )
        )
        distal.append(np.linalg.norm(model.frames[int(tip_id)].placement.translation))
    bases = hand.base_points.copy()
    geometry = URSGeometry(
        bases=bases,
        azimuths=np.arctan2(bases[:, 1], bases[:, 0]),
        proximal=np.array(proximal),
        distal=np.array(distal),
    )
    # The formulas must reproduce Pinocchio's fingertips: this rejects other structures.
    rng = np.random.default_rng(0)
    data = model.createData()
    angles = rng.uniform(-1.0, 2.0, size=(4, hand.joint_count))
    closed, _ = urs_fingertips(geometry, angles)
    for sample, expected in zip(angles, closed, strict=True):
        pin.framesForwardKinematics(model, data, hand.configuration(sample))
        actual = np.array([data.oMf[int(f)].translation for f in hand.tip_frame_ids])
        if np.abs(actual - expected).max() > 1e-9:
            raise ModelError(
                hand.source, "the fingers do not follow the U-R-S closed form of eqs. (10)-(11)"
            )
    return geometry


def has_closed_form(hand: HandModel) -> bool:
    """True when the hand's fingers follow eqs. (10)-(11)."""
    try:
        urs_geometry(hand)
    except ModelError:
        return False
    return True


@dataclass(frozen=True)
class IKSolution:
    """Inverse kinematics of N poses.

    Attributes:
        joint_angles: ``(N, m)`` finger-major joint angles [rad]; NaN where a finger fails.
        contact_points: ``(N, n, 3)`` contact points c_k, palm frame.
        finger_status: ``(N, n)`` status codes (``REACHED``, ``OUT_OF_REACH``, ...).
    """

    joint_angles: np.ndarray
    contact_points: np.ndarray
    finger_status: np.ndarray

    @property
    def reachable(self) -> np.ndarray:
        """``(N,)`` True where every finger reaches its contact: the kinematic workspace."""
        return np.all(self.finger_status == REACHED, axis=1)

    def failures(self, index: int, finger_names: tuple[str, ...]) -> list[str]:
        """Readable reasons why pose ``index`` is unreachable, one per failing finger."""
        return [
            f"{name} {STATUS_TEXT[int(code)]}"
            for name, code in zip(finger_names, self.finger_status[index], strict=True)
            if code != REACHED
        ]


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Wrap to (-pi, pi]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def _closed_form_ik(hand: HandModel, contacts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    geometry = urs_geometry(hand)
    v = contacts - geometry.bases  # (N, n, 3)
    cos_a, sin_a = np.cos(geometry.azimuths), np.sin(geometry.azimuths)
    along = v[..., 0] * cos_a + v[..., 1] * sin_a
    across = -v[..., 0] * sin_a + v[..., 1] * cos_a
    # Assembly mode: the finger plane stays within pi/2 of the base azimuth, so the finger
    # reaches inward with w < 0 and curls with theta_3 > 0 (ARCHITECTURE.md).
    sign = np.where(along < 0, -1.0, 1.0)
    theta1 = geometry.azimuths + np.arctan2(across * sign, np.abs(along))
    w = sign * np.hypot(along, across)
    h = v[..., 2]
    l, d = geometry.proximal, geometry.distal
    cos3 = (w * w + h * h - l * l - d * d) / (2.0 * l * d)
    in_reach = np.abs(cos3) <= 1.0 + 1e-12
    theta3 = np.arccos(np.clip(cos3, -1.0, 1.0))
    theta2 = _wrap(np.arctan2(h, w) - np.arctan2(d * np.sin(theta3), l + d * np.cos(theta3)))
    angles = np.stack([theta1, theta2, theta3], axis=-1).reshape(len(contacts), -1)
    return angles, in_reach


def joint_reach(hand: HandModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reach of each finger joint, whether it is revolute, and each finger's folded length.

    Returns:
        ``(n, s)`` the chain length from each joint's origin to the fingertip (the distance
        from a revolute joint's axis to the tip never exceeds it, so it bounds
        |d tip / d theta_j|); ``(n, s)`` revolute joints; ``(n,)`` the longest segment minus
        the others (at least 0), which the tip's distance from the first joint never falls
        below.
    """
    import pinocchio as pin

    model, data = hand.model, hand.model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    reach, periodic, inner = [], [], []
    for finger, tip in zip(hand.fingers, hand.tip_frame_ids, strict=True):
        ids = [model.getJointId(j) for j in finger.joint_names]
        points = [data.oMi[j].translation for j in ids] + [data.oMf[int(tip)].translation]
        segments = [np.linalg.norm(b - a) for a, b in zip(points, points[1:], strict=False)]
        reach.append([sum(segments[j:]) for j in range(len(ids))])
        periodic.append([model.joints[j].shortname().startswith("JointModelR") for j in ids])
        inner.append(max(0.0, 2.0 * max(segments) - sum(segments)))
    return np.array(reach), np.array(periodic), np.array(inner)


def fingertip_jacobians(hand: HandModel, joint_angles: object) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio fingertip linear Jacobians (LOCAL_WORLD_ALIGNED, rows 0:3).

    Args:
        hand: the hand.
        joint_angles: ``(N, m)`` finger joint angles [rad].

    Returns:
        ``J`` ``(N, n, 3, s)`` columns for the finger's own joints, palm axes, and fingertip
        positions ``(N, n, 3)``, palm frame.
    """
    import pinocchio as pin

    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    model, data = hand.model, hand.model.createData()
    n = hand.finger_count
    # Jacobian columns are velocity indices: they differ from q's after the object's free joint.
    columns = [[model.idx_vs[model.getJointId(j)] for j in f.joint_names] for f in hand.fingers]
    frames = [int(f) for f in hand.tip_frame_ids]
    world = pin.LOCAL_WORLD_ALIGNED
    jacobians = np.empty((len(joint_angles), n, 6, model.nv))
    tips = np.empty((len(joint_angles), n, 3))
    q = hand.configuration(np.zeros(hand.joint_count))
    for i, angles in enumerate(joint_angles):
        q[hand.q_indices] = angles
        pin.computeJointJacobians(model, data, q)
        for k in range(n):
            # Only the fingertip frames: updating each one is cheaper than every frame.
            tips[i, k] = pin.updateFramePlacement(model, data, frames[k]).translation
            jacobians[i, k] = pin.getFrameJacobian(model, data, frames[k], world)
    jacobians = np.stack([jacobians[:, k, :3][..., columns[k]] for k in range(n)], axis=1)
    return jacobians, tips


def inverse_kinematics(
    hand: HandModel,
    positions: object,
    rotations: object,
    method: str = "closed_form",
    tolerance: float = 1e-13,
    max_iterations: int = 40,
    joint_limits: bool = True,
) -> IKSolution:
    """Joint angles that put every fingertip on its contact point, in the assembly mode.

    Never raises for an unreachable pose: the pose is marked in ``finger_status``.

    Args:
        hand: the hand.
        positions: ``(N, 3)`` object positions p, palm frame.
        rotations: ``(N, 3, 3)`` object orientations R, palm from object.
        method: ``"closed_form"`` (eqs. 9-11, U-R-S fingers) or ``"numeric"`` (Pinocchio).
        tolerance: numeric path, fingertip position error to stop at.
        max_iterations: numeric path, Newton steps per attempt.
        joint_limits: reject solutions outside the model's joint limits. ``False`` keeps
            every real solution in the assembly mode: the paper's kinematic workspace, which
            discards only non-real solutions (Sec. III.A).
    """
    positions = as_batch(positions, "position", (3,))
    rotations = check_rotations(rotations)
    if len(positions) != len(rotations):
        raise InvalidInput("pose", f"{len(positions)} positions but {len(rotations)} rotations")
    contacts = contact_points(hand, positions, rotations)
    n, s = hand.finger_count, hand.joints_per_finger
    if method == "closed_form":
        angles, in_reach = _closed_form_ik(hand, contacts)
    elif method == "numeric":
        from .numeric import solve_fingers

        angles, in_reach = solve_fingers(hand, contacts, tolerance, max_iterations, joint_limits)
    else:
        raise InvalidInput("method", f"expected 'closed_form' or 'numeric', got {method!r}")
    by_finger = angles.reshape(len(angles), n, s)
    with np.errstate(invalid="ignore"):
        within = np.all(
            (by_finger >= (hand.lower - LIMIT_SLACK).reshape(n, s))
            & (by_finger <= (hand.upper + LIMIT_SLACK).reshape(n, s)),
            axis=2,
        )
    status = np.full((len(angles), n), REACHED, dtype=np.int8)
    status[contacts[..., 2] < -LIMIT_SLACK] = BELOW_PALM
    if joint_limits:
        status[~within] = JOINT_LIMIT
    status[~in_reach] = OUT_OF_REACH if method == "closed_form" else NO_CONVERGENCE
    failed = np.repeat(status != REACHED, s, axis=1)
    angles = np.where(failed, np.nan, angles)
    return IKSolution(angles, contacts, status)


# ---------------------------------------------------------------------------------------------
# Forward kinematics and loop constraints


def fingertip_positions(
    hand: HandModel, joint_angles: object, method: str = "pinocchio"
) -> np.ndarray:
    """Fingertip positions ``(N, n, 3)``, palm frame, from joint angles ``(N, m)``."""
    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    if method == "closed_form":
        return urs_fingertips(urs_geometry(hand), joint_angles)[0]
    if method != "pinocchio":
        raise InvalidInput("method", f"expected 'pinocchio' or 'closed_form', got {method!r}")
    import pinocchio as pin

    model, data = hand.model, hand.model.createData()
    tips = np.empty((len(joint_angles), hand.finger_count, 3))
    for i, angles in enumerate(joint_angles):
        pin.framesForwardKinematics(model, data, hand.configuration(angles))
        for k, frame in enumerate(hand.tip_frame_ids):
            tips[i, k] = data.oMf[int(frame)].translation
    return tips


def forward_kinematics(
    hand: HandModel, joint_angles: object, method: str = "pinocchio"
) -> tuple[np.ndarray, np.ndarray]:
    """FK of eq. (2): the object pose that puts the contact points on the fingertips.

    The pose is the least-squares rigid fit (Kabsch) of the object's contact points onto the
    fingertips; it is exact wherever the loop constraints H(theta) = 0 hold.

    Returns:
        p ``(N, 3)`` and R ``(N, 3, 3)``, palm frame.
    """
    tips = fingertip_positions(hand, joint_angles, method)
    local = hand.contact_points
    local_centre = local.mean(axis=0)
    tip_centre = tips.mean(axis=1)
    cross = np.einsum("ki,nkj->nij", local - local_centre, tips - tip_centre[:, None, :])
    u, _, vt = np.linalg.svd(cross)
    flip = np.sign(np.linalg.det(np.einsum("nij,njk->nik", u, vt)))
    correction = np.ones((len(tips), 3))
    correction[:, 2] = flip
    rotations = np.einsum("nji,nj,nkj->nik", vt, correction, u)
    positions = tip_centre - rotations @ local_centre
    return positions, rotations


def loop_residual(hand: HandModel, joint_angles: object, method: str = "pinocchio") -> np.ndarray:
    """H(theta): ``|c_i - c_j|^2 - |c~_i - c~_j|^2`` for every finger pair, ``(N, n(n-1)/2)``.

    For the paper's hand the constraint reads ``|c_i - c_j|^2 = 3 R_o^2``.
    """
    tips = fingertip_positions(hand, joint_angles, method)
    i, j = np.triu_indices(hand.finger_count, k=1)
    local = hand.contact_points
    target = np.sum((local[i] - local[j]) ** 2, axis=-1)
    return np.sum((tips[:, i] - tips[:, j]) ** 2, axis=-1) - target


def contact_constraint_residual(
    hand: HandModel, joint_angles: object, positions: object, rotations: object
) -> np.ndarray:
    """Residual of the closed-loop contact constraints through Pinocchio's constraint models.

    One ``RigidConstraintModel`` (CONTACT_3D) per finger ties the fingertip frame to the
    object's contact frame, the object being the model's free body at pose (p, R).

    Returns:
        ``(N, n, 3)`` contact-point gap, expressed in the fingertip frame.
    """
    import pinocchio as pin

    joint_angles = as_batch(joint_angles, "joint_angles", (hand.joint_count,))
    positions = as_batch(positions, "position", (3,))
    rotations = check_rotations(rotations)
    model = hand.model
    data = model.createData()
    constraints = []
    for finger in hand.fingers:
        tip = model.frames[model.getFrameId(finger.tip_frame)]
        contact = model.frames[model.getFrameId(finger.contact_frame)]
        constraint = pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D,
            model,
            tip.parentJoint,
            tip.placement,
            contact.parentJoint,
            contact.placement,
            pin.LOCAL,
        )
        constraints.append((constraint, constraint.createData()))
    gaps = np.empty((len(joint_angles), hand.finger_count, 3))
    for i, (angles, p, rotation) in enumerate(zip(joint_angles, positions, rotations, strict=True)):
        quaternion = pin.Quaternion(rotation).coeffs()  # x, y, z, w
        q = hand.configuration(angles, np.concatenate([p, quaternion]))
        pin.forwardKinematics(model, data, q)
        for k, (constraint, cdata) in enumerate(constraints):
            constraint.calc(model, data, cdata)
            gaps[i, k] = -cdata.c1Mc2.translation
    return gaps
