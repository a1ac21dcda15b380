"""Figures as PNG files: the off-screen Agg canvas, output checks and atomic writes."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InvalidInput, ParallelGraspError
from ..files import atomic_write

if TYPE_CHECKING:
    from matplotlib.figure import Figure

DPI = 110
PANEL_SIZE = (6.0, 6.4)  # [in] one panel with its colour bar and caption room


class MissingDependency(ParallelGraspError):
    """An optional package the figures need is not installed."""

    def __init__(self, package: str, hint: str) -> None:
        self.package = package
        self.hint = hint
        super().__init__(f"{package} is not installed; {hint}")


def new_figure(columns: int, rows: int = 1) -> Figure:
    """An empty figure on its own Agg canvas, sized for ``columns x rows`` panels.

    The figure is not registered with pyplot: nothing is shown, no global backend is switched,
    and it is freed with its last reference.

    Raises:
        MissingDependency: matplotlib is not installed.
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as e:
        raise MissingDependency(
            "matplotlib", "install it with: pip install 'matplotlib>=3.7'"
        ) from e
    width, height = PANEL_SIZE
    figure = Figure(figsize=(width * columns, height * rows), dpi=DPI)
    FigureCanvasAgg(figure)
    return figure


def check_output_path(path: str | os.PathLike) -> Path:
    """The PNG target, checked before any work: a ``.png`` name in a writable directory.

    Raises:
        InvalidInput: another suffix, a missing or read-only directory.
    """
    target = Path(path)
    if target.suffix.lower() != ".png":
        raise InvalidInput("plot", f"expected a .png file name, got {str(path)!r}")
    directory = target.parent  # "." for a bare file name
    if not directory.is_dir():
        raise InvalidInput("plot", f"cannot write {path}: directory {directory} does not exist")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise InvalidInput("plot", f"cannot write {path}: directory {directory} is not writable")
    if target.is_dir():
        raise InvalidInput("plot", f"cannot write {path}: it is a directory")
    return target


def save_figure(figure: Figure, path: str | os.PathLike) -> Path:
    """Write ``figure`` as PNG under a temporary name in the target directory, then rename.

    Returns:
        The path written. A failed write leaves any earlier file at ``path`` untouched.
    """
    target = check_output_path(path)
    try:
        atomic_write(target, lambda stream: figure.savefig(stream, format="png", dpi=DPI))
    except OSError as e:
        raise InvalidInput("plot", f"cannot write {path}: {e.strerror}") from e
    return target
