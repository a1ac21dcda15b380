"""Screenshots and DOM of a viewer page with headless Chromium (software WebGL, no network)."""

from __future__ import annotations

import base64
import os
import shutil
import tempfile
import time
from pathlib import Path

from ..errors import ParallelGraspError
from ..files import owned_prefix, remove_leftovers
from .devtools import Chromium, DevToolsError, Stalled

PROFILE_PREFIX = "parallelgrasp-chromium-"  # + pid: a browser profile, removed after use

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
WINDOW_SIZE = (1280, 800)
TIMEOUT = 60.0  # [s] wall time for one attempt (a render takes a few seconds here)
ATTEMPTS = 2  # a Chromium that stalls is stopped and started once more
# A viewer page is ready once its grasp browser holds the scene's data (a served page gets
# it over the websocket after the load event); then two animation frames draw the scene.
PAGE_READY = "window.parallelgraspBrowser !== undefined && window.parallelgraspBrowser.data"
DRAWN = "new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done)))"


class BrowserError(ParallelGraspError):
    """No headless browser, or it failed to take the screenshot."""

    def __init__(self, detail: str) -> None:
        self.detail = detail
        super().__init__(f"screenshot: {detail}")


def find_chromium() -> str | None:
    """Path of a Chromium executable on PATH, or ``None``."""
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def _chromium_command(browser: str, profile: str, size: tuple[int, int]) -> list[str]:
    return [
        browser,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--enable-unsafe-swiftshader",
        "--use-angle=swiftshader",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-extensions",
        "--hide-scrollbars",
        "--mute-audio",
        f"--user-data-dir={profile}",
        f"--window-size={size[0]},{size[1]}",
    ]


def _ready_condition(frame: int | None, until: str | None) -> str:
    condition = PAGE_READY if until is None else f"({until})"
    if frame is not None and until is None:
        condition += f" && window.parallelgraspBrowser.current === {int(frame)}"
    return condition


def _render(
    url: str,
    size: tuple[int, int],
    condition: str,
    timeout: float,
    take: str,
) -> str:
    """Open ``url``, wait for ``condition`` and two drawn frames, return a PNG (base64) or DOM."""
    browser = _browser()
    failure = "no attempt"
    for _ in range(ATTEMPTS):
        remove_leftovers(tempfile.gettempdir(), PROFILE_PREFIX)  # profiles of killed runs
        with tempfile.TemporaryDirectory(prefix=owned_prefix(PROFILE_PREFIX)) as profile:
            command = _chromium_command(browser, profile, size)
            with Chromium(command, time.monotonic() + timeout) as chromium:
                try:
                    chromium.open(url, size)
                    chromium.wait_until(condition, "show its grasps")
                    chromium.evaluate(DRAWN, await_promise=True)
                    if take == "png":
                        return chromium.call("Page.captureScreenshot", {"format": "png"})["data"]
                    return chromium.evaluate("document.documentElement.outerHTML")
                except Stalled as e:
                    failure = f"{e} ({timeout:g} s, {ATTEMPTS} attempts)"
                except DevToolsError as e:
                    raise BrowserError(str(e)) from e
    raise BrowserError(failure)


def _url(page: str | os.PathLike[str], frame: int | None) -> str:
    text = str(page)
    url = text if "://" in text else Path(text).resolve().as_uri()
    if frame is not None:
        url = f"{url.split('#')[0]}#frame={int(frame)}"
    return url


def _browser() -> str:
    browser = find_chromium()
    if browser is None:
        raise BrowserError("Chromium not found (Debian: apt-get install chromium)")
    return browser


def page_dom(
    page: str | os.PathLike[str],
    frame: int | None = None,
    size: tuple[int, int] = WINDOW_SIZE,
    timeout: float = TIMEOUT,
    until: str | None = None,
) -> str:
    """The page's DOM as HTML once it is ready and drawn.

    Args:
        page: a URL or a path to an exported ``.html`` file.
        frame: open the page at this configuration (the ``#frame=K`` address suffix).
        size: window width and height [px].
        timeout: wall-time limit [s] of one attempt (a stalled one is tried again).
        until: a JavaScript condition to wait for instead of the viewer's own readiness.
    """
    condition = _ready_condition(frame, until)
    return _render(_url(page, frame), size, condition, timeout, "dom")


def screenshot(
    page: str | os.PathLike[str],
    png: str | os.PathLike[str],
    size: tuple[int, int] = WINDOW_SIZE,
    frame: int | None = None,
    timeout: float = TIMEOUT,
) -> Path:
    """Render a viewer page (URL or HTML file) in headless Chromium and save a PNG.

    Waits until the page's grasp browser shows its configuration (``frame`` when given),
    then for two drawn animation frames.

    Args:
        page: ``http://127.0.0.1:PORT/static/`` or a path to an exported ``.html`` file.
        png: the image to write.
        size: window width and height [px].
        frame: open the page at this configuration (the ``#frame=K`` address suffix).
        timeout: wall-time limit [s] of one attempt (a stalled one is tried again).

    Raises:
        BrowserError: Chromium is missing, fails, stalls or the page never gets ready.
    """
    target = Path(png).resolve()
    data = _render(_url(page, frame), size, _ready_condition(frame, None), timeout, "png")
    target.write_bytes(base64.b64decode(data))
    return target
