"""Memory a command's work needs, estimated and checked against the machine before allocating.

A grid too large for the machine is refused with one line that names the estimate and the
limit, instead of failing gigabytes into the work. The figures per pose are measured peaks
(``tracemalloc`` over :func:`parallelgrasp.workspace.map_workspace` on the paper's hand,
every pose taken as reachable) rounded up about twofold.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import InvalidInput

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


def _meminfo_available() -> int | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _cgroup_available() -> int | None:
    """What the process's cgroup (v2) still allows, when it sets a limit."""
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        if limit == "max":
            return None
        return int(limit) - int(Path("/sys/fs/cgroup/memory.current").read_text())
    except (OSError, ValueError):
        return None


def available_memory() -> tuple[int, str]:
    """Bytes the work may use, and where that figure comes from."""
    figures = []
    meminfo = _meminfo_available()
    if meminfo is not None:
        figures.append((meminfo, "available memory"))
    cgroup = _cgroup_available()
    if cgroup is not None:
        figures.append((max(cgroup, 0), "the cgroup's memory limit"))
    if not figures:
        try:
            pages = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
            figures.append((int(pages), "free memory"))
        except (ValueError, OSError, AttributeError):
            figures.append((4 * 1024**3, "an assumed 4 GB (the machine does not say)"))
    return min(figures)


def format_bytes(size: float) -> str:
    """``1.5 GB``: decimal units, three significant digits."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(size) < 1000 or unit == "PB":
            return f"{size:.3g} {unit}"
        size /= 1000
    return f"{size:.3g} PB"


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
