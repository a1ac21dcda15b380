"""Objects read from meshes (trimesh): the mass centre as the object frame's origin, the
inertia, contacts projected onto the surface with the face's normal, the statics checked by
equilibrium and virtual work, and every refusal in one line with exit status 2."""

import math
import re
import struct
from pathlib import Path

import numpy as np
import pytest
import trimesh

import parallelgrasp.model.sidecar.mesh as mesh_module
from parallelgrasp.cli import main
from parallelgrasp.kinematics import surface_contacts
from parallelgrasp.model import load_hand
from parallelgrasp.model.sidecar import read_sidecar

from .test_surface_contacts import _grasp, _virtual_power

EXAMPLES = Path(__file__).resolve().parents[1] / "models" / "examples"
CAPSULE = EXAMPLES / "trifinger_capsule.yaml"
RADIUS, SPHERES_APART, LIFT, SEGMENTS = 0.0325, 0.05, 0.03, 32  # scripts/make_example_meshes.py


def _stl_triangles(path):
    """``(F, 3, 3)`` the triangles of a binary STL, read without trimesh."""
    data = path.read_bytes()
    (count,) = struct.unpack("<I", data[80:84])
    rows = np.frombuffer(data[84:], dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                    ("a", "<u2")]), count=count)  # fmt: skip
    return rows["v"].astype(float)


def _signed_volume_and_centroid(triangles):
    """Volume and centroid of the solid a closed surface bounds (tetrahedra from the origin)."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    volumes = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6
    return volumes.sum(), (volumes[:, None] * (a + b + c) / 4).sum(axis=0) / volumes.sum()


def test_the_shipped_mesh_is_the_script_s(tmp_path):
    import subprocess
    import sys

    script = Path(__file__).resolve().parents[1] / "scripts" / "make_example_meshes.py"
    subprocess.run([sys.executable, str(script), "--out", str(tmp_path)], check=True,
                   capture_output=True, timeout=120)  # fmt: skip
    shipped = (EXAMPLES / "meshes" / "capsule.stl").read_bytes()
    assert (tmp_path / "capsule.stl").read_bytes() == shipped


def test_the_object_frame_is_the_mesh_s_mass_centre():
    sidecar = read_sidecar(CAPSULE)
    mesh = sidecar.object.mesh
    volume, centroid = _signed_volume_and_centroid(_stl_triangles(mesh.path))
    # float32 STL coordinates of ~0.06 m: ~1e-9 m and ~1e-7 relative
    np.testing.assert_allclose(mesh.centre, centroid, atol=1e-8)
    assert abs(centroid[2] - LIFT) < 1e-8  # the script's 30 mm lift, undone by the loader
    assert mesh.volume == pytest.approx(volume, rel=1e-6)
    assert sidecar.object.mass == pytest.approx(300 * volume, rel=1e-6)  # density 300
    assert abs(np.asarray(mesh.vertices).mean(axis=0)[:2]).max() < 1e-9
    hand = load_hand(CAPSULE)
    visual = re.search(r"<link name=\"grasped_object\">.*?</link>", hand.urdf, re.S).group(0)
    assert "capsule.stl" in visual
    xyz = [float(v) for v in re.search(r"<origin xyz=\"([^\"]+)\"", visual).group(1).split()]
    np.testing.assert_allclose(xyz, -np.array(mesh.centre), atol=1e-15)


def test_the_mesh_s_inertia_is_the_solid_s():
    sidecar = read_sidecar(CAPSULE)
    hand = load_hand(CAPSULE)
    inertia = hand.model.inertias[hand.model.getJointId(hand.object_joint)]
    assert inertia.mass == pytest.approx(sidecar.object.mass, rel=1e-12)
    np.testing.assert_allclose(inertia.lever, 0, atol=1e-15)  # the frame's origin is the centre
    # the round capsule's: a cylinder and two hemispheres (the 32-sided mesh is within ~2 %)
    r, h = RADIUS, SPHERES_APART
    cylinder, ball = math.pi * r * r * h, 4 / 3 * math.pi * r**3
    density = sidecar.object.mass / sidecar.object.mesh.volume
    izz = density * (cylinder * r * r / 2 + ball * 2 / 5 * r * r)
    ixx = density * (
        cylinder * (3 * r * r + h * h) / 12 + ball * (2 / 5 * r * r + h * h / 4 + 3 * h * r / 8)
    )
    np.testing.assert_allclose(np.diag(inertia.inertia), [ixx, ixx, izz], rtol=0.03)
    off = inertia.inertia - np.diag(np.diag(inertia.inertia))
    assert np.abs(off).max() < 1e-9 * izz


def test_contacts_are_projected_onto_the_faces_with_their_normals():
    sidecar = read_sidecar(CAPSULE)
    # each given point is on the round capsule at a flat side's middle: the flat side is
    # r (1 - cos(pi / 32)) inside it
    np.testing.assert_allclose(
        sidecar.object.projections, RADIUS * (1 - math.cos(math.pi / SEGMENTS)), atol=1e-8
    )  # float32 STL coordinates: a few 1e-9 m
    hand = load_hand(CAPSULE)
    np.testing.assert_allclose(hand.surface_normals, [[1, 0, 0], [0, 1, 0], [0, -1, 0]],
                               atol=1e-7)  # fmt: skip  float32 vertices
    assert not hand.radial_normals  # off mid-height: the centre formula would tilt them


def test_smoothed_normals_interpolate_the_vertex_normals(tmp_path):
    text = CAPSULE.read_text().replace("  contact_tolerance", "  smooth_normals: true\n"
                                       "  contact_tolerance")  # fmt: skip
    path = tmp_path / "smooth.yaml"
    path.write_text(text.replace("meshes/", f"{EXAMPLES}/meshes/"))
    smooth = load_hand(path).surface_normals
    faceted = load_hand(CAPSULE).surface_normals
    # at a flat side's middle its corners' normals average back to the face's azimuth
    np.testing.assert_allclose(smooth[:, :2], faceted[:, :2], atol=0.03)
    np.testing.assert_allclose(np.linalg.norm(smooth, axis=1), 1, atol=1e-12)
    assert np.abs(smooth - faceted).max() > 1e-6  # and it is another normal


@pytest.mark.parametrize("radius", [None, 0.006])
def test_mesh_statics_hold_by_equilibrium_and_virtual_work(tmp_path, radius):
    text = CAPSULE.read_text().replace("meshes/", f"{EXAMPLES}/meshes/")
    if radius is not None:
        text = text.replace("    tip: ", f"    radius: {radius}\n    tip: ")
    path = tmp_path / "capsule.yaml"
    path.write_text(text)
    hand = load_hand(path)
    positions, rotations, ik, result = _grasp(hand)
    assert result.feasible[0]
    assert result.equilibrium_residual()[0] < 1e-9 * np.abs(hand.weight).max()
    points = surface_contacts(hand, positions, ik.contact_points)[0][0]
    # the real contacts lie on the mesh
    body = read_sidecar(path).object.mesh.trimesh()
    local = (points - positions[0]) @ rotations[0]
    assert np.abs(trimesh.proximity.signed_distance(body, local)).max() < 1e-9
    power, count = _virtual_power(hand, ik, positions, rotations, result, points)
    assert count == 6 and power < 1e-6  # central differences: ~1e-9, see test_surface_contacts


# --- refusals: one line, exit status 2 ------------------------------------------------------


def _sidecar_with(tmp_path, mesh, **changes):
    """The capsule's sidecar over another mesh file (and other object keys)."""
    text = CAPSULE.read_text().replace("meshes/capsule.stl", str(mesh))
    for key, value in changes.items():
        text = re.sub(rf"  {key}: .*", f"  {key}: {value}", text)
    path = tmp_path / "object.yaml"
    path.write_text(text)
    return path


