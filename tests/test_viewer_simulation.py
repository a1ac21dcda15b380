"""``view --simulate``: the simulated hold played in the page, its forces in the panel."""

import io
import json

import numpy as np
import umsgpack

from parallelgrasp.cli import main
from parallelgrasp.viewer import GraspViewer
from parallelgrasp.viewer.simulation import played_steps
from tests.builders import paper_hand
from tests.test_physics import HOME, hold, statics_of

OBJECT = "/meshcat/hand/visuals/object_0"


def animation_positions(viewer, path):
    lowered = umsgpack.unpackb(viewer.window.tree.animation)
    for animation in lowered["animations"]:
        if animation["path"] != path:
            continue
        for track in animation["clip"]["tracks"]:
            if track["name"] == ".position":
                keys = sorted(track["keys"], key=lambda k: k["time"])
                return np.array([key["value"] for key in keys])
    raise AssertionError(f"no position track of {path}")


def test_the_page_plays_the_run_and_its_forces():
    from parallelgrasp.physics import LoadStep

    hand = paper_hand()
    ik, statics, design = statics_of(hand, *HOME)
    step = LoadStep(np.array([3.0, 0.0, 0.0, 0.0, 0.0, 0.0]), 0.005)
    run = hold(hand, ik, statics, design, HOME[1], duration=0.02, load_step=step)
    with GraspViewer(hand, serve=False, messages=io.StringIO()) as viewer:
        frames = viewer.show_simulation(run, statics)
        positions = animation_positions(viewer, OBJECT)
    assert frames.count == run.steps
    np.testing.assert_allclose(positions, run.object_poses[: run.steps, :3], atol=1e-9)
    # the arrows and the panel's table are the simulated forces, step by step
    np.testing.assert_allclose(frames.statics.fingertip_forces, run.palm_forces, atol=1e-12)
    assert np.ptp(frames.statics.normal_forces, axis=0).max() > 0.01  # the load step shows


def test_the_panel_counts_a_force_on_its_cone_edge_inside_as_the_statics_do():
    import dataclasses

    from parallelgrasp.statics import PointContact, in_cone
    from parallelgrasp.viewer.simulation import simulation_frames

    hand = paper_hand()
    ik, statics, design = statics_of(hand, *HOME)
    run = hold(hand, ik, statics, design, HOME[1], duration=0.005)
    # the same forces, each marked by the engine as held on its cone's edge (state 1)
    edge = dataclasses.replace(run, states=np.ones_like(run.states))
    sequence, labels = simulation_frames(hand, edge, statics)
    expected = in_cone(run.contact_forces[..., [2, 0, 1]], PointContact(), run.friction)
    assert expected.all()  # the home grasp's forces are inside their cones
    np.testing.assert_array_equal(sequence.statics.in_friction_cone, expected)
    assert "edge" in labels[0]  # the engine's state is said in the label


def test_played_steps_keep_the_last():
    assert played_steps(5, 10).tolist() == [0, 1, 2, 3, 4]
    chosen = played_steps(1000, 7)
    assert len(chosen) == 7 and chosen[0] == 0 and chosen[-1] == 999


def test_view_simulate_exports_a_page_with_the_run(tmp_path, capfd):
    page = tmp_path / "page.html"
    status = main(["view", "--resolution", "5", *HOME_ARGS, "--simulate", "--duration", "0.01",
                   "--export", str(page), "--json"])  # fmt: skip
    out, err = capfd.readouterr()
    assert status == 0, err
    data = json.loads(out)
    assert data["simulation"]["sticks"] is True and data["simulation"]["steps"] == 10
    assert data["configurations"] == 10
    assert page.stat().st_size > 100_000  # the whole scene, self-contained


def test_view_simulate_needs_a_pose(capfd):
    status = main(["view", "--resolution", "5", "--simulate", "--export", "x.html"])
    _, err = capfd.readouterr()
    assert status == 2 and "--simulate: needs --pose" in err


def test_view_run_options_without_simulate_are_refused(capfd):
    for argv, flag in ((["--dt", "1e-4"], "--dt"), (["--duration", "0.5"], "--duration"),
                       (["--load-step", "0", "0", "-1", "0", "0", "0", "0.01"], "--load-step")):
        status = main(["view", "--resolution", "5", *argv, "--export", "x.html"])
        out, err = capfd.readouterr()
        assert status == 2 and out == "" and len(err.strip().splitlines()) == 1, err
        assert f"{flag}: applies to the simulated hold only: add --simulate" in err


HOME_ARGS = ["--pose", "0", "0", "1.15", "0", "0", "0"]
