"""Contact models: what a fingertip can transmit to the object, and the cone that bounds it.

A contact model is a class. Its unknowns are the components of the contact wrench in the
contact frame ``(n, t1, t2)`` (``n`` the unit inward normal), the first of them always the
normal force ``f_n``; :meth:`ContactModel.basis` says what force and moment each component
is, and :meth:`ContactModel.cone` bounds them: a second-order cone on ``w = S lambda``
(``w_0 >= |w_1:|``) and linear rows ``L lambda >= 0``, both scaled by the friction
coefficient mu. The grasp problem (:mod:`.problem`), every solver, the feasibility test and
the margins read a contact model through these methods only, so a new model is one new class.

- :class:`PointContact` (the paper's hard finger): a force ``(f_n, f_t1, f_t2)``, Coulomb's
  cone ``|f_t| <= mu f_n`` (eq. 8);
- :class:`SoftContact` (a soft finger): also a moment ``m_n`` about the normal, bounded by a
  torsional friction coefficient ``gamma`` (a length). We use the elliptic cone
  ``sqrt(|f_t|^2 + (mu m_n / gamma)^2) <= mu f_n``: a patch whose friction is spent sliding
  cannot also resist twisting (the limit surface of a soft contact is close to this
  ellipsoid), it is one second-order cone per contact, it grows with gamma, and gamma = 0
  leaves ``m_n = 0``: the point contact.

The one cone test is :func:`cone_holds` on ``w = S lambda``: ``w_0 > 0`` and
``|w_1:|^2 <= w_0^2`` (the squared form: no square root, the same rounding in numpy and in
the compiled design kernels, which call its compiled twin :data:`cone_holds_compiled`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numba
import numpy as np

from ..errors import InvalidInput
from ..kinematics import cross, surface_normals
from ..model import HandModel


def cone_holds(head, tail_squared):
    """Inside a second-order cone: ``head > 0`` and ``tail_squared <= head^2``.

    Args:
        head: ``w_0`` (arrays or scalars); NaN is outside.
        tail_squared: ``|w_1:|^2``, of the same shape.
    """
    return (head > 0.0) & (tail_squared <= head * head)


cone_holds_compiled = numba.njit(cache=True, nogil=True, inline="always")(cone_holds)


@dataclass(frozen=True)
class ContactModel:
    """What a contact transmits and the cone that bounds it (a base class).

    Subclasses set :attr:`name` and implement :meth:`basis` and :meth:`cone`.
    """

    name: ClassVar[str] = ""

    @property
    def components(self) -> int:
        """Wrench components a contact reports (the rows of :meth:`basis` at their widest)."""
        return self.solved_components

    @property
    def solved_components(self) -> int:
        """Unknowns per contact in the grasp problem, ``q``."""
        return len(self.basis())

    def basis(self) -> np.ndarray:
        """``(q, 2, 3)`` per unknown component its force and its moment, contact-frame axes.

        Row 0 is the normal force ``(n, 0)``; a moment row ``(0, u)`` is a couple about u.
        """
        raise NotImplementedError

    def cone(self, friction: float) -> tuple[np.ndarray, np.ndarray]:
        """The cone's ``S (p, q)`` and ``L (r, q)`` at friction mu.

        The wrench is admissible when ``S lambda`` is in the second-order cone (``p = 0``: no
        such cone) and ``L lambda >= 0``.
        """
        raise NotImplementedError

    @property
    def transmits_moment(self) -> bool:
        """True when some component is a moment."""
        return bool(np.any(self.basis()[:, 1]))

    @property
    def torsional_friction(self) -> float:
        """The moment about the normal resisted per unit normal force [length] (0: none).

        Every command's JSON reports it (:mod:`parallelgrasp.commands.options.schema`).
        """
        return 0.0

    def parameters(self) -> dict[str, float]:
        """The model's own numbers, by their JSON key (none for a point contact)."""
        return {}

    def describe(self) -> str:
        """A phrase for reports: ``"point contact"``."""
        return f"{self.name} contact"


