"""The headless-browser helper: a stalled Chromium is stopped and tried again, then refused."""

from __future__ import annotations

import os
import stat

import pytest

from parallelgrasp.viewer import chromium
from parallelgrasp.viewer.chromium import BrowserError, page_dom

# Stands in for Chromium: each run leaves a mark so the test can count them, then either
# never answers on the DevTools pipe or ends at once.
FAKE = """#!/bin/sh
echo run >> "{marks}"
{behaviour}
"""


def fake_browser(tmp_path, monkeypatch, behaviour: str):
    marks = tmp_path / "marks"
    script = tmp_path / "bin" / "chromium"
    script.parent.mkdir()
    script.write_text(FAKE.format(marks=marks, behaviour=behaviour))
    script.chmod(script.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", f"{script.parent}:{os.environ['PATH']}")
    return marks


def test_a_browser_that_never_answers_is_tried_again_then_one_clear_error(tmp_path, monkeypatch):
    marks = fake_browser(tmp_path, monkeypatch, "exec sleep 30")
    with pytest.raises(BrowserError, match=f"did not answer in time .1 s, {chromium.ATTEMPTS}"):
        page_dom(tmp_path / "page.html", timeout=1.0)
    assert len(marks.read_text().splitlines()) == chromium.ATTEMPTS


def test_a_browser_that_ends_early_is_one_clear_error_with_its_own_words(tmp_path, monkeypatch):
    marks = fake_browser(tmp_path, monkeypatch, "echo 'no display here' >&2; exit 1")
    with pytest.raises(BrowserError, match="Chromium ended early: no display here"):
        page_dom(tmp_path / "page.html", timeout=5.0)
    assert len(marks.read_text().splitlines()) == 1
