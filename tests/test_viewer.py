import functools
import io
import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import umsgpack

import parallelgrasp
from parallelgrasp import InvalidInput, hand_design, make_slice, map_workspace
from parallelgrasp.cli import main
from parallelgrasp.viewer import (
    GraspViewer,
    ViewerServer,
    ViewerServerError,
    browse_indices,
    scene,
    screenshot,
)
from parallelgrasp.viewer.chromium import page_dom
from parallelgrasp.viewer.sequence import central_frame

from .builders import paper_hand
from .needs import needs_chromium

SRC = str(Path(parallelgrasp.__file__).resolve().parents[1])
BROWSE_RESOLUTION = 61
BROWSE_FRAMES = 60


@functools.cache
def orientation_result(resolution=BROWSE_RESOLUTION):
    hand = paper_hand()
    return map_workspace(hand, make_slice(hand, "orientation", resolution))


def recorded_viewer(max_frames=200):
    return GraspViewer(paper_hand(), serve=False, messages=io.StringIO(), max_frames=max_frames)


def free_port():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def listening_addresses(pids):
    addresses = []
    for pid in pids:
        for connection in psutil.Process(pid).net_connections(kind="inet"):
            if connection.status == psutil.CONN_LISTEN:
                addresses.append((pid, connection.laddr.ip, connection.laddr.port))
    return addresses


# ---------------------------------------------------------------------------------------------
# choice of the configurations to browse


def test_browse_indices_keep_the_budget_and_walk_a_snake():
    rng = np.random.default_rng(3)
    shape = (41, 41)
    full = np.ones(41 * 41, dtype=bool)
    indices = browse_indices(shape, full, 200)
    assert 0 < len(indices) <= 200 and len(set(indices)) == len(indices)
    coords = np.stack(np.unravel_index(indices, shape), axis=1)
    assert (20, 20) in {tuple(c) for c in coords}  # the grid's centre is on the sub-grid
    steps = np.abs(np.diff(coords, axis=0))
    stride = steps.max()
    # every move is one sub-grid step along one axis: a snake, no jump back across the grid
    assert np.all(np.sort(steps, axis=1)[:, 0] == 0) and np.all(steps.max(axis=1) == stride)

    mask = rng.random(41 * 41) < 0.3
    picked = browse_indices(shape, mask, 50)
    assert 0 < len(picked) <= 50 and mask[picked].all()


def test_browse_indices_on_a_volume():
    shape = (9, 9, 9)
    indices = browse_indices(shape, np.ones(729, dtype=bool), 130)
    coords = np.stack(np.unravel_index(indices, shape), axis=1)
    assert len(indices) == 125  # stride 2 keeps 5^3 samples, the centre among them
    steps = np.abs(np.diff(coords, axis=0))
    assert np.all((steps > 0).sum(axis=1) == 1) and np.all(steps.max(axis=1) == 2)


# ---------------------------------------------------------------------------------------------
# the recorded scene encodes the statics


def animation_tracks(viewer):
    lowered = umsgpack.unpackb(viewer.window.tree.animation)
    tracks = {}
    for animation in lowered["animations"]:
        for track in animation["clip"]["tracks"]:
            values = [key["value"] for key in sorted(track["keys"], key=lambda k: k["time"])]
            tracks[(animation["path"], track["name"])] = np.array(values)
    return tracks


def z_axes(quaternions):
    from scipy.spatial.transform import Rotation

    return Rotation.from_quat(quaternions).as_matrix()[:, :, 2]


