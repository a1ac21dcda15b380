"""The ``reproduce`` job and its report: Section III regenerated, our numbers beside the paper's."""

from ..design.grid import PAPER_DESIGNS
from .common import PAPER, Progress, collapse_rows, number_text
from .job import check_output_folder, render_markdown, reproduce

__all__ = [
    "PAPER",
    "PAPER_DESIGNS",
    "Progress",
    "check_output_folder",
    "collapse_rows",
    "number_text",
    "render_markdown",
    "reproduce",
]
