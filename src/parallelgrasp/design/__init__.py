"""Design exploration over springs and transmission ratio (Sec. III.B)."""

from .checkpoint import ResumeMismatch
from .grid import (
    DEFAULT_RANGES,
    DEFAULT_STEPS,
    PAPER_DESIGNS,
    DesignGrid,
    design_grid,
    parse_ranges,
    parse_steps,
)
from .result import ExplorationResult
from .search import explore
from .space import DesignSpace, design_space

__all__ = [
    "DEFAULT_RANGES",
    "DEFAULT_STEPS",
    "PAPER_DESIGNS",
    "DesignGrid",
    "DesignSpace",
    "ExplorationResult",
    "ResumeMismatch",
    "design_grid",
    "design_space",
    "explore",
    "parse_ranges",
    "parse_steps",
]