def test_scene_follows_the_configurations_and_their_statics():
    result = orientation_result(31)
    statics = result.statics
    # a few feasible configurations and a few with a pushing cable or a force outside its cone
    feasible = result.grasps.indices[statics.feasible][:3]
    pushing = result.grasps.indices[~statics.cable_positive.all(axis=1) & ~statics.singular][:2]
    sliding = result.grasps.indices[~statics.in_friction_cone.all(axis=1) & ~statics.singular][:2]
    chosen = np.concatenate([feasible, pushing, sliding])
    with recorded_viewer() as viewer:
        frames = viewer.show_workspace(result, frames=chosen, start=0)
        tracks = animation_tracks(viewer)
    assert frames.count == len(chosen) and np.array_equal(frames.slice_indices, chosen)
    object_path = "/meshcat/hand/visuals/object_0"
    # the object is placed by Pinocchio's visualizer, keyframe k at configuration k's pose
    assert np.abs(tracks[(object_path, ".position")] - frames.positions).max() < 1e-9
    shown = frames.statics
    for k, finger in enumerate(paper_hand().fingers):
        base = f"/meshcat/contacts/{finger.name}"
        assert (
            np.abs(tracks[(f"{base}/cone", ".position")] - frames.contact_points[:, k]).max() < 1e-9
        )
        cone_axes = z_axes(tracks[(f"{base}/cone", ".quaternion")])
        assert np.abs(cone_axes + shown.contact_normals[:, k]).max() < 1e-9  # opens outward
        pulls = tracks[(f"{base}/cone/pull", ".visible")].astype(bool)
        assert np.array_equal(pulls, shown.cable_positive[:, k])
        assert np.array_equal(tracks[(f"{base}/cone/push", ".visible")].astype(bool), ~pulls)
        force = shown.fingertip_forces[:, k]
        arrow_axes = z_axes(tracks[(f"{base}/force", ".quaternion")])
        expected = -force / np.linalg.norm(force, axis=1, keepdims=True)
        assert np.abs(arrow_axes - expected).max() < 1e-9  # the arrow pushes on the contact
        inside = tracks[(f"{base}/force/in", ".visible")].astype(bool)
        assert np.array_equal(inside, shown.in_friction_cone[:, k])
        assert np.array_equal(tracks[(f"{base}/force/out", ".visible")].astype(bool), ~inside)
    assert not shown.feasible[len(feasible) :].any() and shown.feasible[: len(feasible)].all()


def cone_half_angles(viewer):
    node = viewer.window.tree["meshcat"]["contacts"]["finger2"]["cone"]["pull"]
    attributes = umsgpack.unpackb(node.object)["object"]["geometries"][0]["data"]["attributes"]
    vertices = np.frombuffer(attributes["position"]["array"].data, dtype=np.float32)
    rim = vertices.reshape(-1, 3)[vertices.reshape(-1, 3)[:, 2] > 1e-6]
    return np.arctan2(np.linalg.norm(rim[:, :2], axis=1), rim[:, 2])


def test_friction_cone_has_half_angle_atan_mu():
    hand = paper_hand()
    low_friction = hand_design(hand, {"mu": 0.4})
    result = map_workspace(hand, make_slice(hand, "orientation", 11), low_friction)
    with recorded_viewer() as viewer:
        model = cone_half_angles(viewer)
        viewer.show_workspace(result)  # brings its own design: the cones follow its mu
        workspace = cone_half_angles(viewer)
    # float32 vertices: 1e-6 rad is far above their rounding (~1e-7 relative)
    assert np.abs(model - math.atan(hand.friction)).max() < 1e-6
    assert np.abs(workspace - math.atan(0.4)).max() < 1e-6


def test_unreachable_pose_gives_a_message_and_keeps_the_page():
    messages = io.StringIO()
    with GraspViewer(paper_hand(), serve=False, messages=messages) as viewer:
        before = viewer.static_html()
        shown = viewer.frames
        assert viewer.show([0.0, 0.0, 3.0, 0.0, 0.0, 0.0]) is None
        assert viewer.static_html() == before and viewer.frames is shown
    text = messages.getvalue()
    assert "outside the kinematic workspace" in text and "finger1 out of reach" in text


def test_show_accepts_position_and_rotation():
    with recorded_viewer() as viewer:
        angles = viewer.show([0.05, -0.02, 1.1, 0.1, 0.2, -0.15])
        matrix = viewer.show([0.05, -0.02, 1.1], rotation=angles.rotations[0])
    assert np.abs(matrix.poses - angles.poses).max() < 1e-12
    assert np.abs(matrix.joint_angles - angles.joint_angles).max() < 1e-9


def test_export_is_self_contained(tmp_path):
    with recorded_viewer() as viewer:
        viewer.show_workspace(orientation_result(21))
        page = viewer.export(tmp_path / "page.html").read_text()
        assert viewer._repr_html_().startswith("<iframe srcdoc=")  # a notebook shows it inline
    from parallelgrasp.viewer.window import viewer_script

    bundle = viewer_script()
    assert bundle in page
    ours = page.replace(bundle, "")
    for needle in ("src=", "href=", "http", "connect(", "fetch("):
        assert needle not in ours  # nothing loaded from a server or the network


