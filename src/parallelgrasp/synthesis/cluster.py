"""The Dask side: a LocalCluster on this machine or an existing cluster, warmed before work.

The compiled loops are cached on disk by numba (``cache=True``); many processes compiling the
same loop at once race on that cache. The sweep therefore runs one small evaluation before any
worker starts (in this process, which fills the cache the local workers then only read) and,
on an existing cluster, on one worker per host before the others. Every worker runs that
evaluation once before the sweep's work, so imports and cache loads are not counted as work.

Local workers keep glibc's own malloc trimming: Dask's nannies set ``MALLOC_TRIM_THRESHOLD_``
to 64 kB before spawning, which hands every large temporary array back to the kernel when it
is freed; the mapping and the search allocate such arrays per geometry, and the page faults
that follow cost about a sixth of a geometry's CPU time (benchmarks/synthesize_speed.py).
Each worker process runs one thread and every thread pool in it (numba, BLAS, the search's
counting loop) is sized to one: two workers never keep more than two cores busy.
"""

from __future__ import annotations

import contextlib
import importlib.util
import logging
from collections.abc import Iterator
from dataclasses import dataclass

from ..design.kernel import worker_count
from ..errors import InvalidInput
from ..lifeline import lifeline

CONNECT_TIMEOUT = "20s"
# A Dask scheduler speaks first: on a new connection it sends its handshake, a frame whose
# 8-byte length prefix is a few hundred bytes. Anything else within this time is no scheduler.
PROBE_SECONDS = 5.0
HANDSHAKE_MAX_BYTES = 1 << 20
# None removes the variable from what the nannies set before spawning a worker
KEEP_MALLOC_TRIM = "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"


@dataclass(frozen=True)
class ClusterInfo:
    """Where the work runs.

    Attributes:
        scheduler: the scheduler's address.
        workers: worker processes when the work started; ``threads`` their threads in all.
        dashboard: the dashboard's link, or a sentence saying why there is none.
        local: a LocalCluster started for this sweep.
    """

    scheduler: str
    workers: int
    threads: int
    dashboard: str
    local: bool


def check_address(address: str) -> tuple[str, int] | None:
    """The host and port of ``tcp://host:port`` (or ``host:port``), checked without a network.

    Returns:
        ``(host, port)`` for TCP, None for another protocol (``tls://``, ``ucx://``: given to
        Dask as they are).

    Raises:
        InvalidInput: no host, or a port that is not an integer from 1 to 65535.
    """
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    if scheme != "tcp":
        return None
    host, colon, port = rest.rpartition(":")
    host = host.strip("[]")
    if not colon or not host or not port.isascii() or not port.isdigit():
        raise InvalidInput("--scheduler", f"expected tcp://HOST:PORT, got {address!r}")
    if not 1 <= int(port) <= 65535:
        raise InvalidInput("--scheduler", f"port {port} of {address} is not from 1 to 65535")
    return host, int(port)


def probe_scheduler(address: str, seconds: float | None = None) -> None:
    """Connect to ``address`` and read the first bytes a Dask scheduler sends, within a time.

    Raises:
        InvalidInput: naming the address: nothing listens, it does not answer within
            ``seconds`` (default :data:`PROBE_SECONDS`), it closes the connection, or what it
            sends is not a Dask handshake
            (an HTTP server's reply, say).
    """
    import socket

    seconds = PROBE_SECONDS if seconds is None else seconds
    where = check_address(address)
    if where is None:
        return
    try:
        with socket.create_connection(where, timeout=seconds) as connection:
            connection.settimeout(seconds)
            head = b""
            while len(head) < 8:
                chunk = connection.recv(8 - len(head))
                if not chunk:
                    raise InvalidInput(
                        "--scheduler", f"{address} closed the connection: not a Dask scheduler"
                    )
                head += chunk
    except TimeoutError as e:
        raise InvalidInput(
            "--scheduler", f"{address} did not answer within {seconds:g} s: not a Dask scheduler"
            " (a Dask scheduler speaks first)"
        ) from e  # fmt: skip
    except OSError as e:
        raise InvalidInput(
            "--scheduler", f"cannot reach a Dask scheduler at {address}: {e.strerror or e}"
        ) from e
    length = int.from_bytes(head, "little")
    if not 0 < length <= HANDSHAKE_MAX_BYTES:
        shown = head.decode("ascii", "replace").split("\r")[0]
        raise InvalidInput(
            "--scheduler", f"{address} answered {shown!r}..., not as a Dask scheduler does"
        )


def has_bokeh() -> bool:
    """The Dask dashboard needs bokeh."""
    return importlib.util.find_spec("bokeh") is not None


