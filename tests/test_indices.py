import functools
import json

import numpy as np
import pytest

from parallelgrasp import (
    InvalidInput,
    hand_design,
    inverse_kinematics,
    make_slice,
    map_workspace,
    screw_jacobian,
    solve_statics,
)
from parallelgrasp.cli import main
from parallelgrasp.indices import (
    INDEX_NAMES,
    REFERENCE_INDEX,
    GraspIndices,
    actuation_jacobian,
    grasp_indices,
    workspace_indices,
)
from parallelgrasp.statics import PointContact, SoftContact, friction_margin

from .builders import paper_hand, random_reachable_poses


@functools.cache
def solved_grasps(count=300, seed=3, ratio=0.8):
    """Random reachable grasps of the paper hand, solved under a design with r != 1."""
    hand = paper_hand()
    positions, rotations = random_reachable_poses(hand, count, seed)
    ik = inverse_kinematics(hand, positions, rotations)
    screws, _ = screw_jacobian(hand, ik.joint_angles, "closed_form")
    design = hand_design(hand, {"K2": 0.4, "K3": 1.7, "delta2": 0.2, "r": ratio})
    statics = solve_statics(
        hand, ik.joint_angles, screws, positions, ik.contact_points, design=design
    )
    return hand, design, positions, screws, statics


def explicit_actuation_jacobian(screws, ratio):
    """J_a^T built column by column as in eq. (6): ($_k1, $_k2 + r $_k3) per finger."""
    columns = []
    for k in range(3):
        columns.append(screws[:, :, 3 * k])
        columns.append(screws[:, :, 3 * k + 1] + ratio * screws[:, :, 3 * k + 2])
    return np.stack(columns, axis=2)


def test_actuation_jacobian_is_the_coupled_screws():
    hand, design, _, screws, _ = solved_grasps()
    ja = actuation_jacobian(solved_grasps()[4])
    assert ja.shape == (len(screws), 6, 6)
    # the same sums in another order: only rounding differs
    assert np.abs(ja - explicit_actuation_jacobian(screws, design.ratio)).max() < 1e-12


def test_determinant_and_singular_values_agree_with_independent_computations():
    hand, design, positions, screws, statics = solved_grasps()
    indices = grasp_indices(statics, positions)
    ja = explicit_actuation_jacobian(screws, design.ratio)
    determinant = np.linalg.det(ja)
    # relative 1e-9: LU and SVD round differently on matrices with entries of order 1
    assert np.allclose(indices.det_ja, determinant, rtol=1e-9, atol=0)
    assert np.allclose(indices.det_ja, statics.det_ja, rtol=1e-9, atol=0)
    eigenvalues = np.linalg.eigvalsh(np.swapaxes(ja, 1, 2) @ ja)  # ascending, sigma^2
    sigma = np.sqrt(eigenvalues)
    assert np.allclose(np.abs(indices.det_ja), sigma.prod(axis=1), rtol=1e-8)
    assert np.allclose(indices.min_singular_value, sigma[:, 0], rtol=1e-7)
    assert np.allclose(indices.condition_number, sigma[:, -1] / sigma[:, 0], rtol=1e-7)
    assert np.allclose(indices.condition_number, np.linalg.cond(ja), rtol=1e-9)
    assert np.array_equal(indices.abs_det_ja, np.abs(indices.det_ja))


def test_torque_indices_and_friction_margin():
    hand, design, positions, _, statics = solved_grasps()
    indices = grasp_indices(statics, positions)
    torques = statics.actuation_torques
    assert np.allclose(indices.mean_actuation_torque, np.abs(torques).sum(axis=1) / 6)
    assert np.array_equal(indices.max_actuation_torque, statics.max_actuation_torque)
    # the margin as the angle between F_k and the inward normal: mu cos(a) - sin(a)
    forces, normals = statics.fingertip_forces, statics.contact_normals
    magnitude = np.linalg.norm(forces, axis=2)
    cosine = np.einsum("nki,nki->nk", forces, normals) / magnitude
    sine = np.linalg.norm(np.cross(forces, normals), axis=2) / magnitude
    expected = (design.friction * cosine - sine).min(axis=1)
    assert np.allclose(indices.friction_margin, expected, atol=1e-12)
    assert np.allclose(indices.friction_margin, statics.friction_margin, atol=1e-12)
    inside = statics.in_friction_cone.all(axis=1)
    clear = np.abs(indices.friction_margin) > 1e-12  # on a cone's boundary either sign is fair
    assert clear.sum() > 0.9 * len(clear)
    assert np.array_equal((indices.friction_margin > 0)[clear], inside[clear])
    assert inside.any() and (~inside).any()  # both signs are exercised


def test_friction_margin_of_known_forces():
    point = PointContact()
    # contact-frame components (f_n, f_t1, f_t2): 45 degrees off the normal; along it
    wrenches = np.array([[[1.0, 0.0, 1.0], [2.0, 0.0, 0.0]]])
    margin = friction_margin(wrenches, point, 0.7)
    assert margin == pytest.approx([(0.7 - 1.0) / np.sqrt(2.0)])
    assert np.isnan(friction_margin(np.zeros((1, 2, 3)), point, 0.7)[0])
    # a soft finger's moment counts as mu m_n / gamma of tangential force
    soft = SoftContact(0.1)
    twisted = np.array([[[1.0, 0.0, 0.0, 0.1], [2.0, 0.0, 0.0, 0.0]]])
    assert friction_margin(twisted, soft, 0.7) == pytest.approx([(0.7 - 0.7) / np.hypot(1, 0.7)])