def test_viewer_errors():
    result = orientation_result(21)
    with recorded_viewer() as viewer:
        with pytest.raises(InvalidInput, match="WorkspaceResult"):
            viewer.show_workspace("result")
        with pytest.raises(InvalidInput, match="outside 0"):
            viewer.show_workspace(result, frames=[result.slice.sample_count])
        unreachable = np.flatnonzero(~result.kinematic)[0]
        with pytest.raises(InvalidInput, match="not reachable"):
            viewer.show_workspace(result, frames=[unreachable])
        with pytest.raises(InvalidInput, match="start"):
            viewer.show_workspace(result, start=10**6)
        with pytest.raises(InvalidInput, match="one pose"):
            viewer.show(np.zeros((2, 6)))
        with pytest.raises(InvalidInput, match="rotation"):
            viewer.show([0, 0, 1.1], rotation=2 * np.eye(3))
        with pytest.raises(InvalidInput, match=r"\.html"):
            viewer.export("page.txt")
    with pytest.raises(InvalidInput, match="max_frames"):
        GraspViewer(paper_hand(), serve=False, max_frames=0)
    with pytest.raises(InvalidInput, match="method"):
        GraspViewer(paper_hand(), serve=False, method="guess")
    with pytest.raises(ViewerServerError, match="port"):
        ViewerServer(port=70000)


def test_cli_errors_and_export(tmp_path, capsys):
    assert main(["view", "--export", str(tmp_path / "page.txt")]) == 2
    assert ".html" in capsys.readouterr().err
    assert main(["view", "--screenshot", str(tmp_path / "shot.jpg")]) == 2
    assert ".png" in capsys.readouterr().err
    assert main(["view", "--port", "0", "--resolution", "5"]) == 2
    assert "port" in capsys.readouterr().err
    page = tmp_path / "page.html"
    assert main(["view", "orientation", "--resolution", "21", "--export", str(page)]) == 0
    assert page.stat().st_size > 100_000 and "parallelgrasp" in page.read_text()


# ---------------------------------------------------------------------------------------------
# the server


def test_server_binds_loopback_takes_the_next_free_port_and_stops():
    with socket.socket() as blocker:
        blocker.bind(("127.0.0.1", 0))
        blocker.listen()
        busy = blocker.getsockname()[1]
        viewer = GraspViewer(paper_hand(), port=busy, messages=io.StringIO())
        try:
            pid = viewer.server.pid
            assert viewer.server.port > busy and f":{viewer.server.port}/" in viewer.url
            addresses = listening_addresses([os.getpid(), pid])
            assert (pid, "127.0.0.1", viewer.server.port) in addresses
            assert all(ip == "127.0.0.1" for _, ip, _ in addresses), addresses
        finally:
            viewer.close()
    assert not psutil.pid_exists(pid)
    viewer.close()  # twice is fine


def gone(pid):
    try:
        return psutil.Process(pid).status() == psutil.STATUS_ZOMBIE  # exited, not yet reaped
    except psutil.NoSuchProcess:
        return True


def test_server_exits_when_its_parent_is_killed():
    code = (
        "from parallelgrasp.viewer import ViewerServer\n"
        f"server = ViewerServer({free_port()})\n"
        "print(server.pid, flush=True)\n"
        "import time; time.sleep(60)\n"
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")]))
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, env=env)
    try:
        server = int(parent.stdout.readline())
        assert not gone(server)
    finally:
        parent.kill()  # no chance to stop its server
        parent.wait()
        parent.stdout.close()
    deadline = time.monotonic() + 10.0  # the server polls its parent every 0.5 s
    while not gone(server) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert gone(server)


# ---------------------------------------------------------------------------------------------
# the page in a browser


def project(points, layout, size):
    """Pixel coordinates (u right, v down) of palm-frame points in the page's camera."""
    width, height = size
    camera, target = layout.camera_position, layout.camera_target
    forward = (target - camera) / np.linalg.norm(target - camera)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    d = np.atleast_2d(points) - camera
    tangent = math.tan(math.radians(scene.CAMERA_FOV) / 2)
    x = (d @ right) / ((d @ forward) * tangent * width / height)
    y = (d @ up) / ((d @ forward) * tangent)
    return np.column_stack([(x + 1) / 2 * width, (1 - y) / 2 * height])


def fraction(image, pixel, mask, radius=5):
    u, v = np.round(pixel).astype(int)
    window = image[v - radius : v + radius + 1, u - radius : u + radius + 1].astype(int)
    return mask(window[..., 0], window[..., 1], window[..., 2]).mean()


