"""Sub-commands of ``parallelgrasp``; each module has ``register(subparsers)``."""

from . import explore, hands, indices, info, model, reproduce, screws, statics, view, workspace

COMMANDS = (info, hands, model, screws, statics, workspace, explore, indices, view, reproduce)
