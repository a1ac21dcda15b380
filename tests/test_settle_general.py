"""The settle's general path (the KKT system on the closed loop) and hands with couplings."""

import io
import json

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.kinematics import inverse_kinematics, poses_to_transforms
from parallelgrasp.manipulation import Conditions, forward, play_actuators
from parallelgrasp.manipulation.loop import ClosedLoop
from parallelgrasp.manipulation.settle import settle, settle_loop, uses_fast_path
from parallelgrasp.statics import Load, hand_actuation, hand_design
from parallelgrasp.stiffness import ForceSource, PositionHeld, SeriesElastic
from parallelgrasp.workspace import home_pose

from .builders import LINKAGE_MULTIPLIER, linkage_hand, paper_hand, variant_hand

GRAVITY = Load(np.array([0.0, 0, -1, 0, 0, 0]), "object")
# A coupled joint is set from its leader after every step: only the product's rounding stays.
FOLLOWS = 1e-12


def home_start(hand):
    position, rotation = poses_to_transforms(np.array([home_pose(hand)]))
    return position[0], rotation[0]


def mechanics(hand):
    design = hand_design(hand)
    return design, hand_actuation(hand, "cable", design.ratio)


def home_coordinates(hand, actuation):
    position, rotation = home_start(hand)
    angles = inverse_kinematics(hand, position[None], rotation[None], "auto").joint_angles[0]
    return actuation.coupling.T @ angles


def follower_gap(hand, joint_angles):
    """max |theta_follower - (m theta_leader + c)| over the hand's couplings."""
    index = {name: j for j, name in enumerate(hand.joint_names)}
    angles = np.atleast_2d(joint_angles)
    return max(
        np.abs(angles[:, index[c.follower]] - (c.multiplier * angles[:, index[c.leader]]
                                               + c.offset)).max()
        for c in hand.couplings
    )  # fmt: skip


# The home grasp holds the weight with cable tensions of 2.814 and no base torque; the inputs
# are a step from there, so both paths start on the same equilibrium's branch. Tensions near
# it squeeze the object unstably; a slack one-motor hand (1.5) holds it stably.
CASES = [
    # (xacro params, actuator models, inputs as offsets from the home coordinates / efforts)
    ({"cable_motors": "1"}, [PositionHeld()] * 3 + [ForceSource()], [0.05, 0.05, 0.05, 1.5]),
    ({"cable_motors": "1"}, [PositionHeld()] * 3 + [ForceSource()], [0.03, 0.0, -0.02, 2.9]),
    ({}, [PositionHeld(), ForceSource()] * 3, [0.02, 2.8, 0.0, 2.8, -0.01, 2.85]),
    ({}, [ForceSource()] * 6, [0.0, 2.8, 0.01, 2.85, 0.0, 2.8]),
    ({}, [SeriesElastic(3.0), ForceSource()] * 3, [0.02, 2.8, 0.0, 2.8, -0.01, 2.85]),
]


@pytest.mark.parametrize(("params", "models", "offsets"), CASES)
def test_the_fast_path_is_held_to_the_general_one(params, models, offsets):
    hand = variant_hand(**params) if params else paper_hand()
    assert uses_fast_path(hand)
    design, actuation = mechanics(hand)
    home = home_coordinates(hand, actuation)
    inputs = np.array([home[i] + o if not isinstance(m, ForceSource) else o
                       for i, (m, o) in enumerate(zip(models, offsets, strict=True))])  # fmt: skip
    fast = settle(hand, inputs, models, home_start(hand), design, GRAVITY, actuation)
    general = settle_loop(hand, inputs, models, home_start(hand), design, GRAVITY, actuation)
    assert (fast.path, general.path) == ("fast", "loop")
    # both converge to 1e-11 in their residuals; the poses agree far inside that
    np.testing.assert_allclose(general.pose, fast.pose, atol=1e-9)
    np.testing.assert_allclose(general.efforts, fast.efforts, atol=1e-9)
    ours, theirs = general.stability(), fast.stability()
    assert ours.stable == theirs.stable and ours.free_dof == theirs.free_dof
    # the general path differences its balance (step 1e-6: truncation ~1e-12, rounding
    # ~1e-10 of the forces); the fast path's stiffness is closed form
    np.testing.assert_allclose(ours.eigenvalues, theirs.eigenvalues, rtol=1e-6, atol=1e-8)
    if ours.free_dof:
        # the same free motions: the projectors onto them agree
        np.testing.assert_allclose(ours.free_basis @ ours.free_basis.T,
                                   theirs.free_basis @ theirs.free_basis.T, atol=1e-7)  # fmt: skip


