"""Sub-commands of ``parallelgrasp``; each module has ``register(subparsers)``."""

from . import explore, info, model, screws, statics, workspace

COMMANDS = (info, model, screws, statics, workspace, explore)
