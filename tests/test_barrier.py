"""The batched barrier method's own pieces: where a segment enters, and the start of phase II."""

import numpy as np

from parallelgrasp.statics import barrier


def _disc_program(batch, rng):
    """min z1 subject to a disc of radius rho about (cx, cy) (one cone) and z0 > -10 (a row)."""
    centre = rng.uniform(-1.0, 1.0, size=(batch, 2))
    radius = rng.uniform(0.2, 2.0, size=batch)
    cones = np.zeros((batch, 1, 3, 2))
    cones[:, 0, 1, 0] = 1.0  # w = (rho, z0 - cx, z1 - cy)
    cones[:, 0, 2, 1] = 1.0
    offset = np.stack([radius, -centre[:, 0], -centre[:, 1]], axis=1)[:, None, :]
    linear = np.zeros((batch, 1, 2))
    linear[:, 0, 0] = 1.0
    program = barrier.ConeProgram(linear, np.full((batch, 1), 10.0), cones, offset)
    return program, centre, radius


def _inside(program, points):
    slack = np.einsum("brp,bp->br", program.linear, points) + program.linear_offset
    w = np.einsum("bkqp,bp->bkq", program.cones, points) + program.cone_offset
    return (slack > 0).all(1) & (w[..., 0] > np.linalg.norm(w[..., 1:], axis=2)).all(1)


def test_entry_finds_where_a_segment_enters_the_feasible_set():
    rng = np.random.default_rng(3)
    program, centre, radius = _disc_program(500, rng)
    inner = centre.copy()  # the disc's centre: strictly inside
    outer = centre + (radius * rng.uniform(1.5, 40.0, size=500))[:, None] * np.array([1.0, 0.0])
    alpha = barrier.entry(program, inner, outer)
    # the segment enters the disc where |outer - centre| (1 - alpha) = rho
    exact = 1.0 - radius / np.abs(outer[:, 0] - centre[:, 0])
    # the quadratic's root to rounding: a few ulps of the cone's values, relative
    assert np.allclose(alpha, exact, rtol=1e-12, atol=0.0)
    # a hair further in, every point is strictly inside; a hair further out, none is
    assert _inside(program, outer + (alpha * (1 + 1e-9))[:, None] * (inner - outer)).all()
    assert not _inside(program, outer + (alpha * (1 - 1e-9))[:, None] * (inner - outer)).any()
    # an outer point already inside: the smallest alpha
    assert (barrier.entry(program, inner, inner + 0.1 * radius[:, None]) == 1e-12).all()
    # from just inside the disc's right edge toward a point beyond its left edge: the segment
    # goes deeper first and leaves through the far side, at x = cx - rho
    for depth in (1e-7, 1e-10):
        near_edge = centre + (radius * (1.0 - depth))[:, None] * np.array([1.0, 0.0])
        far = rng.uniform(1.5, 40.0, size=500)
        beyond = centre - (radius * far)[:, None] * np.array([1.0, 0.0])
        # x(alpha) = cx - far rho + alpha rho (1 - depth + far) = cx - rho
        exact = (far - 1.0) / (far + 1.0 - depth)
        np.testing.assert_allclose(barrier.entry(program, near_edge, beyond), exact, rtol=1e-12)
    # the row z0 > cx - rho / 2 cuts the disc: walking left, the row binds first
    cut = barrier.ConeProgram(
        program.linear, (0.5 * radius - centre[:, 0])[:, None], program.cones, program.cone_offset
    )
    left = centre - (radius * rng.uniform(1.5, 40.0, size=500))[:, None] * np.array([1.0, 0.0])
    exact = 1.0 - 0.5 * radius / np.abs(left[:, 0] - centre[:, 0])
    assert np.allclose(barrier.entry(cut, inner, left), exact, rtol=1e-12, atol=0.0)


def test_centred_start_reaches_the_same_optimum():
    rng = np.random.default_rng(4)
    program, centre, radius = _disc_program(300, rng)
    start = centre + 0.5 * radius[:, None] * rng.uniform(-1.0, 1.0, size=(300, 2)) / np.sqrt(2)
    steps = {}
    optimum = {}
    for centred in (False, True):
        taken = np.zeros(300, dtype=np.int64)
        z, status = barrier.minimise(program, start, centred_start=centred, steps_taken=taken)
        assert (status == barrier.CONVERGED).all()
        optimum[centred], steps[centred] = z, taken
    # the optimum of min z1 over the disc is its lowest point (cx, cy - rho)
    lowest = centre - np.c_[np.zeros(300), radius]
    for z in optimum.values():
        assert np.abs(z[:, 1] - lowest[:, 1]).max() < 1e-8  # relative_gap 1e-9 on |z1| <= 3
    assert (steps[True] > 0).all() and (steps[False] > 0).all()


def test_a_certificate_above_is_never_below_the_optimum():
    # certify_above stops a problem once its optimum is proven above the level; the disc's
    # optimum cy - rho is known, so a certificate for a level above it would be false.
    rng = np.random.default_rng(5)
    program, centre, radius = _disc_program(400, rng)
    start = centre + 0.5 * radius[:, None] * rng.uniform(-1.0, 1.0, size=(400, 2)) / np.sqrt(2)
    optimum = centre[:, 1] - radius
    for level, expected in ((optimum - 1e-3, barrier.ABOVE), (optimum + 1e-7, barrier.CONVERGED)):
        statuses = set()
        for row in range(400):  # one level a problem: each its own call
            one = program.take(np.array([row]))
            _, status = barrier.minimise(one, start[row : row + 1], certify_above=level[row])
            statuses.add(int(status[0]))
        assert statuses == {expected}
