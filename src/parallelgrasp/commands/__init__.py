"""Sub-commands of ``parallelgrasp``; each module has ``register(subparsers)``."""

from . import (
    explore,
    indices,
    info,
    model,
    reproduce,
    screws,
    statics,
    synthesize,
    view,
    workspace,
)

COMMANDS = (info, model, screws, statics, workspace, explore, synthesize, indices, view, reproduce)
