import functools
import os
import stat
import struct
import sys

import numpy as np
import pytest

from parallelgrasp import InvalidInput, hand_design, make_slice, map_workspace
from parallelgrasp.cli import main
from parallelgrasp.plots import (
    DPI,
    PANEL_SIZE,
    MissingDependency,
    check_output_path,
    contact_plane_normals,
    feasible_figure,
    kinematic_figure,
    plot_workspace,
    save_figure,
    torque_determinant_figure,
    workspace_figure,
)

from .builders import paper_hand

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@functools.cache
def mapped(name, resolution, **design):
    """A coarse map of a slice (coarse grids keep each figure well under a second)."""
    hand = paper_hand()
    return map_workspace(hand, make_slice(hand, name, resolution), hand_design(hand, design))


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def expected_size(columns):
    return (round(PANEL_SIZE[0] * columns * DPI), round(PANEL_SIZE[1] * DPI))


def coloured_pixels(path, figure, scatter):
    """Pixels inside the scatter's axes whose channels differ (not white, grey or black).

    The crop leaves the colour bars out: what is counted are the drawn dots.
    """
    from matplotlib.image import imread

    rgb = imread(path)[..., :3]
    box = scatter.axes.get_window_extent()
    height = rgb.shape[0]
    crop = rgb[int(height - box.y1) : int(height - box.y0), int(box.x0) : int(box.x1)]
    return int(((crop.max(axis=2) - crop.min(axis=2)) > 0.25).sum())


def scatters(figure):
    """Every scatter of the figure with its number of dots."""
    from matplotlib.collections import PathCollection

    found = []
    for ax in figure.axes:
        for collection in ax.collections:
            if isinstance(collection, PathCollection):
                found.append(collection)
    return found


def figure_text(figure):
    texts = [t.get_text() for t in figure.texts]
    for ax in figure.axes:
        texts += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
    return "\n".join(texts)


def test_contact_plane_normals_are_the_object_z_axis():
    result = mapped("orientation", 19)
    grasps = result.grasps
    normals = contact_plane_normals(grasps.contact_points, grasps.rotations[:, :, 2])
    # the paper hand's contacts lie in the object's xy plane: the normal is R e_z
    assert np.abs(normals - grasps.rotations[:, :, 2]).max() < 1e-12


def test_contact_plane_normals_fit_more_points_and_follow_the_reference():
    rng = np.random.default_rng(7)
    normal = np.array([0.3, -0.2, 0.9])
    normal /= np.linalg.norm(normal)
    basis = np.linalg.svd(normal[None])[2][1:]  # two unit vectors orthogonal to the normal
    points = rng.normal(size=(4, 5, 2)) @ basis + 0.5  # five coplanar points per plane
    up = contact_plane_normals(points, np.tile(normal, (4, 1)))
    down = contact_plane_normals(points, np.tile(-normal, (4, 1)))
    assert np.allclose(up, normal, atol=1e-12)
    assert np.allclose(down, -normal, atol=1e-12)


def test_kinematic_figure(tmp_path):
    orientation, position = mapped("orientation", 25), mapped("position", 13)
    figure = kinematic_figure([orientation, position])
    dots = [len(s.get_offsets()) for s in scatters(figure)]
    assert dots == [orientation.kinematic_count, position.kinematic_count]
    text = figure_text(figure)
    assert "Fig. 5" in text and "p = (0, 0, 1.15)" in text and "R = I" in text
    assert "K2 = 0.5" in text and "F_ext = (0, 0, -1, 0, 0, 0), force at the object centre" in text
    target = save_figure(figure, tmp_path / "fig5.png")
    assert png_size(target) == expected_size(2)
    for scatter in scatters(figure):  # the blue dots (grey wireframe and text do not count)
        assert coloured_pixels(target, figure, scatter) > 1000


def test_feasible_figure_colour_limits_are_the_torque_range(tmp_path):
    orientation, position = mapped("orientation", 25), mapped("position", 13)
    figure = feasible_figure([orientation, position], "Fig. 7")
    coloured = [s for s in scatters(figure) if s.get_array() is not None]
    grey = [s for s in scatters(figure) if s.get_array() is None]
    for result, scatter in zip((orientation, position), coloured, strict=True):
        torque = result.max_actuation_torque[result.feasible]
        assert scatter.get_clim() == (torque.min(), torque.max())
        assert len(scatter.get_offsets()) == result.feasible_count
        assert np.array_equal(np.sort(scatter.get_array()), np.sort(torque))
    assert [len(s.get_offsets()) for s in grey] == [
        r.kinematic_count - r.feasible_count for r in (orientation, position)
    ]
    text = figure_text(figure)
    for result in (orientation, position):
        torque = result.max_actuation_torque[result.feasible]
        assert f"min {torque.min():.4g},  max {torque.max():.4g}" in text
    assert "Fig. 7" in text
    target = save_figure(figure, tmp_path / "fig7.png")
    assert png_size(target) == expected_size(2)
    for scatter in coloured:
        assert coloured_pixels(target, figure, scatter) > 500


