"""The documentation site builds (warnings are errors), offline, with every public name in it."""

import os
import re
import subprocess
import sys
from pathlib import Path

import mkdocs  # noqa: F401  (the test extra's: without it this file fails, never skips)
import pytest

import parallelgrasp

from .public_api import public_faces

ROOT = Path(__file__).resolve().parents[1]
REMOTE = re.compile(r'<(?:script|link|img|iframe)\b[^>]*\b(?:src|href)="(?:https?:)?//', re.I)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    target = tmp_path_factory.mktemp("site")
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(target)],
        cwd=ROOT,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-4000:]
    return target


def test_every_public_name_has_an_entry_in_the_api_reference(site):
    faces = {face: names for face, names in public_faces().items() if face != "parallelgrasp"}
    assert {"parallelgrasp.statics", "parallelgrasp.viewer", "parallelgrasp.screws"} <= set(faces)
    missing = []
    for face, names in faces.items():
        page = (site / "api" / f"{face}.html").read_text(encoding="utf-8")
        missing += [f"{face}.{n}" for n in names if f'id="{face}.{n}"' not in page]
    assert not missing, f"no entry in the API reference for {missing}"


def test_the_top_level_names_link_to_their_entries(site):
    page = (site / "api" / "parallelgrasp.html").read_text(encoding="utf-8")
    for name in parallelgrasp.__all__:
        link = re.search(rf'href="(parallelgrasp\.[a-z_.]+)\.html#(\1\.{name})"', page)
        assert link is not None, name
        target = (site / "api" / f"{link[1]}.html").read_text(encoding="utf-8")
        assert f'id="{link[2]}"' in target


def test_every_page_of_docs_is_built(site):
    for page in (ROOT / "docs").glob("*.md"):
        assert (site / page.with_suffix(".html").name).is_file(), page.name
    assert (site / "tutorial.html").is_file() and (site / "index.html").is_file()


def test_the_site_loads_nothing_from_the_network(site):
    pages = list(site.rglob("*.html"))
    assert len(pages) > 20
    remote = [p.name for p in pages if REMOTE.search(p.read_text(encoding="utf-8"))]
    assert not remote, f"pages loading a script, style or image over the network: {remote}"


def test_formulas_are_rendered_at_build_time(site):
    model = (site / "model.html").read_text(encoding="utf-8")
    assert model.count("<math") >= 10 and 'display="block"' in model
    leftover = [
        p.name for p in site.rglob("*.html") if 'class="arithmatex"' in p.read_text("utf-8")
    ]
    assert not leftover


def test_the_readme_is_short_and_links_to_the_docs():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 150
    linked = set(re.findall(r"\]\(docs/([a-z-]+\.md)\)", readme))
    pages = {p.name for p in (ROOT / "docs").glob("*.md")}
    assert pages <= linked, f"pages the README does not link: {sorted(pages - linked)}"
    assert "make run" in readme and "make test" in readme and "make docs" in readme