def test_singular_rows_are_nan_and_left_out_of_the_summary():
    hand, design, positions, screws, statics = solved_grasps()
    broken = screws[:20].copy()
    broken[0, :, 0:3] = np.nan  # a singular finger, as screw_jacobian reports it
    ik = inverse_kinematics(hand, positions[:20], random_reachable_poses(hand, 300, 3)[1][:20])
    resolved = solve_statics(
        hand, ik.joint_angles, broken, positions[:20], statics.contact_points[:20], design=design
    )
    indices = grasp_indices(resolved, positions[:20])
    assert resolved.singular[0]
    for name in INDEX_NAMES:
        assert np.isnan(indices.values(name)[0]), name
        assert np.all(np.isfinite(indices.values(name)[1:])), name
    summary = indices.summary()
    assert summary["feasible_count"] == int(resolved.feasible[1:].sum())


def test_summary_statistics_and_spearman():
    hand, design, positions, _, statics = solved_grasps()
    indices = grasp_indices(statics, positions)
    summary = indices.summary()
    feasible = statics.feasible
    assert summary["feasible_count"] == int(feasible.sum()) > 10
    assert summary["spearman_with"] == REFERENCE_INDEX
    assert REFERENCE_INDEX not in summary["spearman"]
    reference = indices.mean_actuation_torque[feasible]
    for name in INDEX_NAMES:
        values = indices.values(name)[feasible]
        stats = summary["indices"][name]
        assert stats["min"] == values.min() and stats["max"] == values.max()
        assert stats["mean"] == pytest.approx(values.mean())
        assert stats["median"] == pytest.approx(np.median(values))
        if name == REFERENCE_INDEX:
            continue
        # Spearman's rho is Pearson's r of the ranks (continuous data: no ties)
        ranks = np.argsort(np.argsort(values)), np.argsort(np.argsort(reference))
        expected = np.corrcoef(*ranks)[0, 1]
        assert summary["spearman"][name]["rho"] == pytest.approx(expected, abs=1e-12)
        assert 0 <= summary["spearman"][name]["p_value"] <= 1


def test_summary_of_an_empty_or_constant_feasible_set():
    count = 5
    ones = np.ones(count)
    empty = GraspIndices(ones, ones, ones, ones, ones, ones, np.zeros(count, bool), np.ones((5, 3)))
    summary = empty.summary()
    assert summary["feasible_count"] == 0
    assert summary["indices"]["det_ja"] == {"min": None, "max": None, "mean": None, "median": None}
    assert summary["spearman"]["det_ja"] == {"rho": None, "p_value": None}
    rng = np.random.default_rng(0)
    constant = GraspIndices(
        ones, *(rng.uniform(size=count) for _ in range(5)), np.ones(count, bool), np.ones((5, 3))
    )
    assert constant.summary()["spearman"]["det_ja"]["rho"] is None  # a constant index


def test_workspace_indices_follow_the_grasps():
    hand = paper_hand()
    result = map_workspace(hand, make_slice(hand, "orientation", 15))
    indices = workspace_indices(result)
    assert len(indices) == len(result.grasps.indices)
    assert np.array_equal(indices.feasible, result.feasible[result.grasps.indices])
    assert np.allclose(indices.positions, result.slice.poses[result.grasps.indices, :3])


def test_bad_input():
    hand, design, positions, screws, statics = solved_grasps()
    with pytest.raises(InvalidInput, match=r"positions: expected shape \(300, 3\)"):
        grasp_indices(statics, positions[:10])
    indices = grasp_indices(statics, positions)
    with pytest.raises(InvalidInput, match="index: expected one of det_ja"):
        indices.values("manipulability")


def test_cli_json(capsys):
    assert main(["indices", "orientation", "--resolution", "15", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    hand = paper_hand()
    result = map_workspace(hand, make_slice(hand, "orientation", 15))
    assert out["feasible_count"] == result.feasible_count > 0
    assert out["kinematic_count"] == result.kinematic_count
    assert set(out["indices"]) == set(INDEX_NAMES)
    expected = workspace_indices(result).summary()
    assert out["indices"]["det_ja"]["min"] == pytest.approx(expected["indices"]["det_ja"]["min"])
    assert out["parameters"]["load_point"] == "object"
    assert out["load_description"].startswith("F_ext = (0, 0, -1")


def test_cli_text_and_plot(tmp_path, capsys):
    target = tmp_path / "fig8.png"
    code = main(["indices", "position", "--resolution", "9", "--plot", str(target)])
    assert code == 0
    out = capsys.readouterr().out
    assert "det(J_a^T)" in out and "friction margin" in out and f"wrote {target}" in out
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("plot", "message"),
    [
        ("/nonexistent-dir/fig8.png", "directory /nonexistent-dir does not exist"),
        ("fig8.jpg", "expected a .png file name"),
    ],
)
def test_cli_bad_plot_path(capsys, plot, message):
    assert main(["indices", "orientation", "--resolution", "5", "--plot", plot]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err