def green(r, g, b):  # the object (xacro colour 0.30 0.75 0.40)
    return (g > r + 40) & (g > b + 30)


def yellow(r, g, b):  # joint spheres (0.95 0.70 0.15)
    return (r > 150) & (g > 100) & (b < 90) & (r > g)


def grey(r, g, b):  # the palm (0.55 0.57 0.62)
    return (np.abs(r - g) < 20) & (b - r < 35) & (r > 80) & (r < 200)


def cyan(r, g, b):  # a translucent friction cone whose cable pulls
    return (b > r + 35) & (g > r + 25)


def red(r, g, b):  # a cone whose cable would push, the workspace marker
    return (r > g + 50) & (r > b + 40)


def check_grasp_pixels(image, frames, k, layout):
    size = (image.shape[1], image.shape[0])
    hand = paper_hand()
    assert fraction(image, project(np.zeros(3), layout, size)[0], grey) > 0.8
    # the upper half of each base joint's sphere, above the palm's top face (the proximal link
    # leaves from its centre and hides part of it)
    for base in project(hand.base_points + [0.0, 0.0, 0.04 * layout.scale], layout, size):
        assert fraction(image, base, yellow, 3) > 0.2, base
    assert fraction(image, project(frames.positions[k], layout, size)[0], green) > 0.6
    statics = frames.statics
    for finger in range(hand.finger_count):
        outward = -statics.contact_normals[k, finger]
        inside = frames.contact_points[k, finger] + 0.75 * layout.cone_height * outward
        # off the cone's axis, away from the arrow that may run along it
        side = np.cross(outward, [0.0, 0.0, 1.0])
        side *= 0.5 * layout.cone_height * hand.friction / np.linalg.norm(side)
        colour = cyan if statics.cable_positive[k, finger] else red
        sides = project([inside + side, inside - side], layout, size)
        seen = max(fraction(image, p, colour, 3) for p in sides)
        assert seen > 0.5, (finger, seen)
    marker = layout.sphere_centre + layout.sphere_radius * frames.rotations[k][:, 2]
    assert fraction(image, project(marker, layout, size)[0], red, 2) > 0.5


# Drives the exported page's controls and records, after each step, the panel's counter and
# the object's orientation in the scene. The "play" step advances meshcat's animator by
# exactly six frames: its clock is made to report that much time since play was pressed.
DRIVER = """<script>
setTimeout(() => {
  const out = {};
  const object = viewer.scene_tree.find(["meshcat", "hand", "visuals", "object_0"]).object;
  const record = (name) => {
    out[name] = [document.getElementById("pg-count").textContent, object.quaternion.toArray()];
  };
  record("start");
  document.getElementById("pg-next").click();
  record("next");
  document.dispatchEvent(new KeyboardEvent("keydown", {key: "ArrowLeft"}));
  record("left");
  const slider = document.getElementById("pg-slider");
  slider.value = "7";
  slider.dispatchEvent(new Event("input"));
  record("slider");
  viewer.gui_controllers.configuration.setValue(1);
  record("control");
  viewer.animator.time_scrubber.setValue(5 / FPS);
  record("scrub");
  viewer.animator.play();
  viewer.animator.clock.getDelta = () => 6 / FPS;
  viewer.animator.update();
  record("play");
  const pre = document.createElement("pre");
  pre.id = "pg-test";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
}, 500);
</script>
"""


@needs_chromium
def test_page_controls_step_the_scene_through_the_configurations(tmp_path):
    from scipy.spatial.transform import Rotation

    from parallelgrasp.viewer.tracks import FRAMES_PER_SECOND

    with recorded_viewer() as viewer:
        frames = viewer.show_workspace(orientation_result(21))
        page = viewer.static_html().replace(
            "</body>", DRIVER.replace("FPS", str(FRAMES_PER_SECOND)) + "</body>"
        )
    path = tmp_path / "driven.html"
    path.write_text(page)
    dom = page_dom(path, frame=2, until='document.getElementById("pg-test")')
    recorded = json.loads(re.search(r'<pre id="pg-test">(.*?)</pre>', dom).group(1))
    # (step, configuration shown): #frame=2, next, left arrow, slider to 7, the panel's
    # "configuration" control to 1, meshcat's own scrubber to 5, then 6 frames of "play"
    expected = [("start", 2), ("next", 3), ("left", 2), ("slider", 7), ("control", 1)]
    expected += [("scrub", 5), ("play", 11)]
    for step, k in expected:
        counter, quaternion = recorded[step]
        assert counter == f"{k + 1} / {frames.count}", step
        wanted = Rotation.from_matrix(frames.rotations[k]).as_quat()
        # float32 in the page; q and -q are the same rotation
        assert abs(abs(np.dot(quaternion, wanted)) - 1.0) < 1e-6, step