def coupled_settle(inputs, models=None):
    hand = linkage_hand()
    design, actuation = mechanics(hand)
    models = models or [ForceSource()] * actuation.count
    return hand, settle(hand, np.array(inputs), models, home_start(hand), design, GRAVITY,
                        actuation)  # fmt: skip


UNEVEN = [0.02, 3.0, 0.0, 3.3, -0.01, 2.8]  # base torques and cable tensions
ELASTIC = [SeriesElastic(5.0)] * 6  # every actuator a spring of 5 about its input


def elastic_inputs(hand):
    """Rest coordinates: the home grasp's, the cables pulled 0.4 rad past it (2 units)."""
    _, actuation = mechanics(hand)
    return home_coordinates(hand, actuation) + np.array([0.01, 0.4, 0.0, 0.4, 0.0, 0.4])


def test_a_linkage_coupled_hand_settles_with_every_joint_on_its_leader():
    hand, settled = coupled_settle(UNEVEN)
    assert not uses_fast_path(hand) and settled.path == "loop"
    assert hand.coordinates.count == 6
    assert follower_gap(hand, settled.joint_angles) <= FOLLOWS
    assert np.abs(settled.pose - home_pose(hand)).max() > 1e-3  # it moved off the home grasp
    statics = settled.statics()
    # the grasp problem's own rows hold at the settled grasp with the given efforts
    matrix, rhs = statics.problem.equality_system()
    wrenches = np.nan_to_num(statics.fingertip_forces[0])  # point contacts: palm-frame forces
    frames = statics.problem.frames[0]
    components = np.einsum("kij,kj->ki", frames, wrenches).ravel()
    unknowns = np.r_[components, settled.efforts]
    assert np.abs(matrix[0] @ unknowns - rhs[0]).max() <= 1e-9
    assert (statics.normal_forces[0] > 0).all()  # the cables out-pull the springs: they press
    # the tips stay on the contacts (Pinocchio's own kinematics of the settled q)
    loop = ClosedLoop(hand, statics.actuation)
    q = loop.configuration(settled.joint_angles, settled.position, settled.rotation)
    residual, _ = loop.evaluate(q, settled.coordinates)
    assert np.abs(residual).max() <= 1e-10


def potential(design, actuation, models, inputs, loop, q):
    """Springs, actuators and the weight at the centre: V = 1/2 K d^2 + V_actuators - f.p.

    A force source of effort e stores ``-e s``, a series-elastic actuator ``k (u - s)^2 / 2``.
    """
    angles, position, _ = loop.split(q)
    coordinates = actuation.coupling.T @ angles
    value = 0.5 * np.sum(design.stiffness * (angles - design.rest_angles) ** 2)
    for model, given, s in zip(models, inputs, coordinates, strict=True):
        value += 0.5 * model.stiffness * (given - s) ** 2 if model.stiffness else -given * s
    return value - GRAVITY.wrench[:3] @ position


def on_manifold(loop, q):
    """q pulled back onto the loop (Gauss-Newton, least norm, on the loop rows only)."""
    targets = np.zeros(loop.actuation.count)
    for _ in range(20):
        residual, jacobian = loop.evaluate(q, targets)
        gaps, rows = residual[: loop.loop_rows], jacobian[: loop.loop_rows]
        if np.abs(gaps).max() <= 1e-14:
            break
        q = loop.advance(q, -np.linalg.lstsq(rows, gaps, rcond=None)[0])
    return q


def second_differences(hand, models, inputs, settled, seed=5):
    """First and second differences of the potential along the manifold's tangent directions.

    The directions are the loop's null space (with nothing held: every tangent) and random
    combinations of it; each displaced q is pulled back onto the loop before V is read.
    """
    design, actuation = mechanics(hand)
    loop = ClosedLoop(hand, actuation)
    q = loop.configuration(settled.joint_angles, settled.position, settled.rotation)
    _, jacobian = loop.evaluate(q, np.zeros(actuation.count))
    free = np.linalg.svd(jacobian[: loop.loop_rows])[2][loop.loop_rows :].T  # (15, 3) tangent
    centre = potential(design, actuation, models, inputs, loop, q)
    h = 1e-4  # second differences: truncation ~h^2, rounding ~1e-16 / h^2 = 1e-8
    directions = [*free.T, *(free @ np.random.default_rng(seed).normal(size=(3, 4))).T]
    slopes, curvatures = [], []
    for direction in directions:
        direction = direction / np.linalg.norm(direction)
        ahead, behind = (potential(design, actuation, models, inputs, loop,
                                   on_manifold(loop, loop.advance(q, s * h * direction)))
                         for s in (1.0, -1.0))  # fmt: skip
        slopes.append((ahead - behind) / (2 * h))
        curvatures.append((ahead + behind - 2 * centre) / h**2)
    return np.array(slopes), np.array(curvatures)


