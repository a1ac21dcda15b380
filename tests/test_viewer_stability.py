"""The viewer's stability: the panel's stable or unstable, the cloud by stability, refusals."""

import functools
import json

import numpy as np
import pytest

from parallelgrasp import InvalidInput, make_slice, map_workspace
from parallelgrasp.cli import main
from parallelgrasp.viewer import GraspViewer, meshes, panel, screenshot
from parallelgrasp.viewer.chromium import page_dom
from parallelgrasp.viewer.sequence import central_frame, slice_stability_margin

from .builders import paper_hand
from .needs import needs_chromium
from .test_viewer import orientation_result, project, recorded_viewer
from .test_viewer_margin import colour_seen, visible_extremes

MIXED = "elastic:5"  # part of eq. (14)'s orientation slice stable, part not


@functools.cache
def stability_result(model, resolution=21):
    hand = paper_hand()
    return map_workspace(hand, make_slice(hand, "orientation", resolution), actuator_model=model)


def first_feasible_text(model):
    with recorded_viewer(30) as viewer:
        frames = viewer.show_workspace(stability_result(model))
        k = int(np.flatnonzero(frames.statics.feasible)[0])
        return frames, k, panel.frame_html(viewer.hand, frames, k)


def test_the_panel_says_stable_and_the_margin():
    frames, k, text = first_feasible_text("elastic:10")
    assert frames.stable[k] and frames.stability_margin[k] > 0
    assert f"stable</span> &middot; stability margin {frames.stability_margin[k]:.4f}" in text


def test_the_panel_says_unstable_and_the_margin():
    frames, k, text = first_feasible_text("force")
    assert not frames.stable[k] and frames.stability_margin[k] < 0
    assert f"unstable</span> &middot; stability margin {frames.stability_margin[k]:.4f}" in text
    infeasible = int(np.flatnonzero(~frames.statics.feasible)[0])
    with recorded_viewer(30) as viewer:  # a grasp not feasible has no stability to tell
        assert "stability" not in panel.frame_html(viewer.hand, frames, infeasible)


def test_rigid_grasps_are_said_rigid_and_a_map_without_models_says_nothing():
    frames, k, text = first_feasible_text("position")
    assert np.isinf(frames.stability_margin[k])
    assert "stable</span>: rigid, the actuators leave no free motion" in text
    with recorded_viewer(30) as viewer:
        plain = viewer.show_workspace(orientation_result(21))
        assert plain.stable is None and "stab" not in panel.frame_html(viewer.hand, plain, k)
        with pytest.raises(InvalidInput, match="colour: stability needs a map made with"):
            viewer.show_workspace(orientation_result(21), colour="stability")


def test_a_shown_pose_is_assessed_with_the_viewer_s_models():
    hand = paper_hand()
    with GraspViewer(hand, serve=False, actuator_model="elastic:10") as viewer:
        shown = viewer.show([0.0, 0.0, 1.15, 0.0, 0.0, 0.0])
        assert shown is not None and viewer.frames.stable[0]
        assert "stable</span> &middot; stability margin" in panel.frame_html(hand, viewer.frames, 0)
    with pytest.raises(InvalidInput, match="actuator"):
        GraspViewer(hand, serve=False, actuator_model="spring")


def test_view_refuses_stability_colour_without_actuator_models(capsys, tmp_path):
    target = tmp_path / "page.html"
    assert main(["view", "--colour", "stability", "--export", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--colour: stability needs --actuator-model" in err
    assert not target.exists()


@needs_chromium
def test_view_exports_the_stability_colour(capsys, tmp_path):
    target = tmp_path / "page.html"
    argv = ["view", "orientation", "--resolution", "15", "--actuator-model", MIXED]
    assert main([*argv, "--colour", "stability", "--export", str(target), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["actuator_model"] == [MIXED] * 6 and out["stable_count"] > 0
    dom = page_dom(target)  # the exported page carries the colours and the panel's words
    assert "stable, by stability margin" in dom and "feasible, unstable" in dom
    assert "stable</span> · stability margin" in dom or "unstable</span> · stability" in dom


@needs_chromium
def test_the_stability_colour_is_drawn_in_the_browser(tmp_path):
    from PIL import Image

    result = stability_result(MIXED, 61)
    rows = result.grasps.indices
    margin = slice_stability_margin(result)[rows]
    stable = result.stable[rows]
    assert stable.any() and (result.feasible[rows] & ~stable).any()
    with recorded_viewer(20) as viewer:
        frames = viewer.show_workspace(result, colour="stability")
        layout = viewer.layout
        page = viewer.export(tmp_path / "stability.html")
    start = central_frame(result, frames)
    png = screenshot(page, tmp_path / "stability.png", frame=start)
    image = np.asarray(Image.open(png))
    size = (image.shape[1], image.shape[0])
    points, high, _ = visible_extremes(result, layout, np.where(stable, margin, -np.inf))
    _, _, unstable = visible_extremes(result, layout, np.where(stable, np.inf, margin))
    span = (margin[stable].min(), margin[stable].max())
    expected = meshes.torque_colors(margin[[high]], *span)[0]
    for row, colour in ((high, expected), (unstable, meshes.rgb(meshes.UNSTABLE_COLOR))):
        pixel = project(points[row], layout, size)[0]
        assert colour_seen(image, pixel, colour) > 0.3, (row, colour)
    dom = page_dom(page, frame=start)
    assert "stable, by stability margin" in dom and "feasible, unstable" in dom
    word = "stable" if frames.stable[start] else "unstable"
    assert f"{word}</span> · stability margin {frames.stability_margin[start]:.4f}" in dom
