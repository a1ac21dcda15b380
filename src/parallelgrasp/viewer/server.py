"""The meshcat server of the grasp viewer, bound to the loopback interface only.

meshcat-python's own server (``meshcat.servers.zmqserver``) listens for browsers on every
network interface. This module runs the same bridge (ZeroMQ commands in, WebSocket scene out)
with its web server bound to ``127.0.0.1``, its ZeroMQ socket on a private IPC path (or
loopback TCP where IPC is missing), replay of ``set_control`` commands to late browsers, and
a watch on the parent process so that it never outlives it.

Run as ``python -m parallelgrasp.viewer.server --port N --zmq-url URL --parent-pid PID``; it
prints ``zmq_url=...`` and ``web_url=...`` and serves until stopped. :class:`ViewerServer`
starts it and stops it by its process id.
"""

from __future__ import annotations

import argparse
import errno
import os
import selectors
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

from ..errors import ParallelGraspError
from ..files import owned_prefix, remove_leftovers

LOOPBACK = "127.0.0.1"
VIEWER_TEMP_PREFIX = "parallelgrasp-viewer-"  # + pid: the folder of the socket and the log
DEFAULT_PORT = 7000
PORT_ATTEMPTS = 100  # ports tried upward from the requested one before giving up
START_TIMEOUT = 30.0  # [s] for the server to report its URLs (imports take ~2 s)
STOP_TIMEOUT = 5.0  # [s] after SIGTERM before SIGKILL
PARENT_POLL_MS = 500


class ViewerServerError(ParallelGraspError):
    """The viewer's server could not start (every port busy, a crash at start-up)."""

    def __init__(self, detail: str) -> None:
        self.detail = detail
        super().__init__(f"viewer server: {detail}")


# ---------------------------------------------------------------------------------------------
# server side (runs in the subprocess)


def _bridge_class():
    """The loopback bridge, built lazily: tornado and zmq are imported in the server only."""
    import zmq
    from meshcat.servers.tree import SceneTree
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    from .window import CONTROL_COMMANDS, page_html, scene_messages

    class LoopbackBridge(ZMQWebSocketBridge):
        """meshcat's bridge with the web server on ``127.0.0.1`` and ``set_control`` stored."""

        def __init__(self, zmq_url: str, port: int) -> None:  # replaces the base constructor
            import tornado.ioloop

            self.host = LOOPBACK
            self.websocket_pool = set()
            self.controls: dict[str, bytes] = {}
            self.tree = SceneTree()
            self.app = self.make_app()
            self.ioloop = tornado.ioloop.IOLoop.current()
            self.zmq_socket, self.zmq_stream, self.zmq_url = self.setup_zmq(zmq_url)
            if self.zmq_url.endswith(":*"):  # loopback TCP on a port chosen by the system
                self.zmq_url = self.zmq_socket.getsockopt(zmq.LAST_ENDPOINT).decode()
            self.fileserver_port = self._listen(port)
            self.web_url = f"http://{LOOPBACK}:{self.fileserver_port}/static/"

        def _listen(self, port: int) -> int:
            for candidate in range(port, min(port + PORT_ATTEMPTS, 65536)):
                try:
                    self.app.listen(candidate, address=LOOPBACK)
                except OSError as e:
                    if e.errno not in (errno.EADDRINUSE, errno.EACCES):
                        raise
                    continue
                return candidate
            raise OSError(errno.EADDRINUSE, f"ports {port}..{candidate} are all busy")

        def handle_zmq(self, frames) -> None:
            command = frames[0].decode("utf-8")
            if command in CONTROL_COMMANDS:
                name = frames[1].decode("utf-8")
                if command == "set_control":
                    self.controls[name] = frames[2]
                else:
                    self.controls.pop(name, None)
                self.forward_to_websockets(frames)
                self.zmq_socket.send(b"ok")
            elif command == "get_scene":
                html = page_html(scene_messages(self.tree, self.controls.values()))
                self.zmq_socket.send(html.encode("utf-8"))
            elif command == "delete" and frames[1].decode("utf-8").strip("/") == "":
                self.tree = SceneTree()
                self.controls.clear()
                self.forward_to_websockets(frames)
                self.zmq_socket.send(b"ok")
            else:
                super().handle_zmq(frames)

        def send_scene(self, websocket) -> None:
            for message in scene_messages(self.tree, self.controls.values()):
                websocket.write_message(message, binary=True)

    return LoopbackBridge


