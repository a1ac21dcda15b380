"""The soft-finger study: the feasible share of both slices against the torsional friction.

The paper closes by asking whether a soft finger can be modelled as a different platform
attachment. In the grasp problem it is: the point contact (the spherical joint S of each
U-R-S leg, three force components) becomes a contact that also transmits a moment about its
normal, up to gamma times the normal force (one more wrench column per finger, an S whose
spin about the normal is held by friction). The underactuated hand then has six efforts and
three contact moments against six equilibrium equations: it is statically indeterminate, and
feasibility is the existence of moments and efforts inside the cones (a conic program per
grasp), no longer the sign test of the unique solution of eq. (6).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model import HandModel
from ..plots.output import new_figure
from ..statics import Design, PointContact, SoftContact
from ..workspace import make_slice, map_workspace, reachable_grasps

if TYPE_CHECKING:
    from matplotlib.figure import Figure

GAMMAS = (0.0, 0.01, 0.02, 0.05, 0.1, 0.2)  # [model length unit]; the object's radius is 0.375


@dataclass(frozen=True)
class SoftContactStudy:
    """Feasible shares of slices under soft contact, one per torsional friction.

    Attributes:
        gammas: ``(G,)`` torsional friction coefficients [length].
        percents: slice name -> ``(G,)`` feasible share of the kinematic workspace [%].
        point_percents: slice name -> the point contact's share [%].
        grid_shapes: slice name -> samples per axis.
        kinematic_counts: slice name -> poses in the kinematic workspace.
    """

    gammas: np.ndarray
    percents: dict[str, np.ndarray]
    point_percents: dict[str, float]
    grid_shapes: dict[str, tuple[int, ...]]
    kinematic_counts: dict[str, int]

    def rows(self) -> list[dict[str, object]]:
        """One row per slice and gamma (for results.json)."""
        return [
            {
                "slice": name,
                "grid_shape": list(self.grid_shapes[name]),
                "torsional_friction": float(gamma),
                "feasible_percent": float(percent),
                "point_contact_percent": self.point_percents[name],
            }
            for name, values in self.percents.items()
            for gamma, percent in zip(self.gammas, values, strict=True)
        ]


def soft_contact_study(
    hand: HandModel,
    design: Design,
    resolution: dict[str, int],
    gammas: Sequence[float] = GAMMAS,
    step: Callable[[str, Callable[[], object]], object] | None = None,
) -> SoftContactStudy:
    """Map both slices with point contact and with soft contact at every gamma.

    Args:
        hand: the hand.
        design: springs, ratio and mu.
        resolution: samples per axis, per slice name.
        gammas: torsional friction coefficients [length].
        step: runs (and may announce) each map: ``step(label, work)``.
    """
    step = step or (lambda label, work: work())
    percents, point, shapes, counts = {}, {}, {}, {}
    for name in ("orientation", "position"):
        workspace_slice = make_slice(hand, name, resolution[name])
        _, grasps = reachable_grasps(hand, workspace_slice.poses)

        def run(gamma=None, s=workspace_slice, g=grasps):
            contact = PointContact() if gamma is None else SoftContact(gamma)
            return map_workspace(hand, s, design, grasps=g, contact=contact).feasible_percent

        grid = "x".join(map(str, workspace_slice.grid_shape))
        point[name] = run()
        percents[name] = np.array(
            step(
                f"{name} slice {grid}: soft contact, {len(gammas)} values of gamma",
                lambda r=run: [r(float(gamma)) for gamma in gammas],
            )
        )
        shapes[name] = workspace_slice.grid_shape
        counts[name] = len(grasps.indices)
    return SoftContactStudy(np.array(gammas, dtype=float), percents, point, shapes, counts)


def study_markdown(study: SoftContactStudy) -> str:
    """The report section's text and table."""
    lines = [
        (__doc__ or "").split("\n\n", 1)[1].replace("\n", " ").strip(),
        "",
        "Cone: sqrt(|f_t|^2 + (mu m_n / gamma)^2) <= mu f_n (elliptic: sliding and twisting "
        "share one friction budget). Springs and ratio of eq. (14), load (0, 0, -1) at the "
        "object centre, model joint limits. Feasible share of the kinematic workspace [%]:",
        "",
        "| gamma | "
        + " | ".join(
            f"{name} {'x'.join(map(str, study.grid_shapes[name]))}" for name in study.percents
        )
        + " |",
        "|---:|" + "---:|" * len(study.percents),
    ]
    names = list(study.percents)
    lines.append(
        "| point contact | " + " | ".join(f"{study.point_percents[n]:.2f}" for n in names) + " |"
    )
    for i, gamma in enumerate(study.gammas):
        lines.append(
            f"| {gamma:g} | " + " | ".join(f"{study.percents[n][i]:.2f}" for n in names) + " |"
        )
    same = all(
        study.gammas[0] == 0 and study.percents[n][0] == study.point_percents[n] for n in names
    )
    growing = all(np.all(np.diff(study.percents[n]) >= 0) for n in names)
    lines += [
        "",
        (
            "gamma = 0 gives the point contact's share exactly (the moment is held at zero); "
            if same
            else "gamma = 0 does NOT reproduce the point contact's share; "
        )
        + (
            "the share does not decrease as gamma grows, on both slices."
            if growing
            else "the share is NOT monotone in gamma here."
        ),
    ]
    return "\n".join(lines)


def soft_contact_figure(study: SoftContactStudy) -> Figure:
    """Share [%] against gamma, a line per slice, the point contact's share dashed."""
    figure = new_figure(1)
    ax = figure.add_subplot(1, 1, 1)
    for name, values in study.percents.items():
        grid = "x".join(map(str, study.grid_shapes[name]))
        (line,) = ax.plot(study.gammas, values, marker="o", label=f"{name} slice ({grid})")
        ax.axhline(
            study.point_percents[name], color=line.get_color(), linestyle="--", linewidth=0.8
        )
    ax.set_xlabel("torsional friction gamma [model length unit]")
    ax.set_ylabel("feasible share of the kinematic workspace [%]")
    ax.set_title("Soft fingers, elliptic cone; dashed: point contact (eq. 14 design)")
    ax.grid(alpha=0.3)
    ax.legend()
    return figure