def default_workers(pending: int) -> int:
    """One single-thread worker per usable CPU, no more than there are geometries."""
    return max(1, min(worker_count(), pending))


def _dashboard(client, local: bool) -> str:
    if not has_bokeh():
        return "no dashboard: bokeh is not installed (pip install 'bokeh>=3.1')"
    link = client.dashboard_link
    return link if local else f"{link} (served by the scheduler if it has bokeh)"


def _warm_all(client, warm) -> None:
    """Run ``warm`` on every worker at once (imports and the cached loops load before work)."""
    addresses = sorted(client.scheduler_info(n_workers=-1)["workers"])
    futures = [
        client.submit(warm, key=f"parallelgrasp-warm-{address}", workers=[address], pure=False)
        for address in addresses
    ]
    client.gather(futures)


def _warm_remote(client, warm) -> None:
    """Run ``warm`` on one worker per host, then on the others (they then read the cache)."""
    workers = client.scheduler_info(n_workers=-1)["workers"]
    first_per_host: dict[str, str] = {}
    for address, info in sorted(workers.items()):
        first_per_host.setdefault(info.get("host", address), address)
    leaders = sorted(first_per_host.values())
    others = sorted(set(workers) - set(leaders))
    for group in (leaders, others):
        futures = [
            client.submit(warm, key=f"parallelgrasp-warm-{address}", workers=[address], pure=False)
            for address in group
        ]
        client.gather(futures)


@contextlib.contextmanager
def local_cluster(workers: int | None = None) -> Iterator[object]:
    """A LocalCluster of single-thread worker processes bound to 127.0.0.1, closed on exit.

    Args:
        workers: worker processes (default: one per usable CPU).

    Raises:
        InvalidInput: fewer than one worker.
    """
    import dask
    from distributed import LocalCluster

    count = worker_count() if workers is None else int(workers)
    if count < 1:
        raise InvalidInput("--workers", f"need at least 1 worker, got {count}")
    # NUMBA_NUM_THREADS sizes numba's pool in each worker process to its one thread.
    env = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    # lifeline: every worker, restarted ones too, is killed by the kernel when this process
    # ends, even by SIGKILL while the workers are still starting
    with lifeline(), dask.config.set({KEEP_MALLOC_TRIM: None}):  # read by the nannies
        cluster = LocalCluster(
            n_workers=count,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0" if has_bokeh() else None,
            env=env,
            silence_logs=logging.ERROR,
        )
        try:
            yield cluster
        finally:
            cluster.close()


@contextlib.contextmanager
def dask_client(
    scheduler: str | None, workers: int | None, warm
) -> Iterator[tuple[object, ClusterInfo]]:
    """A client of a LocalCluster (``scheduler`` None) or of the cluster at ``scheduler``.

    Args:
        scheduler: ``tcp://host:8786`` of an existing cluster, or None for a
            :func:`local_cluster`.
        workers: worker processes of the LocalCluster (default: one per usable CPU).
        warm: a no-argument callable that runs a tiny evaluation; it is run on the workers
            before any work (see the module's docstring).

    Raises:
        InvalidInput: the scheduler cannot be reached or has no workers; a bad worker count.
    """
    from distributed import Client

    if scheduler is None:
        with local_cluster(workers) as cluster, Client(cluster) as client:
            # the cache is warm: the workers only import and load it, all at once
            _warm_all(client, warm)
            count = len(cluster.workers)
            info = ClusterInfo(cluster.scheduler_address, count, count, "", True)
            yield client, _with_dashboard(info, client)
        return
    if workers is not None:
        raise InvalidInput("--workers", "sizes a LocalCluster; an existing cluster has its own")
    try:  # synthesize probed the address first (probe_scheduler): this is a Dask scheduler
        client = Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError, MemoryError) as e:
        raise InvalidInput("--scheduler", f"cannot reach a Dask scheduler at {scheduler}") from e
    try:
        workers_info = client.scheduler_info(n_workers=-1)["workers"]
        if not workers_info:
            raise InvalidInput("--scheduler", f"the cluster at {scheduler} has no workers")
        threads = sum(int(w.get("nthreads", 1)) for w in workers_info.values())
        info = ClusterInfo(scheduler, len(workers_info), threads, "", False)
        _warm_remote(client, warm)
        yield client, _with_dashboard(info, client)
    finally:
        client.close()


def _with_dashboard(info: ClusterInfo, client) -> ClusterInfo:
    return ClusterInfo(
        info.scheduler, info.workers, info.threads, _dashboard(client, info.local), info.local
    )
