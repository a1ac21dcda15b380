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
from .hold import simulate_hold
from .run import MAX_STEPS, STATES, FirstSlip, HoldRun, LoadStep, step_count
from .timescale import MAX_STEP_FRACTION, check_time_step, fastest_rate, force_source_stability

__all__ = [
    "AGREEMENT_THRESHOLD",
    "CONTACT_AXES",
    "MAX_STEPS",
    "MAX_STEP_FRACTION",
    "STATES",
    "ContactStepper",
    "FirstSlip",
    "FirstStepCheck",
    "FrictionalContacts",
    "HoldRun",
    "LoadStep",
    "Step",
    "check_time_step",
    "confirm_first_steps",
    "confirm_sampled",
    "contact_rotations",
    "fastest_rate",
    "force_source_stability",
    "friction_only_infeasible",
    "frictional_contacts",
    "sample_rows",
    "simulate_hold",
    "step_count",
]
