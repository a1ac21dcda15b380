"""Contact models: what a fingertip can transmit to the object, and the cone that bounds it.

A contact wrench has its components in the contact frame ``(n, t1, t2)``, ``n`` the unit
inward normal ``n_k = (p - c_k) / |p - c_k|``:

- ``point`` (the paper's hard finger): a force ``(f_n, f_t1, f_t2)``, Coulomb's cone
  ``|f_t| <= mu f_n``, ``f_n > 0`` (eq. 8);
- ``soft`` (a soft finger): also a moment ``m_n`` about the normal, bounded by a torsional
  friction coefficient ``gamma`` (a length). We use the elliptic cone
  ``sqrt(|f_t|^2 + (mu m_n / gamma)^2) <= mu f_n``: a patch whose friction is spent sliding
  cannot also resist twisting (the limit surface of a soft contact is close to this
  ellipsoid), it is one second-order cone per contact, it grows with gamma, and gamma = 0
  leaves ``m_n = 0``: the point contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput

CONTACT_MODELS = ("point", "soft")


@dataclass(frozen=True)
class ContactModel:
    """The contact model of every fingertip.

    Attributes:
        name: ``"point"`` or ``"soft"``.
        friction: Coulomb coefficient mu.
        torsional_friction: gamma [length], the moment about the normal a soft finger resists
            per unit normal force (0 for a point contact).
    """

    name: str = "point"
    friction: float = 0.7
    torsional_friction: float = 0.0

    def __post_init__(self) -> None:
        if self.name not in CONTACT_MODELS:
            raise InvalidInput(
                "contact", f"expected one of {', '.join(CONTACT_MODELS)}, got {self.name!r}"
            )
        if not (math.isfinite(self.friction) and self.friction > 0):
            raise InvalidInput("friction", f"need a positive number, got {self.friction}")
        gamma = float(self.torsional_friction)
        if not (math.isfinite(gamma) and gamma >= 0):
            raise InvalidInput("torsional friction", f"need a number >= 0, got {gamma}")
        if self.name == "point" and gamma != 0:
            raise InvalidInput("torsional friction", "a point contact transmits no moment")

    @property
    def components(self) -> int:
        """Wrench components a contact reports: 3 (point) or 4 (soft)."""
        return 4 if self.name == "soft" else 3

    @property
    def transmits_moment(self) -> bool:
        """True when the contact can carry a moment about its normal (soft, gamma > 0)."""
        return self.name == "soft" and self.torsional_friction > 0

    @property
    def solved_components(self) -> int:
        """Unknowns per contact in the grasp problem (a soft finger with gamma = 0 has 3)."""
        return 4 if self.transmits_moment else 3

    def cone_scales(self) -> np.ndarray:
        """``(q,)`` w = scales * lambda puts a contact wrench in the standard cone w0 >= |w_1:|."""
        scales = [self.friction, 1.0, 1.0]
        if self.transmits_moment:
            scales.append(self.friction / self.torsional_friction)
        return np.array(scales)

    def describe(self) -> str:
        """``"point contact"`` or ``"soft contact, gamma = 0.05 (elliptic cone)"``."""
        if self.name == "point":
            return "point contact"
        return f"soft contact, gamma = {self.torsional_friction:g} (elliptic cone)"


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents ``(..., 3)`` completing each unit normal to an orthonormal frame."""
    helper = np.where(np.abs(normals[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    first = np.cross(normals, helper)
    first /= np.linalg.norm(first, axis=-1, keepdims=True)
    return first, np.cross(normals, first)


def contact_frames(positions: np.ndarray, contact_points: np.ndarray) -> np.ndarray:
    """``(N, n, 3, 3)`` rows ``(n_k, t1_k, t2_k)`` of each contact frame, palm axes.

    Args:
        positions: ``(N, 3)`` object centres p, palm frame.
        contact_points: ``(N, n, 3)`` contact points c_k, palm frame.
    """
    inward = positions[:, None, :] - contact_points
    normals = inward / np.linalg.norm(inward, axis=2, keepdims=True)
    first, second = tangent_frames(normals)
    return np.stack([normals, first, second], axis=2)


def cone_terms(wrenches: np.ndarray, model: ContactModel) -> tuple[np.ndarray, np.ndarray]:
    """Normal force and the cone's tangential term of contact wrenches.

    Args:
        wrenches: ``(..., q)`` contact-frame components ``(f_n, f_t1, f_t2[, m_n])``.
        model: the contact model.

    Returns:
        ``f_n`` and ``|(f_t1, f_t2, mu m_n / gamma)|`` (the moment term only for a soft
        finger), each ``(...)``.
    """
    tangential = wrenches[..., 1:3]
    squared = np.einsum("...i,...i->...", tangential, tangential)
    if model.transmits_moment:
        squared = squared + (model.friction / model.torsional_friction * wrenches[..., 3]) ** 2
    return wrenches[..., 0], np.sqrt(squared)


def in_cone(wrenches: np.ndarray, model: ContactModel) -> np.ndarray:
    """``(...)`` True inside the cone (eq. 8): ``f_n > 0`` and the tangential term <= mu f_n.

    NaN components (an unsolved grasp) are outside.
    """
    normal, tangential = cone_terms(wrenches, model)
    with np.errstate(invalid="ignore"):
        return (normal > 0) & (tangential <= model.friction * normal)


def friction_margin(wrenches: np.ndarray, model: ContactModel) -> np.ndarray:
    """``(N,)`` min over contacts of (mu f_n - tangential term) / |scaled wrench|.

    A signed, scale-free distance to the cone boundary, in [-1 - mu, mu]: positive when every
    contact is strictly inside its cone. The wrench norm is taken over
    ``(f_n, f_t1, f_t2, mu m_n / gamma)``; NaN where a contact transmits nothing (a zero
    wrench has no direction) or the grasp is unsolved.

    Args:
        wrenches: ``(N, n, q)`` contact-frame components.
        model: the contact model.
    """
    normal, tangential = cone_terms(wrenches, model)
    magnitude = np.hypot(normal, tangential)
    with np.errstate(divide="ignore", invalid="ignore"):
        margin = np.where(magnitude > 0, (model.friction * normal - tangential) / magnitude, np.nan)
    return margin.min(axis=-1)
