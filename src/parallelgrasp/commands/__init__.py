"""Sub-commands of ``parallelgrasp``; each module has ``register(subparsers)``."""

from . import (
    explore,
    hands,
    indices,
    info,
    model,
    quality,
    reproduce,
    screws,
    statics,
    view,
    workspace,
)

COMMANDS = (
    info,
    hands,
    model,
    screws,
    statics,
    quality,
    workspace,
    explore,
    indices,
    view,
    reproduce,
)
