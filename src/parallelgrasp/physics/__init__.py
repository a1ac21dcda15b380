"""Physics of a grasp: the hand and object in unilateral frictional contact (Pinocchio's NCP)."""

from .confirm import (
    AGREEMENT_THRESHOLD,
    FirstStepCheck,
    confirm_first_steps,
    confirm_sampled,
    friction_only_infeasible,
    sample_rows,
)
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
    "AGREEMENT_THRESHOLD",
    "CONTACT_AXES",
    "MAX_STEPS",
    "STATES",
    "ContactStepper",
    "FirstSlip",
    "FirstStepCheck",
    "FrictionalContacts",
    "HoldRun",
    "LoadStep",
    "Step",
    "confirm_first_steps",
    "confirm_sampled",
    "contact_rotations",
    "friction_only_infeasible",
    "frictional_contacts",
    "sample_rows",
    "simulate_hold",
    "step_count",
]