def serve(port: int, zmq_url: str, parent_pid: int | None) -> None:
    """Run the bridge until SIGTERM/SIGINT or until the parent process is gone."""
    import tornado.ioloop

    bridge = _bridge_class()(zmq_url, port)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    # The parent stops reading after the URLs; later prints must not hit a closed pipe.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.close(devnull)
    sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - lives as long as the process

    loop = tornado.ioloop.IOLoop.current()

    def stop(*_args) -> None:
        loop.add_callback_from_signal(loop.stop)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    if parent_pid is not None:

        def check_parent() -> None:
            if os.getppid() != parent_pid:  # re-parented: the viewer died without stopping us
                loop.stop()

        tornado.ioloop.PeriodicCallback(check_parent, PARENT_POLL_MS).start()
    loop.start()
    if zmq_url.startswith("ipc://"):
        Path(zmq_url[len("ipc://") :]).unlink(missing_ok=True)


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of the server subprocess."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help="first web port to try")
    parser.add_argument("--zmq-url", required=True, help="ipc://PATH or tcp://127.0.0.1:*")
    parser.add_argument("--parent-pid", type=int, help="exit when this process is gone")
    args = parser.parse_args(argv)
    serve(args.port, args.zmq_url, args.parent_pid)


# ---------------------------------------------------------------------------------------------
# client side


def _zmq_has_ipc() -> bool:
    import zmq

    return bool(zmq.has("ipc"))


class ViewerServer:
    """The server subprocess: started on construction, stopped by :meth:`stop` (by its pid).

    Attributes:
        pid: process id of the server.
        web_url: the page, ``http://127.0.0.1:PORT/static/``.
        zmq_url: where the viewer sends its commands.
        port: the web port actually bound (the next free one when the requested is busy).
    """

    def __init__(self, port: int = DEFAULT_PORT, timeout: float = START_TIMEOUT) -> None:
        if not 0 < int(port) < 65536:
            raise ViewerServerError(f"port must be in 1..65535, got {port}")
        # mode 0700; named by our pid so that a later viewer removes it if we are killed
        remove_leftovers(tempfile.gettempdir(), VIEWER_TEMP_PREFIX)
        self._directory = tempfile.mkdtemp(prefix=owned_prefix(VIEWER_TEMP_PREFIX))
        if _zmq_has_ipc():
            zmq_url = f"ipc://{self._directory}/meshcat.sock"
        else:
            zmq_url = f"tcp://{LOOPBACK}:*"
        log_path = Path(self._directory) / "server.log"
        self._log = open(log_path, "wb")  # noqa: SIM115 - closed in stop()
        package_root = str(Path(__file__).resolve().parents[2])
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(
            p for p in (package_root, env.get("PYTHONPATH", "")) if p
        )
        command = [
            sys.executable,
            "-u",
            "-m",
            "parallelgrasp.viewer.server",
            "--port",
            str(int(port)),
            "--zmq-url",
            zmq_url,
            "--parent-pid",
            str(os.getpid()),
        ]
        # A session of its own: a Ctrl-C in the terminal reaches the viewer, which then stops
        # the server itself, in order.
        self._process = subprocess.Popen(
            command,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=self._log,
            env=env,
            start_new_session=True,
        )
        self.pid = self._process.pid
        try:
            urls = self._read_urls(timeout)
        except BaseException:
            self.stop()
            raise
        self.zmq_url = urls["zmq_url"]
        self.web_url = urls["web_url"]
        self.port = int(self.web_url.rsplit(":", 1)[1].split("/")[0])

    def _read_urls(self, timeout: float) -> dict[str, str]:
        urls: dict[str, str] = {}
        stream = self._process.stdout
        deadline = time.monotonic() + timeout
        with selectors.DefaultSelector() as selector:
            selector.register(stream, selectors.EVENT_READ)
            buffer = b""
            while len(urls) < 2:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise ViewerServerError(f"no answer within {timeout:g} s")
                if not selector.select(remaining):
                    continue
                chunk = os.read(stream.fileno(), 4096)
                if not chunk:
                    self._process.wait(STOP_TIMEOUT)
                    raise ViewerServerError(
                        f"exited with status {self._process.returncode}: {self._log_tail()}"
                    )
                buffer += chunk
                *lines, buffer = buffer.split(b"\n")
                for line in lines:
                    key, sep, value = line.decode(errors="replace").strip().partition("=")
                    if sep and key in ("zmq_url", "web_url"):
                        urls[key] = value
        stream.close()
        return urls

    def _log_tail(self) -> str:
        self._log.flush()
        text = (Path(self._directory) / "server.log").read_text(errors="replace")
        lines = [line for line in text.splitlines() if line.strip()]
        return lines[-1] if lines else "no message"

    @property
    def running(self) -> bool:
        """True while the server process is alive."""
        return self._process.poll() is None

    def stop(self) -> None:
        """Stop the server by its pid (SIGTERM, then SIGKILL), reap it, remove its files."""
        if self._process.poll() is None:
            try:
                os.kill(self.pid, signal.SIGTERM)
                self._process.wait(STOP_TIMEOUT)
            except subprocess.TimeoutExpired:
                os.kill(self.pid, signal.SIGKILL)
                self._process.wait()
            except ProcessLookupError:
                pass
        self._process.wait()
        if self._process.stdout is not None and not self._process.stdout.closed:
            self._process.stdout.close()
        if not self._log.closed:
            self._log.close()
        shutil.rmtree(self._directory, ignore_errors=True)


if __name__ == "__main__":
    main()