def test_a_stable_coupled_settle_is_a_minimum_of_the_potential_on_the_manifold():
    hand = linkage_hand()
    inputs = elastic_inputs(hand)
    _, settled = coupled_settle(inputs, ELASTIC)
    assert np.abs(settled.pose - home_pose(hand)).max() > 1e-3
    stability = settled.stability()
    assert stability.stable and stability.free_dof == 3
    slopes, curvatures = second_differences(hand, ELASTIC, inputs, settled)
    assert np.abs(slopes).max() <= 1e-7  # stationary along the manifold
    assert curvatures.min() > 1e-3  # and a minimum in every direction tried


def test_an_unstable_coupled_settle_is_no_minimum_of_the_potential():
    hand, settled = coupled_settle(UNEVEN)  # constant cable tensions squeeze it
    stability = settled.stability()
    assert not stability.stable and stability.eigenvalues[0] < 0
    slopes, curvatures = second_differences(hand, [ForceSource()] * 6, UNEVEN, settled)
    assert np.abs(slopes).max() <= 1e-7
    assert curvatures.min() < -1e-3  # the potential falls along some motion of the loop


def test_forward_and_playback_of_a_coupled_hand_keep_the_coupling():
    hand, settled = coupled_settle(UNEVEN)
    conditions = Conditions(load=GRAVITY)
    answer = forward(hand, settled.coordinates, None, conditions)
    np.testing.assert_allclose(answer.solution.pose, settled.pose, atol=1e-9)
    assert follower_gap(hand, answer.solution.joint_angles) <= FOLLOWS
    # a consistent actuator path (six coordinates for three DoF): the coordinates of grasps
    # settled as the efforts go from even tensions (the home grasp holds) to the uneven ones
    even = np.array([0.0, 3.0] * 3)
    path = np.array([coupled_settle(even + t * (np.array(UNEVEN) - even))[1].coordinates
                     for t in np.linspace(0.0, 1.0, 4)])  # fmt: skip
    played = play_actuators(hand, path, None, conditions)
    assert np.isfinite(played.joint_angles).all()
    assert follower_gap(hand, played.joint_angles) <= FOLLOWS
    np.testing.assert_allclose(played.positions[-1], settled.position, atol=1e-9)


def test_the_ik_and_the_viewer_frames_of_a_coupled_hand_keep_the_coupling():
    from parallelgrasp.viewer import GraspViewer

    hand = linkage_hand()
    position, rotation = home_start(hand)
    ik = inverse_kinematics(hand, position[None], rotation[None], "auto")
    assert ik.reachable[0] and follower_gap(hand, ik.joint_angles) <= FOLLOWS
    with GraspViewer(hand, serve=False, messages=io.StringIO()) as viewer:
        frames = viewer.show(home_pose(hand))
    assert frames is not None and follower_gap(hand, frames.joint_angles) <= FOLLOWS


def test_settle_of_a_coupled_hand_from_the_command_line(capsys):
    hand = linkage_hand()
    offset = hand.couplings[0].offset
    code = main([
        "settle", "--set", f"joint3_mimic={LINKAGE_MULTIPLIER}", "--set",
        f"joint3_mimic_offset={offset!r}", "--efforts", *map(str, UNEVEN), "--json",
    ])  # fmt: skip
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    _, settled = coupled_settle(UNEVEN)
    np.testing.assert_allclose(out["pose"], settled.pose, atol=1e-12)
    assert out["stable"] is settled.stability().stable is False  # squeezed: it will not stay
    assert out["feasible"] == bool(settled.statics().feasible[0])
    np.testing.assert_allclose(out["eigenvalues"], settled.stability().eigenvalues, atol=1e-12)
    assert follower_gap(hand, np.array(out["joint_angles"])) <= FOLLOWS


def test_settle_refuses_a_structure_in_one_line(capsys):
    assert main(["settle", "--model", "romeo_left", "--efforts", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "structure" in err and len(err.splitlines()) == 1
