"""What fingertip pads change: the Allegro's home grasp with its pads, and without them.

The Allegro's sidecar declares pads of 12 mm. The statics take the real contact, one pad
radius from the pad's centre toward the ball, and with it the moment of the tangential force
about the pad's centre; the older model took the pad's centre as the contact point. Both are
solved here at the same configuration (the same IK targets: the pad centres), under the
object's weight at its centre and the hand's own torque limit, and compared.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..kinematics import inverse_kinematics, poses_to_transforms
from ..model import HandModel, load_hand
from ..statics import Load, disturbance_margin, solve_statics
from ..workspace import home_pose
from ..workspace.grasps import grasp_jacobians
from .common import Progress

HAND = "allegro"
TITLE = "Fingertip pads: what the real contact point changes on the Allegro's home grasp"


def _home_statics(hand: HandModel):
    """The statics at the hand's home grasp under its object's weight, within its limit."""
    positions, rotations = poses_to_transforms(home_pose(hand)[None])
    ik = inverse_kinematics(hand, positions, rotations, method="pinocchio")
    jacobians, _ = grasp_jacobians(hand, ik.joint_angles, "pinocchio")
    load = Load(np.concatenate([hand.weight, np.zeros(3)]))
    return solve_statics(
        hand, ik.joint_angles, None, positions, ik.contact_points, load=load,
        jacobians=jacobians, torque_limit=hand.torque_limit,
    )  # fmt: skip


def _figures(statics) -> dict[str, float]:
    margin = disturbance_margin(statics)
    return {
        "largest actuation torque (magnitude) [N m]": float(
            np.abs(statics.actuation_torques[0]).max()
        ),
        "smallest normal force [N]": float(statics.normal_forces[0].min()),
        "largest normal force [N]": float(statics.normal_forces[0].max()),
        "disturbance margin, force [N]": float(margin.force[0]),
        "disturbance margin, moment [N m]": float(margin.moment[0]),
    }


def pads_section(progress: Progress) -> dict[str, object]:
    """The Allegro's home grasp with the pad centres as contacts and with the real contacts."""
    hand = load_hand(HAND)

    def work():
        centred = _figures(_home_statics(dataclasses.replace(hand, pad_radii=None)))
        real = _figures(_home_statics(hand))
        return [
            {
                "quantity": name,
                "pad_centres": centred[name],
                "real_contacts": real[name],
                "change_percent": 100.0 * (real[name] - centred[name]) / centred[name],
            }
            for name in real
        ]

    rows = progress.step("fingertip pads: the Allegro's home grasp", work)
    radii = ", ".join(f"{1e3 * r:g}" for r in sorted(set(hand.pads)))
    lines = [
        f"The Allegro's pads ({radii} mm), at its home grasp under its object's weight and its "
        f"torque limit ({hand.torque_limit} N m): the pads' centres taken as the contact points "
        "beside the real contacts (one pad radius toward the ball, the tangential force's "
        "moment about the pad's centre modelled). Same configuration for both.",
        "",
        "| quantity | pad centres as contacts | real contacts | change |",
        "|---|---:|---:|---:|",
    ]
    lines += [
        f"| {r['quantity']} | {r['pad_centres']:.4g} | {r['real_contacts']:.4g} | "
        f"{r['change_percent']:+.1f} % |"
        for r in rows
    ]
    return {"title": TITLE, "rows": rows, "markdown": "\n".join(lines)}
