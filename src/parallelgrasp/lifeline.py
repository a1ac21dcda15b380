"""Processes that end with the process that started them, however it ends (SIGKILL included).

A LocalCluster's workers are spawned interpreters. Dask ends a worker when its parent's pipe
closes, but only once the worker has imported its modules and reached its own start-up code:
a second after its start, minutes on a loaded machine. A parent killed by SIGKILL
meanwhile leaves the starting workers running, parent 1, until they get there (or for good,
should one hang).

:func:`lifeline` closes that gap without a race: while it is open, this process's environment
holds a mark ``PARALLELGRASP_LIFELINE=<pid>.<random>`` that every process it starts inherits
from its first instruction (the kernel keeps a process's initial environment in
``/proc/<pid>/environ``, whatever the process does since); the mark is registered with the
watcher of :mod:`parallelgrasp.files`, a small process that outlives this one, sees its end
(its stdin closes), and SIGKILLs every process whose initial environment holds a mark still
registered. Leaving the context unregisters the mark: a normal end kills nothing. On systems
without ``/proc`` the watcher finds nothing and Dask's own pipe check remains.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator

from .files import watch

VARIABLE = "PARALLELGRASP_LIFELINE"


@contextlib.contextmanager
def lifeline() -> Iterator[str]:
    """Processes started inside end when this process ends, normally or killed.

    Yields:
        The mark (``NAME=VALUE``) the processes started inside inherit.
    """
    previous = os.environ.get(VARIABLE)
    value = f"{os.getpid()}.{secrets.token_hex(4)}"
    mark = f"{VARIABLE}={value}"
    watch("k+", mark)  # before any process can carry it
    os.environ[VARIABLE] = value
    try:
        yield mark
    finally:
        if previous is None:
            os.environ.pop(VARIABLE, None)
        else:
            os.environ[VARIABLE] = previous
        watch("k-", mark)