def _refused(capfd, path, pattern):
    status = main(["info", "--model", str(path)])
    out, err = capfd.readouterr()
    assert status == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert re.search(pattern, lines[0]), lines[0]


def test_a_mesh_with_a_hole_is_refused(tmp_path, capfd):
    mesh = trimesh.creation.box((0.065, 0.065, 0.065))
    mesh.update_faces(np.arange(len(mesh.faces)) != 0)  # one triangle gone
    mesh.export(tmp_path / "open.stl")
    pattern = r"key object.mesh: expected a closed \(watertight\) mesh: open.stl has holes"
    _refused(capfd, _sidecar_with(tmp_path, tmp_path / "open.stl"), pattern)


def test_a_mesh_bounding_no_volume_is_refused(tmp_path, capfd):
    mesh = trimesh.creation.box((0.065, 0.065, 0.065))
    mesh.invert()  # closed, but its faces point inward: a negative volume
    mesh.export(tmp_path / "inside_out.stl")
    _refused(capfd, _sidecar_with(tmp_path, tmp_path / "inside_out.stl"),
             r"key object.mesh: expected a mesh bounding a volume: inside_out.stl")  # fmt: skip


def test_a_mesh_too_large_for_the_machine_is_refused(tmp_path, capfd, monkeypatch):
    faces = len(trimesh.load(EXAMPLES / "meshes" / "capsule.stl").faces)
    # the estimate is the binary STL's face count times the bytes a face
    assert mesh_module.estimated_bytes(EXAMPLES / "meshes" / "capsule.stl") == (
        faces * mesh_module.BYTES_PER_FACE
    )
    monkeypatch.setattr(mesh_module, "available_memory", lambda: (10_000, "available memory"))
    pattern = (
        r"key object.mesh: expected capsule.stl needs about 1.57 MB of memory to read, more "
        r"than the 10 kB of available memory; simplify the mesh"
    )
    _refused(capfd, CAPSULE, pattern)


def test_a_contact_off_the_surface_is_refused(tmp_path, capfd):
    path = _sidecar_with(
        tmp_path, EXAMPLES / "meshes" / "capsule.stl",
        contacts="[[-0.0325, 0, 0.012], [0, -0.0335, -0.01], [0, 0.0325, 0.008]]",
    )  # fmt: skip
    pattern = (
        r"key object.contacts\[1\]: expected a point within 0.0005 m of the mesh's surface "
        r"\(object.contact_tolerance\), this one is 0.00116 m from it"
    )
    _refused(capfd, path, pattern)


def test_an_unreadable_mesh_is_refused(tmp_path, capfd):
    (tmp_path / "junk.stl").write_bytes(b"\x00" * 100)
    _refused(capfd, _sidecar_with(tmp_path, tmp_path / "junk.stl"), r"key object.mesh: expected")
    (tmp_path / "shape.step").write_text("ISO-10303-21;")
    _refused(capfd, _sidecar_with(tmp_path, tmp_path / "shape.step"),
             r"expected a mesh file ending .stl, .obj, .ply")  # fmt: skip
