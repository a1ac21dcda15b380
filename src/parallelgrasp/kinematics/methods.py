"""The computation path of every batch function: one vocabulary and one resolver.

``closed_form`` is the paper's U-R-S closed form (IK of eqs. 9-11, screws of eq. 12);
``pinocchio`` is the path for any hand with three joints a finger (numeric IK, frame
Jacobians); ``auto`` is the closed form where the hand has one, else Pinocchio.
"""

from __future__ import annotations

from ..errors import InvalidInput
from ..model import HandModel
from .urs import has_closed_form

METHODS = ("auto", "closed_form", "pinocchio")


def resolve_method(hand: HandModel, method: str) -> str:
    """``"closed_form"`` or ``"pinocchio"`` for a name of :data:`METHODS`.

    An explicit ``"closed_form"`` is returned as is: a hand without the closed form then fails
    where the closed form is computed, with a :class:`~parallelgrasp.errors.ModelError`.

    A hand with position couplings has no closed-form IK (it solves each finger's joints
    freely): ``auto`` is ``pinocchio`` for it, and its IK refuses ``closed_form``.

    Raises:
        InvalidInput: ``method`` is not one of :data:`METHODS`.
    """
    if method == "auto":
        return "closed_form" if has_closed_form(hand) and not hand.couplings else "pinocchio"
    if method not in METHODS:
        names = [repr(name) for name in METHODS]
        expected = ", ".join(names[:-1]) + " or " + names[-1]
        raise InvalidInput("method", f"expected {expected}, got {method!r}")
    return method
