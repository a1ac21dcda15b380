"""The grasping literature's quality indices: epsilon two ways, positive spanning, G, the CLI."""

import functools
import json

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.errors import InvalidInput
from parallelgrasp.quality import (
    edge_wrenches,
    enumerated_epsilon,
    grasp_quality,
    hull_epsilon,
    minkowski_points,
    positively_spans,
)
from parallelgrasp.statics import contact_frames
from parallelgrasp.workspace import make_slice, map_workspace
from tests.builders import paper_hand

KEYS = {
    "epsilon_l1", "epsilon_linf", "volume_l1", "sigma_min_G", "isotropy_G", "contact_points",
    "contact_normals", "contact_tangents", "object_centre", "friction", "cone_edges",
    "torque_scale",
}  # fmt: skip


@functools.cache
def slice_grasps():
    hand = paper_hand()
    return map_workspace(hand, make_slice(hand, "orientation", 11))


def wrenches_of(points, centre, friction=0.7, edges=8, scale=0.375):
    points, centre = np.asarray(points, float)[None], np.asarray(centre, float)[None]
    frames = contact_frames(centre, points)
    return edge_wrenches(points, frames, centre, friction, edges, np.array([scale]))[0]


def test_epsilon_from_the_hull_and_from_the_polar_bases_agree():
    grasps = slice_grasps().grasps
    rows = np.random.default_rng(0).choice(len(grasps.indices), 3, replace=False)
    quality = grasp_quality(grasps.contact_points[rows], grasps.positions[rows], 0.7, linf=False)
    for i, row in enumerate(rows):
        points = wrenches_of(grasps.contact_points[row], grasps.positions[row],
                             scale=quality.torque_scale[i]).reshape(-1, 6)  # fmt: skip
        enumerated = enumerated_epsilon(points)
        assert enumerated > 0
        assert abs(enumerated - quality.epsilon_l1[i]) <= 1e-9


def three_contacts(height, radius=0.375):
    """Contacts on a horizontal circle of the object, ``height`` above (or below) its centre."""
    angles = 2 * np.pi * np.arange(3) / 3
    flat = np.sqrt(radius**2 - height**2)
    return np.column_stack([flat * np.cos(angles), flat * np.sin(angles), np.full(3, height)])


@pytest.mark.parametrize(
    "points, spans",
    [
        (three_contacts(0.0), True),  # an equatorial grasp with mu = 0.7 holds any wrench
        (three_contacts(-0.3), False),  # contacts far below the centre only push up
        (three_contacts(0.0)[:2], False),  # two contacts: no moment about their line
    ],
)
def test_epsilon_is_zero_exactly_when_the_wrenches_do_not_positively_span(points, spans):
    points = np.asarray(points)
    wrenches = wrenches_of(points, np.zeros(3))
    flat = wrenches.reshape(-1, 6)
    assert positively_spans(flat) is spans
    epsilon, volume = hull_epsilon(flat)
    assert (epsilon > 0) is spans
    assert (enumerated_epsilon(flat) > 0) is spans
    linf = hull_epsilon(minkowski_points(wrenches))[0]
    assert (linf > 0) is spans
    if spans:
        assert abs(enumerated_epsilon(flat) - epsilon) <= 1e-9
        assert linf >= epsilon  # the L-infinity set holds the L1 set
        assert volume > 0


def test_random_contacts_span_exactly_when_the_hull_holds_the_origin():
    rng = np.random.default_rng(5)
    decided = []
    for _ in range(12):
        directions = rng.normal(size=(3, 3))
        points = 0.375 * directions / np.linalg.norm(directions, axis=1, keepdims=True)
        flat = wrenches_of(points, np.zeros(3), friction=0.5).reshape(-1, 6)
        spans = positively_spans(flat)
        assert (hull_epsilon(flat)[0] > 0) is spans
        decided.append(spans)
    assert any(decided) and not all(decided)  # both cases met


def test_the_grasp_matrix_indices_match_the_problems_grasp_matrix():
    mapped = slice_grasps()
    problem = mapped.statics.problem
    quality = grasp_quality(mapped.grasps.contact_points, mapped.grasps.positions, 0.7, linf=False)
    # the problem's G takes moments about the palm origin: shift them to the centre, scale
    shift = np.zeros((problem.batch, 6, 6))
    shift[:, :3, :3] = np.eye(3)
    shift[:, 3:, 3:] = np.eye(3) / quality.torque_scale[:, None, None]
    p = problem.positions
    cross = np.zeros((problem.batch, 3, 3))
    cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -p[:, 2], p[:, 1], -p[:, 0]
    cross -= cross.transpose(0, 2, 1)
    shift[:, 3:, :3] = -cross / quality.torque_scale[:, None, None]
    values = np.linalg.svd(shift @ problem.grasp_matrix, compute_uv=False)
    assert np.allclose(quality.sigma_min_G, values[:, -1], rtol=1e-12, atol=0)
    assert np.allclose(quality.isotropy_G, values[:, -1] / values[:, 0], rtol=1e-12, atol=0)


def test_quality_json_has_exactly_the_documented_keys_and_frames(capsys):
    assert main(["quality", "--pose", "0", "0", "1.15", "0", "0.2", "0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == KEYS
    normals, tangents = np.array(out["contact_normals"]), np.array(out["contact_tangents"])
    points, centre = np.array(out["contact_points"]), np.array(out["object_centre"])
    assert np.allclose(np.linalg.norm(normals, axis=1), 1) and np.allclose(
        np.linalg.norm(tangents, axis=1), 1
    )
    assert np.allclose(np.einsum("ki,ki->k", normals, tangents), 0, atol=1e-12)
    inward = centre - points
    assert np.allclose(normals, inward / np.linalg.norm(inward, axis=1, keepdims=True))
    # the first edge of each cone lies in the plane of the normal and the first tangent
    edges = wrenches_of(points, centre, out["friction"], out["cone_edges"], out["torque_scale"])
    assert np.allclose(edges[:, 0, :3], normals + out["friction"] * tangents)
    assert out["epsilon_linf"] >= out["epsilon_l1"] > 0 and 0 < out["isotropy_G"] <= 1


def test_quality_refuses_bad_options(capsys):
    assert main(["quality", "--pose", "0", "0", "1.15", "0", "0", "0", "--cone-edges", "2"]) == 2
    assert "--cone-edges: need an integer >= 3" in capsys.readouterr().err
    with pytest.raises(InvalidInput, match="torque scale"):
        grasp_quality(np.zeros((1, 3, 3)) + [[1, 0, 0]], np.zeros((1, 3)), 0.7, torque_scale=-1)
