"""The headless-browser helper: a stalled Chromium is stopped and tried again, then refused."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from parallelgrasp.viewer import chromium
from parallelgrasp.viewer.chromium import BrowserError, page_dom

from . import needs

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


def test_a_missing_browser_skips_locally_and_fails_where_ci_requires_it(monkeypatch):
    monkeypatch.setattr(needs, "find_chromium", lambda: None)

    def browser_test():
        raise AssertionError("never run without a browser")

    monkeypatch.delenv(needs.REQUIRE_BROWSER, raising=False)
    marks = needs.needs_chromium(browser_test).pytestmark
    assert [m.name for m in marks] == ["skip"]
    assert "apt-get install chromium" in marks[0].kwargs["reason"]
    assert needs.REQUIRE_BROWSER in marks[0].kwargs["reason"]
    monkeypatch.setenv(needs.REQUIRE_BROWSER, "1")
    with pytest.raises(pytest.fail.Exception, match="PARALLELGRASP_REQUIRE_BROWSER=1 but headless"):
        needs.needs_chromium(browser_test)()
    monkeypatch.setattr(needs, "find_chromium", lambda: "/usr/bin/chromium")
    assert needs.needs_chromium(browser_test) is browser_test  # present: the test itself


def test_ci_requires_the_browser_and_fails_without_it():
    script = (Path(__file__).resolve().parents[1] / ".ci" / "run").read_text()
    assert f"export {needs.REQUIRE_BROWSER}=1" in script
    assert "exit 1" in script  # no "the browser tests will skip": a CI run without them fails
