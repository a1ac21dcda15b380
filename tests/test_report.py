"""The reproduce job: every number computed in the run, report and results agree."""

import json
import re

import numpy as np
import pytest

from parallelgrasp import (
    Load,
    hand_design,
    inverse_kinematics,
    load_hand,
    make_slice,
    map_workspace,
)
from parallelgrasp.cli import main
from parallelgrasp.kinematics import rotation_matrices
from parallelgrasp.report import PAPER, PAPER_DESIGNS, collapse_rows
from parallelgrasp.screws import screw_jacobian
from parallelgrasp.statics import solve_statics
from parallelgrasp.workspace import grid_neighbours

from .builders import paper_hand

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--out", str(out), "--quick"]) == 0
    return out


def test_report_and_results_agree(quick_run):
    results = json.loads((quick_run / "results.json").read_text())
    report = (quick_run / "report.md").read_text()
    rows = collapse_rows(results["comparison"])
    assert len(rows) >= 8
    for row in rows:
        line = next(
            line
            for line in report.splitlines()
            if line.startswith(
                f"| {row['quantity']} | {row['kinematic_workspace']} | {row['load']} |"
            )
        )
        assert f"| {row['ours']:.2f} |" in line
        if row["paper"] is not None:
            assert f"| {row['paper']:.2f} |" in line
            assert f"{row['ours'] - row['paper']:+.2f}" in line
    for row in results["actuation_comparison"]:
        assert f"| {row['underactuated_percent']:.2f} | {row['full_percent']:.2f} |" in report


def independent_position_map(resolution, designs):
    """Kinematic and feasible counts of the position slice by another path than the map's.

    The report's maps use the closed-form IK (eqs. 9-11), the closed-form screws (eq. 12) and
    the square solver (eq. 6); here the numeric IK on Pinocchio's frames, Pinocchio's frame
    Jacobians and the conic solver (a QR null-space solve and the cone test), pose by pose of
    the same grid. Returns the kinematic count and ``{design: feasible count}``.
    """
    hand = paper_hand()
    grid = make_slice(hand, "position", resolution)
    positions = grid.poses[:, :3]
    rotations = rotation_matrices(*grid.poses[:, 3:].T)
    ik = inverse_kinematics(
        hand, positions, rotations, method="pinocchio", joint_limits=False,
        neighbours=grid_neighbours(grid.grid_shape),  # warm starts: only the speed changes
    )  # fmt: skip
    reached = ik.reachable
    angles = ik.joint_angles[reached]
    screws, _ = screw_jacobian(hand, angles, "pinocchio")
    load = Load(np.array([0, 0, -1.0, 0, 0, 0]), "palm")
    feasible = {}
    for name in designs:
        result = solve_statics(
            hand, angles, screws, positions[reached], ik.contact_points[reached],
            hand_design(hand, PAPER_DESIGNS[name]), load, solver="conic",
        )  # fmt: skip
        feasible[name] = int(result.feasible.sum())
    return int(reached.sum()), feasible


def test_our_numbers_match_an_independent_map(quick_run):
    results = json.loads((quick_run / "results.json").read_text())
    kinematic, feasible = independent_position_map(
        results["resolution"]["position"], ("eq14", "eq16")
    )
    summaries = results["workspace"]["position"]["real"]["palm"]
    assert kinematic > 1000 and feasible["eq16"] > 500  # 5446 and 1732 of 25^3 poses
    for name in ("eq14", "eq16"):
        assert summaries[name]["kinematic_count"] == kinematic, name
        assert summaries[name]["feasible_count"] == feasible[name], name
    gain = next(
        row
        for row in results["comparison"]
        if row["quantity"].startswith("gain of eq. (16)")
        and row["kinematic_workspace"].startswith("real IK (")
        and row["load"].startswith("moment")
    )
    assert gain["ours"] == pytest.approx(100 * (feasible["eq16"] / feasible["eq14"] - 1))
    assert gain["paper"] == PAPER["position_gain_eq16"]


def test_figures_are_valid_pngs(quick_run):
    results = json.loads((quick_run / "results.json").read_text())
    assert len(results["figures"]) == 4
    for name in results["figures"]:
        data = (quick_run / name).read_bytes()
        assert data.startswith(PNG_SIGNATURE) and len(data) > 20_000
        width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
        assert width > 600 and height > 300
        assert f"![{name}]({name})" in (quick_run / "report.md").read_text()


