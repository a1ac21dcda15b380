"""What a test needs from the machine: a skip on a developer's machine, a failure in CI.

``.ci/run`` sets :data:`REQUIRE_BROWSER`; there a browser test without Chromium fails instead of
skipping, so a CI run cannot pass with the browser tests unrun.
"""

from __future__ import annotations

import functools
import os

import pytest

from parallelgrasp.viewer import find_chromium

REQUIRE_BROWSER = "PARALLELGRASP_REQUIRE_BROWSER"
MISSING_BROWSER = (
    "headless Chromium is not installed (Debian: apt-get install chromium); "
    "the browser tests render the page with it"
)


def browser_required() -> bool:
    """True where the environment (CI) demands that the browser tests run."""
    return os.environ.get(REQUIRE_BROWSER, "") not in ("", "0")


def needs_chromium(test):
    """Run ``test`` where Chromium is on PATH; else skip it, or fail it where CI requires it."""
    if find_chromium() is not None:
        return test
    if not browser_required():
        reason = f"{MISSING_BROWSER} (with {REQUIRE_BROWSER}=1, as in CI, this fails)"
        return pytest.mark.skip(reason=reason)(test)

    @functools.wraps(test)
    def missing(*args, **kwargs):
        pytest.fail(f"{REQUIRE_BROWSER}=1 but {MISSING_BROWSER}", pytrace=False)

    return missing
