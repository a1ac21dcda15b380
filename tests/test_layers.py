"""The import layers of pyproject.toml's import-linter contracts hold, and would catch a break."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import importlinter  # noqa: F401  # the test extra (pip install -e '.[test]'): fail without it
import pytest

import parallelgrasp

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"
SOURCE = Path(parallelgrasp.__file__).resolve().parents[1]  # the folder holding the package


def lint_imports(source: Path, cwd: Path) -> subprocess.CompletedProcess:
    """``lint-imports`` on the package found in ``source``, with this checkout's contracts."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(source) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run(
        [sys.executable, "-c", "from importlinter.cli import lint_imports_command as c; c()",
         "--no-cache", "--no-logo", str(PYPROJECT)],
        cwd=cwd, env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip


def test_every_contract_is_kept(tmp_path):
    completed = lint_imports(SOURCE, tmp_path)
    assert completed.returncode == 0, completed.stdout + completed.stderr
    assert "9 kept, 0 broken" in completed.stdout


@pytest.mark.parametrize(
    "module, forbidden, message",
    [
        ("jsonio.py", "from . import cli", "parallelgrasp.jsonio is not allowed to import"),
        ("design/grid.py", "from .. import commands", "parallelgrasp.design is not allowed"),
        ("kinematics/numeric.py", "from . import ik", "kinematics.numeric is not allowed"),
        ("kinematics/multistart.py", "from . import numeric", "multistart is not allowed"),
        ("model/hand.py", "from . import build", "parallelgrasp.model.hand is not allowed"),
        ("model/sidecar/spec.py", "from . import check", "sidecar.spec is not allowed"),
        ("statics/problem.py", "from . import conic", "statics.problem is not allowed"),
        ("statics/springs.py", "from .. import workspace", "parallelgrasp.statics is not allowed"),
    ],
)
def test_an_import_from_a_higher_floor_breaks_a_contract(tmp_path, module, forbidden, message):
    copy = tmp_path / "src" / "parallelgrasp"
    shutil.copytree(SOURCE / "parallelgrasp", copy, ignore=shutil.ignore_patterns("__pycache__"))
    with open(copy / module, "a") as stream:
        stream.write(f"\n{forbidden}  # noqa: E402\n")
    completed = lint_imports(copy.parent, tmp_path)
    assert completed.returncode == 1, completed.stdout + completed.stderr
    assert message in " ".join(completed.stdout.split())
