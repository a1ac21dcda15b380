"""Sub-commands of ``parallelgrasp``; each module has ``register(subparsers)``."""

from . import (
    explore,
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

COMMANDS = (info, model, screws, statics, quality, workspace, explore, indices, view, reproduce)
