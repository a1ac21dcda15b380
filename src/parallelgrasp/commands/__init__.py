"""Sub-commands of ``parallelgrasp``; each module has ``register(subparsers)``."""

from . import (
    explore,
    forward,
    hands,
    indices,
    info,
    manipulate,
    model,
    quality,
    reproduce,
    screws,
    settle,
    statics,
    stiffness,
    synthesize,
    view,
    workspace,
)

COMMANDS = (
    info,
    hands,
    model,
    screws,
    statics,
    stiffness,
    quality,
    workspace,
    explore,
    indices,
    view,
    forward,
    settle,
    manipulate,
    synthesize,
    reproduce,
)
