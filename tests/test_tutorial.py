"""The tutorial notebook runs (with nbmake's runner), fast, and its output holds the viewer."""

import base64
import html
import re
import time
from pathlib import Path

import pytest
import umsgpack
from nbmake import nb_run as nbmake_run  # the test extra's: without it this file fails

from .test_docs_site import REMOTE

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "tutorial.ipynb"
TIME_BUDGET = 120.0  # [s] the whole notebook, kernel start included
SRCDOC = re.compile(r'<iframe srcdoc="([^"]*)"')
COMMANDS = re.compile(r"var commands = \[(.*?)\];", re.S)


@pytest.fixture(scope="module")
def executed():
    started = time.perf_counter()
    result = nbmake_run.NotebookRun(NOTEBOOK, default_timeout=int(TIME_BUDGET)).execute()
    seconds = time.perf_counter() - started
    assert result.error is None, result.error.trace if result.error else ""
    return result.nb, seconds


def outputs(notebook, kind):
    return [
        output["data"][kind]
        for cell in notebook.cells
        if cell.cell_type == "code"
        for output in cell.outputs
        if kind in output.get("data", {})
    ]


def test_the_tutorial_runs_within_its_time_budget(executed):
    notebook, seconds = executed
    assert seconds < TIME_BUDGET
    text = "".join(
        output.get("text", "") for cell in notebook.cells if cell.cell_type == "code"
        for output in cell.outputs
    )
    closed_form = re.search(r"max \|Pinocchio - closed form\| = ([0-9.e+-]+)", text)
    assert closed_form is not None and float(closed_form[1]) < 1e-9


def test_the_tutorial_draws_the_workspace_figure(executed):
    notebook, _ = executed
    pngs = outputs(notebook, "image/png")
    assert pngs and base64.b64decode(pngs[0]).startswith(b"\x89PNG")


def test_the_executed_tutorial_holds_the_viewer_page_with_its_panel(executed):
    notebook, _ = executed
    frames = [m for page in outputs(notebook, "text/html") for m in SRCDOC.findall(page)]
    assert len(frames) == 1
    page = html.unescape(frames[0])
    assert page.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in page
    listed = COMMANDS.search(page)[1]
    commands = [umsgpack.unpackb(base64.b64decode(c)) for c in re.findall(r'"([^"]+)"', listed)]
    kinds = {command["type"] for command in commands}
    assert {"set_object", "set_transform", "set_animation", "set_control"} <= kinds
    control = next(command for command in commands if command["type"] == "set_control")
    assert "orientation slice" in control["callback"] and "pg-ok" in control["callback"]
    # no server, no network: nothing loads from another host (the SVG namespace is a name)
    assert not REMOTE.search(page)
    assert not re.search(r"https?://(?!www\.w3\.org)", page)
