"""Loosening a torque limit cannot shrink what a grasp holds; the margin's bracket closes."""

import numpy as np
import pytest

from parallelgrasp.commands.options import model_load
from parallelgrasp.commands.screws import solve_pose
from parallelgrasp.model import load_hand
from parallelgrasp.statics import disturbance_margin, solve_statics
from parallelgrasp.statics.margin_conic import _closest_to_origin, _planes
from parallelgrasp.workspace import grasp_jacobians, home_pose

from .builders import paper_hand

LIMITS = (0.36, 1.0, 3.0, 10.0, None)  # TriFinger's own limit (0.36 N m) up to none


def home_statics(hand, torque_limit, **options):
    pose = home_pose(hand)
    position, rotation = pose[None, :3], np.eye(3)[None]
    ik = solve_pose(hand, position, rotation)
    jacobians, screws = grasp_jacobians(hand, ik.joint_angles, "pinocchio")
    return solve_statics(
        hand, ik.joint_angles, screws, position, ik.contact_points, load=model_load(hand),
        jacobians=jacobians, torque_limit=torque_limit, **options,
    )  # fmt: skip


def assert_monotone_and_closed(margins, part: str) -> None:
    """Every bracket met its tolerance, and no looser limit's bracket lies below a tighter one's."""
    for margin in margins:
        assert margin.converged(part)[0], (getattr(margin, part), getattr(margin, f"{part}_upper"))
    for tight, loose in zip(margins, margins[1:], strict=False):
        # m(tight) <= m(loose): a bracket entirely below the tighter limit's is a violation
        assert getattr(tight, part)[0] <= getattr(loose, f"{part}_upper")[0]


@pytest.mark.parametrize("part", ["force", "moment"])
def test_trifinger_margin_grows_with_the_limit(part):
    hand = load_hand("trifinger")
    margins = [disturbance_margin(home_statics(hand, limit)) for limit in LIMITS]
    assert_monotone_and_closed(margins, part)
    assert getattr(margins[-1], part)[0] > getattr(margins[0], part)[0]  # the limit binds at 0.36


def test_the_paper_hand_with_full_actuation_grows_with_the_limit():
    hand = paper_hand()
    margins = [
        disturbance_margin(home_statics(hand, limit, actuation="full"))
        for limit in (2.0, 3.0, 5.0, 10.0, None)
    ]
    assert margins[0].method.startswith("conic rays")
    assert_monotone_and_closed(margins, "force")


def test_a_triangles_distance_is_to_its_nearest_point_not_its_plane():
    rng = np.random.default_rng(7)
    a, b, c = (rng.normal(size=(200, 3)) for _ in range(3))
    nearest = _closest_to_origin(a, b, c)
    # brute force over a fine barycentric grid: never nearer than the closed form, and the
    # closed form's point is on the triangle (within the grid's spacing)
    s, t = np.meshgrid(np.linspace(0, 1, 201), np.linspace(0, 1, 201))
    keep = s + t <= 1
    s, t = s[keep], t[keep]
    grid = a[:, None] + s[None, :, None] * (b - a)[:, None] + t[None, :, None] * (c - a)[:, None]
    brute = np.linalg.norm(grid, axis=2).min(axis=1)
    found = np.linalg.norm(nearest, axis=1)
    assert np.all(found <= brute + 1e-12)
    edge = np.max(np.linalg.norm(np.stack([b - a, c - a]), axis=2), axis=0)
    assert np.all(brute - found <= edge / 200 * 1.5)  # the grid's spacing bounds the gap
    # a tiny triangle about 33 away, tilted so that its plane passes near 0
    points = np.array([[33.0, 0.0, 0.0], [33.0 + 1e-6, 1e-6, 0.0], [33.0, 0.0, 1e-9]])
    distance, _ = _planes(points, np.array([[0, 1, 2]]))
    assert distance[0] == pytest.approx(33.0, rel=1e-6)
