"""Sub-commands of ``parallelgrasp``; each module has ``register(subparsers)``."""

from . import info, model, screws, statics, view, workspace

COMMANDS = (info, model, screws, statics, workspace, view)
