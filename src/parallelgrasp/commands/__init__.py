"""Sub-commands of ``parallelgrasp``; each module has ``register(subparsers)``."""

from . import (
    explore,
    forward,
    indices,
    info,
    manipulate,
    model,
    reproduce,
    screws,
    statics,
    view,
    workspace,
)

COMMANDS = (
    info, model, screws, statics, workspace, explore, indices, view, reproduce, forward,
    manipulate,
)  # fmt: skip
