"""Design exploration over springs and transmission ratio (Sec. III.B)."""

from .checkpoint import ResumeMismatch
from .grid import (
    DEFAULT_RANGES,
    DEFAULT_STEPS,
    PAPER_DESIGNS,
    PARAMETERS,
    DesignGrid,
    design_grid,
    parse_ranges,
    parse_steps,
)
from .search import ExplorationResult, explore

__all__ = [
    "DEFAULT_RANGES",
    "DEFAULT_STEPS",
    "PAPER_DESIGNS",
    "PARAMETERS",
    "DesignGrid",
    "ExplorationResult",
    "ResumeMismatch",
    "design_grid",
    "explore",
    "parse_ranges",
    "parse_steps",
]