def test_unwritable_output_is_one_line_and_exit_2(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["reproduce", "--out", str(blocker / "out"), "--quick"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(r"cannot write", err[0])


def test_existing_report_survives_a_failed_run(tmp_path, monkeypatch, capsys):
    (tmp_path / "report.md").write_text("previous report\n")
    from parallelgrasp.report import job  # where the job looks the figure writer up

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(job, "write_figures", broken)
    assert main(["reproduce", "--out", str(tmp_path), "--quick"]) == 2
    assert (tmp_path / "report.md").read_text() == "previous report\n"
    assert not any(p.name.startswith(".reproduce-") for p in tmp_path.iterdir())


def test_the_robustness_section_answers_with_numbers(quick_run):
    results = json.loads((quick_run / "results.json").read_text())
    robust = results["robustness"]
    assert {row["index"] for row in robust["prediction"]} >= {"abs_det_ja", "epsilon_l1",
                                                              "cone_jacobian"}  # fmt: skip
    for row in robust["maps"]:  # the robust set is inside the nominal one
        assert row["robust_percent"] <= row["nominal_percent"]
    for row in robust["prediction"]:
        assert row["auc_feasible"] is None or 0.0 <= row["auc_feasible"] <= 1.0
    assert (quick_run / "fig_robust_margin.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "Any possible external force" in (quick_run / "report.md").read_text()


def test_the_literature_section_is_computed_and_reported(quick_run):
    from parallelgrasp.model import load_hand
    from parallelgrasp.synthesis.literature import study

    results = json.loads((quick_run / "results.json").read_text())
    literature = results["synthesis_literature"]
    rows = literature["rows"]
    assert {(r["slice"], r["claim"]) for r in rows} == {
        (s, c) for s in ("orientation", "position") for c in ("palm", "links")}  # fmt: skip
    report = (quick_run / "report.md").read_text()
    assert "## Dimensional synthesis against the literature" in report
    assert "**Where we agree and where not.**" in report
    for row in (r for r in rows if r["claim"] == "palm"):
        line = f"| {row['slice']} | {row['object_diameter']:.3g} | {row['predicted']:.3g} | "
        assert line in report
    data = (quick_run / literature["figure"]).read_bytes()
    assert data.startswith(PNG_SIGNATURE) and len(data) > 20_000
    assert f"]({literature['figure']})" in report
    assert not (quick_run / ".synthesis").exists()  # the sweeps' stores are not published
    # the position palm row again, each palm mapped alone with the workspace functions
    row = next(r for r in rows if r["claim"] == "palm" and r["slice"] == "position")
    counts = []
    for palm in row["palms"]:
        if palm <= row["object_diameter"]:
            counts.append(-1)  # the model refuses it
            continue
        parameters = {"palm_diameter": repr(palm), "object_diameter": repr(row["object_diameter"])}
        hand = load_hand(None, parameters)
        box = make_slice(hand, "position", literature["plan"]["resolution"]["position"],
                         box=study.POSITION_BOX)  # fmt: skip
        counts.append(map_workspace(hand, box, hand_design(hand, {})).kinematic_count)
    best = row["palms"][int(np.argmax(counts))]  # first of a plateau
    assert row["kinematic_count_best_at"] == best
    assert row["kinematic_count_largest"] == max(counts)
    assert row["predicted"] == pytest.approx(row["object_diameter"] + literature["finger_length"])


def test_the_pads_section_is_the_statics_command_with_and_without_pads(quick_run, capsys):
    results = json.loads((quick_run / "results.json").read_text())
    rows = {row["quantity"]: row for row in results["pads"]}
    home = [str(v) for v in load_hand("allegro").home_pose]
    assert main(["statics", "--model", "allegro", "--pose", *home, "--json"]) == 0
    command = json.loads(capsys.readouterr().out)
    # the report's real contacts are the statics command's answer at the home grasp
    torque = rows["largest actuation torque (magnitude) [N m]"]
    np.testing.assert_allclose(torque["real_contacts"],
                               np.abs(command["actuation_torques"]).max(), rtol=1e-9)  # fmt: skip
    np.testing.assert_allclose(rows["smallest normal force [N]"]["real_contacts"],
                               min(command["normal_forces"]), rtol=1e-9)  # fmt: skip
    for row in rows.values():  # the pads change the grasp, and the change is the one printed
        assert row["pad_centres"] != row["real_contacts"]
        expected = 100 * (row["real_contacts"] - row["pad_centres"]) / row["pad_centres"]
        assert row["change_percent"] == pytest.approx(expected)
    assert "Fingertip pads" in (quick_run / "report.md").read_text()
