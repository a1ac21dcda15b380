"""The viewer's margin colour: the cloud by force disturbance margin, the panel's margins."""

import numpy as np
import pytest

from parallelgrasp import InvalidInput
from parallelgrasp.cli import main
from parallelgrasp.statics import disturbance_margin
from parallelgrasp.viewer import meshes, panel, scene, screenshot
from parallelgrasp.viewer.chromium import page_dom
from parallelgrasp.viewer.sequence import central_frame

from .needs import needs_chromium
from .test_viewer import orientation_result, project, recorded_viewer


def test_margin_colour_puts_the_margins_in_the_panel_and_the_legend():
    result = orientation_result(21)
    margin = disturbance_margin(result.statics)
    with recorded_viewer(30) as viewer:
        frames = viewer.show_workspace(result, colour="margin")
        page = viewer.static_html()
        with pytest.raises(InvalidInput, match="colour: expected one of torque, margin"):
            viewer.show_workspace(result, colour="speed")
    rows = np.searchsorted(result.grasps.indices, frames.slice_indices)
    assert np.array_equal(frames.margins[:, 0], margin.force[rows])
    assert np.array_equal(frames.margins[:, 1], margin.moment[rows])
    assert page.startswith("<!DOCTYPE html>")
    k = int(np.flatnonzero(frames.statics.feasible)[0])
    text = panel.frame_html(viewer.hand, frames, k)
    assert f"disturbance margin: force {frames.margins[k, 0]:.4f}" in text
    assert f"moment {frames.margins[k, 1]:.4f}" in text
    with recorded_viewer(30) as viewer:  # the default keeps the torque colour, no margins
        plain = viewer.show_workspace(result)
        assert plain.margins is None
        assert "disturbance margin" not in panel.frame_html(viewer.hand, plain, k)


def test_view_refuses_an_unknown_colour(capsys):
    assert main(["view", "--colour", "speed", "--export", "page.html"]) == 2
    assert "--colour: invalid choice: 'speed'" in capsys.readouterr().err


def visible_extremes(result, layout, values):
    """Rows (of the feasible grasps) of the largest and smallest value facing the camera."""
    grasps = result.grasps
    feasible = result.feasible[grasps.indices]
    points = scene.cloud_points("orientation", layout, grasps.positions, grasps.rotations)
    outward = points - layout.sphere_centre
    towards = layout.camera_position - layout.sphere_centre
    facing = outward @ towards / (np.linalg.norm(outward, axis=1) * np.linalg.norm(towards))
    candidates = np.flatnonzero(feasible & (facing > 0.5))
    ordered = candidates[np.argsort(values[candidates])]
    return points, ordered[-1], ordered[0]


def colour_seen(image, pixel, expected, radius=2):
    """Share of the pixels around ``pixel`` within 60 (of 255, per channel) of ``expected``."""
    u, v = np.round(pixel).astype(int)
    window = image[v - radius : v + radius + 1, u - radius : u + radius + 1, :3].astype(int)
    return (np.abs(window - 255 * np.asarray(expected)).max(axis=2) < 60).mean()


@needs_chromium
def test_the_margin_colour_is_drawn_in_the_browser(tmp_path):
    from PIL import Image

    result = orientation_result()
    margin = disturbance_margin(result.statics).force
    with recorded_viewer(20) as viewer:
        frames = viewer.show_workspace(result, colour="margin")
        layout = viewer.layout
        page = viewer.export(tmp_path / "margin.html")
    start = central_frame(result, frames)
    image = np.asarray(Image.open(screenshot(page, tmp_path / "margin.png", frame=start)))
    size = (image.shape[1], image.shape[0])
    points, high, low = visible_extremes(result, layout, margin)
    feasible = result.feasible[result.grasps.indices]
    span = (margin[feasible].min(), margin[feasible].max())
    expected = meshes.torque_colors(margin[[high, low]], *span)
    torques = result.max_actuation_torque[result.grasps.indices]
    by_torque = meshes.torque_colors(torques[[high, low]], *(torques[feasible].min(),
                                                              torques[feasible].max()))  # fmt: skip
    # the test tells the colours apart: the map's two ends differ, and so does the torque map
    assert np.abs(expected[0] - expected[1]).max() > 0.5
    assert np.abs(expected - by_torque).max() > 0.3
    for row, colour in zip((high, low), expected, strict=True):  # each end drawn where it is
        pixel = project(points[row], layout, size)[0]
        assert colour_seen(image, pixel, colour) > 0.3, (row, colour)
    dom = page_dom(page, frame=start)
    assert "feasible, by force disturbance margin" in dom
    assert f"disturbance margin: force {frames.margins[start, 0]:.4f}" in dom
