"""``workspace --confirm N``: the engine's first step at sampled grasps of the map."""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import InvalidInput
from ..physics import AGREEMENT_THRESHOLD, FirstStepCheck, confirm_sampled
from ..statics import PointContact
from .options import integer

MAX_CONFIRM = 10_000


def add_confirm_argument(parser: argparse.ArgumentParser) -> None:
    """``--confirm N``."""
    parser.add_argument(
        "--confirm",
        type=integer(1, MAX_CONFIRM),
        metavar="N",
        help="simulate the first step (Pinocchio's frictional contacts, NCP) of N sampled "
        "feasible grasps and N infeasible by friction alone; report the agreement",
    )


def check_confirm_options(args: argparse.Namespace) -> None:
    """Refuse ``--confirm`` where the engine has nothing to answer (before the map)."""
    if getattr(args, "confirm", None) is None:
        return
    if args.slice == "motors":
        raise InvalidInput("--confirm", "confirms an orientation or position slice")
    if args.load_box is not None:
        raise InvalidInput("--confirm", "simulates one load, not a load box")
    if args.contact == "soft":
        raise InvalidInput("--confirm", "the engine has point contacts only")


def confirm_result(hand, result, count: int) -> FirstStepCheck:
    """The first-step check of a workspace map's grasps (``result``: its WorkspaceResult)."""
    statics = result.statics
    if not isinstance(statics.contact_model, PointContact):
        raise InvalidInput("--confirm", "the engine has point contacts only")
    grasps = result.grasps
    return confirm_sampled(hand, statics, result.design, grasps.joint_angles, grasps.rotations,
                           count)  # fmt: skip


def check_json(check: FirstStepCheck, indices: np.ndarray, poses: np.ndarray) -> dict:
    """The JSON of a first-step check: both classes, the disagreements with their margins."""
    wrong = np.flatnonzero(check.disagrees)
    return {
        "threshold": AGREEMENT_THRESHOLD,
        "dt": check.dt,
        "feasible": check.agreement(True),
        "friction_infeasible": check.agreement(False),
        "max_force_difference": check.max_force_difference(),
        "mean_first_step_seconds": float(check.seconds.mean()) if len(check.seconds) else None,
        "disagreements": [
            {
                "pose": poses[indices[check.rows[i]]],
                "expected": "stick" if check.expected_stick[i] else "slip",
                "sticks": bool(check.sticks[i]),
                "friction_margin": float(check.margins[i]),
            }
            for i in wrong
        ],
    }


def check_text(out: dict) -> str:
    """Lines for the text output (the numbers of :func:`check_json`)."""
    lines = []
    classes = (
        ("feasible", "feasible", "stick"),
        ("friction_infeasible", "infeasible by friction alone", "slide"),
    )
    for key, label, verb in classes:
        c = out[key]
        unconverged = (
            f" ({c['unconverged']} where the contact solver did not converge)"
            if c["unconverged"]
            else ""
        )
        lines.append(
            f"engine, first step: {c['agree']} of {c['sampled']} {label} grasps {verb}"
            f"{unconverged}; of those with |friction margin| > {out['threshold']:g}: "
            f"{c['far_agree']} of {c['far_from_edge']}"
        )
    for d in out["disagreements"]:
        pose = " ".join(f"{v:.4g}" for v in d["pose"])
        lines.append(
            f"  disagrees at pose {pose}: expected to {d['expected']}, friction margin "
            f"{d['friction_margin']:.3g}"
        )
    return "\n".join(lines)
