"""What colours a slice's feasible poses: the torque, the disturbance margin or the stability."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import InvalidInput
from ..statics import disturbance_margin
from ..workspace import WorkspaceResult
from .sequence import GraspSequence, slice_stability_margin

# What may colour a slice's feasible poses, and how the legend names it
COLOURS = {
    "torque": "max |actuation torque|",
    "margin": "force disturbance margin",
    "stability": "stability margin",
}


@dataclasses.dataclass(frozen=True)
class CloudColours:
    """How the feasible poses of a slice are coloured.

    Attributes:
        label: what the colour map shows (a value of :data:`COLOURS`).
        values: ``(G,)`` the colour value of each reachable grasp (rows of
            ``result.grasps``); None for the max |actuation torque|.
        unstable: ``(G,)`` feasible grasps drawn in the unstable colour instead of the colour
            map; None unless coloured by stability.
    """

    label: str
    values: np.ndarray | None = None
    unstable: np.ndarray | None = None


def cloud_colours(
    result: WorkspaceResult, shown: GraspSequence, colour: str
) -> tuple[CloudColours, GraspSequence]:
    """The colours of the cloud, and the frames with what the panel then shows.

    Args:
        result: the mapped slice.
        shown: its configurations to browse.
        colour: a key of :data:`COLOURS`; ``"stability"`` needs a map made with actuator
            models.

    Raises:
        InvalidInput: an unknown colour, or stability of a map without actuator models.
    """
    if colour not in COLOURS:
        raise InvalidInput("colour", f"expected one of {', '.join(COLOURS)}, got {colour!r}")
    if colour == "margin":
        values, shown = with_margins(result, shown)
        return CloudColours(COLOURS[colour], values), shown
    if colour == "stability":
        if result.stability is None:
            raise InvalidInput(
                "colour", "stability needs a map made with actuator models (actuator_model=...)"
            )
        margin = slice_stability_margin(result)[result.grasps.indices]
        feasible = result.feasible[result.grasps.indices]
        unstable = feasible & ~result.stable[result.grasps.indices]
        return CloudColours(COLOURS[colour], margin, unstable), shown
    return CloudColours(COLOURS[colour]), shown


def with_margins(result: WorkspaceResult, shown: GraspSequence) -> tuple[np.ndarray, GraspSequence]:
    """The force margin of every reachable grasp ``(G,)``, and the frames with their margins."""
    margin = disturbance_margin(result.statics)
    rows = np.searchsorted(result.grasps.indices, shown.slice_indices)
    margins = np.stack([margin.force[rows], margin.moment[rows]], axis=1)
    return margin.force, dataclasses.replace(shown, margins=margins)
