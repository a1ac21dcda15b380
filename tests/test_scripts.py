"""Every example under scripts/ runs to completion (they are the documented use cases)."""

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"

# Arguments that make each example quick and keep its output in the test's temporary folder.
ARGUMENTS = {
    "generate_variants.py": lambda tmp: [str(tmp / "variants")],
    "validate_screws.py": lambda tmp: ["200"],
    "browse_grasps.py": lambda tmp: [str(tmp / "grasps.html")],
    "make_example_meshes.py": lambda tmp: ["--out", str(tmp / "meshes")],
    "synthesis_literature.py": lambda tmp: [
        "--quick",
        "--workers",
        "0",
        "--data",
        str(tmp / "data"),
        "--out",
        str(tmp / "s.md"),
    ],
}


def test_every_script_is_exercised():
    present = {p.name for p in SCRIPTS.glob("*.py")}
    assert present <= set(ARGUMENTS), f"add arguments for {sorted(present - set(ARGUMENTS))}"


@pytest.mark.parametrize("name", sorted(p.name for p in SCRIPTS.glob("*.py")))
def test_script_runs(name, tmp_path):
    completed = subprocess.run(
        [sys.executable, str(SCRIPTS / name), *ARGUMENTS[name](tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert completed.returncode == 0, completed.stderr[-2000:]
    assert completed.stdout.strip(), "an example should say what it did"


def test_generate_variants_writes_loadable_urdfs(tmp_path):
    subprocess.run(
        [sys.executable, str(SCRIPTS / "generate_variants.py"), str(tmp_path)],
        check=True,
        capture_output=True,
        timeout=300,
    )
    from parallelgrasp import load_hand

    files = sorted(tmp_path.glob("*.urdf"))
    assert len(files) == 4
    diameters = {f.stem: load_hand(f).base_points[0, 0] * 2 for f in files}
    assert diameters["wide_palm"] == pytest.approx(2.4)
    assert diameters["paper"] == pytest.approx(2.0)


def test_validate_screws_reports_small_differences(tmp_path):
    out = subprocess.run(
        [sys.executable, str(SCRIPTS / "validate_screws.py"), "100"],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout
    values = [float(line.split("=")[1]) for line in out.splitlines() if "=" in line]
    assert len(values) == 3 and max(values) < 1e-9
