"""Physics of a grasp: the hand and object in unilateral frictional contact (Pinocchio's NCP)."""

from .contacts import CONTACT_AXES, FrictionalContacts, contact_rotations, frictional_contacts
from .engine import ContactStepper, Step
from .hold import (
    MAX_STEPS,
    STATES,
    FirstSlip,
    HoldRun,
    LoadStep,
    simulate_hold,
    step_count,
)

__all__ = [
    "CONTACT_AXES",
    "MAX_STEPS",
    "STATES",
    "ContactStepper",
    "FirstSlip",
    "FrictionalContacts",
    "HoldRun",
    "LoadStep",
    "Step",
    "contact_rotations",
    "frictional_contacts",
    "simulate_hold",
    "step_count",
]