@dataclass(frozen=True)
class PointContact(ContactModel):
    """The paper's hard finger: a force inside Coulomb's cone."""

    name: ClassVar[str] = "point"

    def basis(self) -> np.ndarray:  # noqa: D102
        return np.stack([np.eye(3), np.zeros((3, 3))], axis=1)

    def cone(self, friction: float) -> tuple[np.ndarray, np.ndarray]:  # noqa: D102
        return np.diag([friction, 1.0, 1.0]), np.zeros((0, 3))


@dataclass(frozen=True)
class SoftContact(ContactModel):
    """A soft finger: a force and a moment about the normal, inside one elliptic cone.

    Attributes:
        torsional_friction: gamma [length], the moment about the normal resisted per unit
            normal force at zero sliding; 0 transmits no moment (the point contact).
    """

    name: ClassVar[str] = "soft"
    torsional_friction: float = 0.0

    def __post_init__(self) -> None:
        gamma = self.torsional_friction
        if not (isinstance(gamma, (int, float)) and math.isfinite(gamma) and gamma >= 0):
            raise InvalidInput("torsional friction", f"need a number >= 0, got {gamma}")

    @property
    def components(self) -> int:
        """4: ``(f_n, f_t1, f_t2, m_n)`` (``m_n = 0`` where gamma = 0)."""
        return 4

    def basis(self) -> np.ndarray:  # noqa: D102
        rows = PointContact().basis()
        if self.torsional_friction == 0:
            return rows
        moment = np.zeros((1, 2, 3))
        moment[0, 1, 0] = 1.0  # a couple about the normal
        return np.concatenate([rows, moment])

    def cone(self, friction: float) -> tuple[np.ndarray, np.ndarray]:  # noqa: D102
        scales = [friction, 1.0, 1.0]
        if self.torsional_friction > 0:
            scales.append(friction / self.torsional_friction)
        return np.diag(scales), np.zeros((0, len(scales)))

    def parameters(self) -> dict[str, float]:  # noqa: D102
        return {"torsional_friction": float(self.torsional_friction)}

    def describe(self) -> str:  # noqa: D102
        return f"soft contact, gamma = {self.torsional_friction:g} (elliptic cone)"


CONTACT_MODELS: dict[str, type[ContactModel]] = {"point": PointContact, "soft": SoftContact}


def contact_model(name: str, torsional_friction: float | None = None) -> ContactModel:
    """The contact model of a name (the command line's and the model files' words).

    Raises:
        InvalidInput: an unknown name, or a torsional friction on a point contact.
    """
    if name not in CONTACT_MODELS:
        raise InvalidInput("contact", f"expected one of {', '.join(CONTACT_MODELS)}, got {name!r}")
    if name == "point":
        if torsional_friction:
            raise InvalidInput("torsional friction", "a point contact transmits no moment")
        return PointContact()
    return SoftContact(0.0 if torsional_friction is None else float(torsional_friction))


def check_contact(contact: object) -> ContactModel:
    """``contact`` itself when it is a contact model.

    Raises:
        InvalidInput: anything else (a name is read by :func:`contact_model`).
    """
    if not isinstance(contact, ContactModel):
        raise InvalidInput(
            "contact",
            f"expected a ContactModel (PointContact(), SoftContact(gamma)), got {contact!r}",
        )
    return contact


def hand_contact(hand: HandModel) -> ContactModel:
    """The contact model a hand's model file declares (a point contact by default)."""
    return contact_model(hand.contact_model, hand.torsional_friction or None)


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents ``(..., 3)`` completing each unit normal to a right-handed frame.

    ``t1 = n x h / |n x h|`` with the helper ``h = x`` (``y`` where ``|n_x| >= 0.9``), and
    ``t2 = n x t1``: rows ``(n, t1, t2)`` with ``n x t1 = t2``.

    Args:
        normals: ``(..., 3)`` unit normals, in any frame (the tangents are in the same).
    """
    helper = np.where(np.abs(normals[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    first = cross(normals, helper)
    first /= np.linalg.norm(first, axis=-1, keepdims=True)
    return first, cross(normals, first)


def contact_frames(positions: np.ndarray, contact_points: np.ndarray) -> np.ndarray:
    """``(N, n, 3, 3)`` rows ``(n_k, t1_k, t2_k)`` of each contact frame, palm axes.

    Args:
        positions: ``(N, 3)`` object centres p, palm frame.
        contact_points: ``(N, n, 3)`` contact points c_k, palm frame.
    """
    inward = positions[:, None, :] - contact_points
    return normal_frames(inward / np.linalg.norm(inward, axis=2, keepdims=True))


def normal_frames(normals: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` rows ``(n, t1, t2)`` from unit normals ``(..., 3)`` (see tangent_frames).

    The contact frame's axes, in whichever frame the normals are given (palm axes in
    :func:`contact_frames`).
    """
    first, second = tangent_frames(normals)
    return np.stack([normals, first, second], axis=-2)


