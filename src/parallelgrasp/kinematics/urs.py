"""The closed form of the paper's U-R-S fingers (eqs. 9-11): geometry, fingertips, IK."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..model import HandModel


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
    """Eqs. (10)-(11): fingertips c_k and distal joint centres b_k, each ``(N, n, 3)``.

    Args:
        geometry: the hand's U-R-S dimensions.
        joint_angles: ``(N, m)`` finger-major joint angles [rad].

    Returns:
        c_k and b_k, ``(N, n, 3)`` each, palm frame.
    """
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


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Wrap to (-pi, pi]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def closed_form_ik(hand: HandModel, contacts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (10)-(11) solved for the joint angles that put each fingertip on its contact.

    Args:
        hand: a hand with U-R-S fingers (:func:`urs_geometry` raises otherwise).
        contacts: ``(N, n, 3)`` contact points c_k, palm frame.

    Returns:
        ``(N, m)`` joint angles in the assembly mode [rad] and ``(N, n)`` whether each contact
        is within the finger's reach (angles are meaningless where it is not).
    """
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
