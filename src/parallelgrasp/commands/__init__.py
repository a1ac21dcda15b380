"""Sub-commands of ``parallelgrasp``; each module has ``register(subparsers)``."""

from . import info, model, reproduce, screws, statics, workspace

COMMANDS = (info, model, reproduce, screws, statics, workspace)