def surface_frames(hand: HandModel, positions: object, contact_points: object) -> np.ndarray:
    """``(N, n, 3, 3)`` rows ``(n_k, t1_k, t2_k)`` of each contact frame, palm axes.

    The normal is the object surface's at the contact, ``R n~_k``
    (:func:`parallelgrasp.kinematics.surface_normals`): the one source of contact frames for
    every solver, index, margin and view.

    Args:
        hand: the hand (its normals in the object frame).
        positions: ``(N, 3)`` object centres p, palm frame.
        contact_points: ``(N, n, 3)`` the hand's contact points at the pose (the pad centres
            where there are pads), palm frame.
    """
    return normal_frames(surface_normals(hand, positions, contact_points))


def cone_values(
    wrenches: np.ndarray, model: ContactModel, friction: float
) -> tuple[np.ndarray, np.ndarray]:
    """``S lambda (..., p)`` and ``L lambda (..., r)`` of solved wrenches ``(..., >= q)``."""
    q = model.solved_components
    soc, linear = model.cone(friction)
    solved = wrenches[..., :q]
    return solved @ soc.T, solved @ linear.T


def in_cone(wrenches: np.ndarray, model: ContactModel, friction: float) -> np.ndarray:
    """``(...)`` True inside the cone (eq. 8 for a point contact); NaN is outside.

    Args:
        wrenches: ``(..., q)`` contact-frame components ``(f_n, f_t1, f_t2[, m_n])``.
        model: the contact model.
        friction: mu.
    """
    soc, rows = cone_values(wrenches, model, friction)
    with np.errstate(invalid="ignore"):
        inside = wrenches[..., 0] > 0
        if soc.shape[-1]:
            tail = np.einsum("...i,...i->...", soc[..., 1:], soc[..., 1:])
            inside &= cone_holds(soc[..., 0], tail)
        if rows.shape[-1]:
            inside &= (rows >= 0).all(axis=-1)
    return inside


def friction_margin(wrenches: np.ndarray, model: ContactModel, friction: float) -> np.ndarray:
    """``(N,)`` min over contacts of a signed, scale-free distance to the cone boundary.

    With a second-order cone ``w = S lambda``: ``(w_0 - |w_1:|) / |(w_0 / mu, |w_1:|)|``, for a
    point or soft contact ``(mu f_n - |(f_t, mu m_n / gamma)|) / |(f_n, ...)|`` in
    [-1 - mu, mu]; with linear rows only, ``min(L lambda) / |lambda|``. Positive when every
    contact is strictly inside its cone; NaN where a contact transmits nothing (a zero wrench
    has no direction) or the grasp is unsolved.

    Args:
        wrenches: ``(N, n, q)`` contact-frame components.
        model: the contact model.
        friction: mu.
    """
    soc, rows = cone_values(wrenches, model, friction)
    with np.errstate(divide="ignore", invalid="ignore"):
        if soc.shape[-1]:
            tail = np.linalg.norm(soc[..., 1:], axis=-1)
            magnitude = np.hypot(soc[..., 0] / friction, tail)
            distance = soc[..., 0] - tail
        else:
            magnitude = np.linalg.norm(wrenches[..., : model.solved_components], axis=-1)
            distance = np.full(magnitude.shape, np.inf)
        if rows.shape[-1]:
            distance = np.minimum(distance, rows.min(axis=-1))
        margin = np.where(magnitude > 0, distance / magnitude, np.nan)
    return margin.min(axis=-1)
