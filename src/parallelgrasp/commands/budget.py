"""Memory a command's work needs, estimated and checked against the machine before allocating.

A grid too large for the machine is refused with one line that names the estimate and the
limit, instead of failing gigabytes into the work. The figures per pose are measured peaks
(``tracemalloc`` over :func:`parallelgrasp.workspace.map_workspace` on the paper's hand,
every pose taken as reachable) rounded up about twofold.
"""

from __future__ import annotations

from ..errors import InvalidInput
from ..machine import available_memory, format_bytes

# Peak bytes a pose of a workspace map: IK, screws, Jacobians and statics of a reachable grasp
# (measured 2.6 kB a pose with 57 % reachable for point contacts and cables, 6 kB soft,
# 33 kB with full actuation's conic programs).
MAP_BYTES_PER_POSE = {"point": 5 * 1024, "soft": 12 * 1024}
FULL_ACTUATION_BYTES_PER_POSE = 64 * 1024
# A design set of the explore grid: its feasible count (int64) and overall torque (float64),
# the counting loop's per-ratio output and its transposed copy.
BYTES_PER_DESIGN = 48


def map_bytes(actuation: str = "cable", contact: str = "point") -> int:
    """Peak bytes a pose of a workspace map with these statics options."""
    if actuation == "full":
        return FULL_ACTUATION_BYTES_PER_POSE
    return MAP_BYTES_PER_POSE.get(contact, MAP_BYTES_PER_POSE["soft"])


def check_memory(option: str, what: str, estimate: float, advice: str) -> None:
    """Refuse work whose memory estimate exceeds what the machine has available.

    Args:
        option: the flag that sets the size (named in the message).
        what: the work, e.g. ``"a position slice of 2000 samples per axis (8e9 poses)"``.
        estimate: bytes the work needs.
        advice: what to change, e.g. ``"use a coarser --resolution"``.

    Raises:
        InvalidInput: the estimate is above the available memory.
    """
    limit, source = available_memory()
    if estimate > limit:
        raise InvalidInput(
            option,
            f"{what} needs about {format_bytes(estimate)} of memory, more than the "
            f"{format_bytes(limit)} of {source}; {advice}",
        )
