"""What the machine has: the memory a piece of work may use, and how to print a size.

Estimates are checked against it before allocating, so that work too large for the machine
is refused in one line instead of failing gigabytes into it.
"""

from __future__ import annotations

import os
from pathlib import Path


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