@needs_chromium
def test_live_and_exported_pages_render_the_grasps(tmp_path):
    port = free_port()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")]))
    command = [sys.executable, "-m", "parallelgrasp", "view", "orientation"]
    command += ["--resolution", str(BROWSE_RESOLUTION), "--frames", str(BROWSE_FRAMES)]
    command += ["--port", str(port)]
    cli = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True
    )
    try:
        url = None
        for line in cli.stdout:
            if line.startswith("open "):
                url = line.split()[1]
                break
        assert url is not None, cli.stderr.read()
        assert url.startswith("http://127.0.0.1:")
        port = int(url.split(":")[2].split("/")[0])  # the requested one unless taken meanwhile
        children = [p.pid for p in psutil.Process(cli.pid).children(recursive=True)]
        assert children, "the viewer started no server process"
        addresses = listening_addresses([cli.pid, *children])
        assert any(p == port for _, _, p in addresses)
        assert all(ip == "127.0.0.1" for _, ip, _ in addresses), addresses

        # the same configurations from Python, for the expected pixels and the exported page
        result = orientation_result()
        with recorded_viewer(BROWSE_FRAMES) as viewer:
            frames = viewer.show_workspace(result)
            start = central_frame(result, frames)
            layout = viewer.layout
            page = viewer.export(tmp_path / "page.html")
        statics = frames.statics
        pushing = np.flatnonzero(~statics.cable_positive.all(axis=1) & ~statics.singular)
        other = int(pushing[len(pushing) // 2])
        assert statics.feasible[start] and other != start

        from PIL import Image

        def shot(target, frame, name):
            png = screenshot(target, tmp_path / name, frame=frame)
            return np.asarray(Image.open(png).convert("RGB"))

        live = shot(url, start, "live.png")
        live_other = shot(url, other, "live_other.png")
        exported = shot(page, start, "exported.png")
    finally:
        if cli.poll() is None:
            cli.send_signal(signal.SIGINT)
        cli.wait(20)
        cli.stdout.close()
        cli.stderr.close()
    assert cli.returncode == 0
    for pid in [cli.pid, *children]:
        assert not psutil.pid_exists(pid), f"process {pid} survived the viewer"

    check_grasp_pixels(live, frames, start, layout)
    check_grasp_pixels(live_other, frames, other, layout)
    check_grasp_pixels(exported, frames, start, layout)
    scene_region = (slice(0, 500), slice(0, 1280))  # above the panel
    between_frames = np.abs(live[scene_region].astype(int) - live_other[scene_region]).mean()
    live_vs_export = np.abs(live[scene_region].astype(int) - exported[scene_region]).mean()
    # two configurations differ over many pixels; the served and the exported page draw the
    # same scene, up to a few anti-aliased pixels
    assert between_frames > 5.0 * live_vs_export and between_frames > 1.0


def test_panel_columns_follow_the_actuation_of_the_result():
    from parallelgrasp import load_hand, make_slice, map_workspace
    from parallelgrasp.viewer.panel import actuator_columns

    hand = load_hand()
    full = map_workspace(hand, make_slice(hand, "orientation", 7), actuation="full")
    per_finger, labels = actuator_columns(hand, full.statics.actuation)
    assert labels == ["joint1 torque", "joint2 torque", "joint3 torque"]
    assert per_finger[1] == [3, 4, 5]
    per_finger, labels = actuator_columns(hand, "cable")
    assert labels == ["base torque", "cable torque"] and per_finger[2] == [4, 5]


def test_shown_pose_uses_the_viewer_actuation():
    from parallelgrasp.viewer import GraspViewer

    with GraspViewer(serve=False, actuation="full") as viewer:
        frames = viewer.show([0.05, 0.0, 1.1, 0.0, 0.1, 0.0])
    assert frames.statics.actuation_torques.shape == (1, 9)
    assert frames.statics.equilibrium_residual()[0] < 1e-9
