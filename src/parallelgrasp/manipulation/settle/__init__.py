"""Where the object settles for given motor inputs (:mod:`.solve`), on two paths."""

from .fast import NEIGHBOUR_ITERATIONS, settle_fast
from .general import LoopEquilibrium, LoopStability, NoEquilibrium, loop_stability
from .result import Settled, settled_statics
from .solve import check_settle_hand, settle, settle_loop, settle_once, uses_fast_path

__all__ = [
    "NEIGHBOUR_ITERATIONS",
    "LoopEquilibrium",
    "LoopStability",
    "NoEquilibrium",
    "Settled",
    "check_settle_hand",
    "loop_stability",
    "settle",
    "settle_fast",
    "settle_loop",
    "settle_once",
    "settled_statics",
    "uses_fast_path",
]
