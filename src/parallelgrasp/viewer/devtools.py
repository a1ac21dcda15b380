"""A headless Chromium driven over the DevTools protocol on a pipe (no port, no network).

Chromium's ``--remote-debugging-pipe`` reads protocol commands on file descriptor 3 and
writes replies and events on 4, each message JSON ended by a NUL byte. Driving the page
this way waits for what the page itself says (a script's condition), in real time, where
``--virtual-time-budget`` waits for a virtual clock that intermittently never runs out.
"""

from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import tempfile
import time
from typing import Any

from ..errors import ParallelGraspError

POLL_INTERVAL = 0.05  # [s] between two evaluations of a page's readiness condition


class Stalled(ParallelGraspError):
    """Chromium did not answer, or the page not get ready, before the deadline."""


class DevToolsError(ParallelGraspError):
    """Chromium answered a command with an error, or ended early."""


class Chromium:
    """One headless Chromium process and one page in it, until :meth:`close`.

    Args:
        command: the browser executable and its flags (without the pipe flag).
        deadline: ``time.monotonic()`` value after which every wait raises :class:`Stalled`.
    """

    def __init__(self, command: list[str], deadline: float) -> None:
        self.deadline = deadline
        self._buffer = b""
        self._events: list[dict[str, Any]] = []
        self._next_id = 0
        commands_read, self._commands = os.pipe()
        self._replies, replies_write = os.pipe()
        self._log = tempfile.TemporaryFile()
        # bash puts the pipe ends on the descriptors Chromium expects (dash cannot name
        # descriptors above 9); Chromium gets its own process group, stopped as a whole
        script = f'exec "$0" "$@" 3<&{commands_read} 4>&{replies_write}'
        try:
            self._process = subprocess.Popen(
                ["bash", "-c", script, *command, "--remote-debugging-pipe"],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=self._log,
                pass_fds=(commands_read, replies_write),
                start_new_session=True,
            )
        finally:
            os.close(commands_read)
            os.close(replies_write)
        self.session: str | None = None

    def log_tail(self, lines: int = 3) -> str:
        """The last lines Chromium wrote on stderr, joined by `` | ``."""
        self._log.seek(0)
        text = self._log.read().decode(errors="replace").strip().splitlines()
        return " | ".join(text[-lines:])

    def _send(self, method: str, params: dict[str, Any], session: str | None) -> int:
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params}
        if session is not None:
            message["sessionId"] = session
        data = json.dumps(message).encode() + b"\0"
        while data:
            try:
                written = os.write(self._commands, data)
            except BrokenPipeError as e:  # it exited before reading: the same early end
                raise DevToolsError(f"Chromium ended early: {self.log_tail()}") from e
            data = data[written:]
        return self._next_id

    def _receive(self) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise Stalled("Chromium did not answer in time")
            ready, _, _ = select.select([self._replies], [], [], left)
            if not ready:
                continue
            chunk = os.read(self._replies, 1 << 16)
            if not chunk:
                raise DevToolsError(f"Chromium ended early: {self.log_tail()}")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method: str, params: dict[str, Any] | None = None, page: bool = True) -> Any:
        """Send one command (to the page's session unless ``page`` is false), return its result."""
        wanted = self._send(method, params or {}, self.session if page else None)
        while True:
            message = self._receive()
            if message.get("id") != wanted:
                self._events.append(message)
                continue
            if "error" in message:
                raise DevToolsError(f"{method}: {message['error'].get('message', message)}")
            return message.get("result", {})

    def wait_event(self, method: str) -> dict[str, Any]:
        """The first event named ``method`` (already received or still to come)."""
        for k, event in enumerate(self._events):
            if event.get("method") == method:
                return self._events.pop(k)
        while True:
            message = self._receive()
            if message.get("method") == method:
                return message
            self._events.append(message)

    def open(self, url: str, size: tuple[int, int]) -> None:
        """A page of ``size`` pixels showing ``url``, once its load event has fired."""
        target = self.call("Target.createTarget", {"url": "about:blank"}, page=False)
        attached = self.call(
            "Target.attachToTarget", {"targetId": target["targetId"], "flatten": True}, page=False
        )
        self.session = attached["sessionId"]
        self.call("Page.enable")
        self.call(
            "Emulation.setDeviceMetricsOverride",
            {"width": size[0], "height": size[1], "deviceScaleFactor": 1, "mobile": False},
        )
        self.call("Page.navigate", {"url": url})
        self.wait_event("Page.loadEventFired")

    def evaluate(self, expression: str, await_promise: bool = False) -> Any:
        """The value of a JavaScript expression in the page."""
        result = self.call(
            "Runtime.evaluate",
            {"expression": expression, "returnByValue": True, "awaitPromise": await_promise},
        )
        if "exceptionDetails" in result:
            detail = result["exceptionDetails"].get("exception", {}).get("description")
            raise DevToolsError(f"the page's script failed: {detail or result['exceptionDetails']}")
        return result.get("result", {}).get("value")

    def wait_until(self, condition: str, what: str) -> None:
        """Poll a JavaScript condition until it is true; :class:`Stalled` names ``what``."""
        while not self.evaluate(f"Boolean({condition})"):
            if time.monotonic() + POLL_INTERVAL > self.deadline:
                raise Stalled(f"the page did not {what} in time")
            time.sleep(POLL_INTERVAL)

    def close(self) -> None:
        """Stop Chromium and its helper processes, close the pipes."""
        try:
            os.killpg(self._process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self._process.wait()
        os.close(self._commands)
        os.close(self._replies)
        self._log.close()

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
