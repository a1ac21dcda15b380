"""Screenshots of a viewer page with headless Chromium (software WebGL, no network)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
from pathlib import Path

from ..errors import ParallelGraspError

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
WINDOW_SIZE = (1280, 800)
VIRTUAL_TIME_MS = 10000  # page time Chromium lets pass before the shot (scripts, WebGL frames)
TIMEOUT = 90.0  # [s] wall time for one screenshot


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
        f"--virtual-time-budget={VIRTUAL_TIME_MS}",
    ]


def _run(command: list[str], timeout: float) -> tuple[int, bytes, bytes]:
    # its own process group: Chromium's helper processes are stopped with it on a timeout
    process = subprocess.Popen(
        command,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        output, errors = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired as e:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        raise BrowserError(f"Chromium took longer than {timeout:g} s") from e
    return process.returncode, output, errors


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
) -> str:
    """The page's DOM as HTML after its scripts ran (headless Chromium's ``--dump-dom``)."""
    browser = _browser()
    with tempfile.TemporaryDirectory(prefix="parallelgrasp-chromium-") as profile:
        command = [*_chromium_command(browser, profile, size), "--dump-dom", _url(page, frame)]
        status, output, errors = _run(command, timeout)
    if status != 0:
        tail = errors.decode(errors="replace").strip().splitlines()[-3:]
        raise BrowserError(f"Chromium failed (status {status}): {' | '.join(tail)}")
    return output.decode(errors="replace")


def screenshot(
    page: str | os.PathLike[str],
    png: str | os.PathLike[str],
    size: tuple[int, int] = WINDOW_SIZE,
    frame: int | None = None,
    timeout: float = TIMEOUT,
) -> Path:
    """Render a page (URL or HTML file) in headless Chromium and save a PNG.

    Args:
        page: ``http://127.0.0.1:PORT/static/`` or a path to an exported ``.html`` file.
        png: the image to write.
        size: window width and height [px].
        frame: open the page at this configuration (the ``#frame=K`` address suffix).
        timeout: wall-time limit [s].

    Raises:
        BrowserError: Chromium is missing, fails, or writes no image.
    """
    browser = _browser()
    target = Path(png).resolve()
    target.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="parallelgrasp-chromium-") as profile:
        command = [*_chromium_command(browser, profile, size), f"--screenshot={target}"]
        status, _, errors = _run([*command, _url(page, frame)], timeout)
    if not target.is_file():
        tail = errors.decode(errors="replace").strip().splitlines()[-3:]
        raise BrowserError(f"Chromium wrote no image (status {status}): {' | '.join(tail)}")
    return target