def test_torque_determinant_figure_plots_every_feasible_grasp(tmp_path):
    orientation, position = mapped("orientation", 25), mapped("position", 13)
    figure = torque_determinant_figure([orientation, position])
    for result, scatter in zip((orientation, position), scatters(figure), strict=True):
        feasible = result.statics.feasible
        points = np.asarray(scatter.get_offsets())
        torque = np.abs(result.statics.actuation_torques[feasible]).mean(axis=1)
        expected = np.column_stack([result.statics.det_ja[feasible], torque])
        assert np.allclose(np.sort(points, axis=0), np.sort(expected, axis=0))
        z = result.grasps.positions[feasible, 2]
        assert np.allclose(np.sort(scatter.get_array()), np.sort(z))
        assert scatter.get_clim()[0] == z.min()
    text = figure_text(figure)
    assert "Fig. 8" in text and "det(J_a^T)" in text and "mean |actuation torque|" in text
    assert "z = 1.15 for every pose of this slice" in text
    target = save_figure(figure, tmp_path / "fig8.png")
    assert png_size(target) == expected_size(2)
    for scatter in scatters(figure):
        assert coloured_pixels(target, figure, scatter) > 500


def test_plot_workspace_writes_a_png(tmp_path):
    result = mapped("position", 11)
    target = plot_workspace(result, tmp_path / "position.png")
    assert png_size(target) == expected_size(2)
    assert not [p for p in tmp_path.iterdir() if p.name != "position.png"]  # no temporary left
    mask = os.umask(0o022)
    os.umask(mask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~mask  # as open() would make it


def test_empty_feasible_set_is_drawn_and_said(tmp_path):
    result = mapped("orientation", 11, mu=1e-6)  # no force fits in a cone this narrow
    assert result.feasible_count == 0 and result.kinematic_count > 0
    figure = workspace_figure(result)
    assert all(s.get_array() is None for s in scatters(figure))
    assert any("no feasible grasp" in t.get_text() for ax in figure.axes for t in ax.texts)
    assert "no feasible grasp" in "".join(
        t.get_text() for ax in torque_determinant_figure(result).axes for t in ax.texts
    )
    assert png_size(save_figure(figure, tmp_path / "empty.png")) == expected_size(2)


def test_a_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "kept.png"
    target.write_bytes(b"old")
    figure = kinematic_figure(mapped("orientation", 11))

    def failing(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(figure, "savefig", failing)
    with pytest.raises(InvalidInput, match="cannot write .*kept.png: No space left on device"):
        save_figure(figure, target)
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["kept.png"]


def test_bad_output_paths(tmp_path):
    with pytest.raises(InvalidInput, match="plot: expected a .png file name, got 'f.pdf'"):
        check_output_path("f.pdf")
    with pytest.raises(InvalidInput, match="directory .*missing does not exist"):
        check_output_path(tmp_path / "missing" / "f.png")
    (tmp_path / "dir.png").mkdir()
    with pytest.raises(InvalidInput, match="dir.png: it is a directory"):
        check_output_path(tmp_path / "dir.png")
    with pytest.raises(InvalidInput, match="results: need at least one"):
        kinematic_figure([])


def test_missing_matplotlib_gives_an_install_hint(monkeypatch):
    for name in ("matplotlib", "matplotlib.figure", "matplotlib.backends.backend_agg"):
        monkeypatch.setitem(sys.modules, name, None)  # importing it now fails, as if missing
    with pytest.raises(MissingDependency, match=r"matplotlib is not installed; .*pip install"):
        kinematic_figure(mapped("orientation", 11))


def test_cli_workspace_plot(tmp_path, capsys):
    target = tmp_path / "o.png"
    assert main(["workspace", "orientation", "--resolution", "15", "--plot", str(target)]) == 0
    assert f"wrote {target}" in capsys.readouterr().out
    assert png_size(target) == expected_size(2)


def test_cli_workspace_bad_plot_path(capsys):
    code = main(["workspace", "orientation", "--resolution", "5", "--plot", "/nonexistent/o.png"])
    assert code == 2
    err = capsys.readouterr().err
    assert "directory /nonexistent does not exist" in err
    assert err.count("\n") == 1 and "Traceback" not in err
