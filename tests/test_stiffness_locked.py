"""Position-held base motors simulated as locked joints of a reduced Pinocchio model.

The prediction is the restricted problem ``K_r y = omega^2 M_r y`` on the motions the held
motors leave free; the simulation moves the reduced model (the base joints fixed at their
equilibrium angles, the cables at constant tension) and measures the lowest mode's coordinate.
"""

import json

import numpy as np
import pinocchio as pin
import pytest

from parallelgrasp.cli import main
from parallelgrasp.dynamics import (
    check_modes,
    displaced_pose,
    grasp_modes,
    reflected_inertia,
    simulated_chain,
)
from parallelgrasp.errors import InvalidInput
from parallelgrasp.kinematics import inverse_kinematics, rotation_matrices
from parallelgrasp.kinematics.ik import contact_constraints
from parallelgrasp.statics import PAPER_LOAD, solve_statics
from parallelgrasp.stiffness import actuator_models, grasp_stability
from parallelgrasp.workspace import grasp_jacobians

from .builders import paper_hand

HELD_BASES = "position,force,position,force,position,force"  # base motors held, cables pulling
# Stable with the bases held (lowest restricted frequency about 1.8 rad/s) and unstable with
# every actuator a force source: the lock is what holds it.
STABLE = (0.0, 0.0, 1.3, 0.0, 0.0, -0.15)
# The docs' example pose: unstable under HELD_BASES (the cable tensions squeeze it).
SQUEEZED = (0.1, 0.0, 1.0, 0.0, 0.2, 0.0)
# 2 % for a frequency. What the run measures: zero crossings of the mode's coordinate over two
# periods, started at 1e-4 (largest scaled coordinate). Its own error is far smaller: symplectic
# Euler at 200 steps a period of the fastest mode shifts omega by (omega dt)^2 / 24 < 5e-5, the
# amplitude's nonlinear shift is O(1e-8), and the start, closed onto the loop by moving the
# object by O(amplitude^2), puts 1e-4 of the start in other modes (a crossing moved by 1e-4 of
# a period). Free base joints instead would give no oscillation at all (unstable).
FREQUENCY_TOLERANCE = 0.02
# The fit of log|c| from s t = 2 while |c| < 100 |c(0)|: cosh's bias under 0.5 %, the other
# departing mode (rate 5.4 against 9.6) adds under 1 %, the nonlinear terms at 1e-2 about 1 %.
GROWTH_TOLERANCE = 0.03


def grasp(pose, models=HELD_BASES):
    """The statics, stability, joint angles, rotation, inertia and modes of one pose."""
    hand = paper_hand()
    pose = np.asarray(pose, dtype=float)
    rotation = rotation_matrices(pose[3:4], pose[4:5], pose[5:6])
    ik = inverse_kinematics(hand, pose[None, :3], rotation, method="pinocchio")
    assert ik.reachable[0]
    jacobians, screws = grasp_jacobians(hand, ik.joint_angles, "pinocchio")
    statics = solve_statics(hand, ik.joint_angles, screws, pose[None, :3], ik.contact_points,
                            None, PAPER_LOAD, jacobians=jacobians)  # fmt: skip
    models = actuator_models(models, statics.actuation)
    stability = grasp_stability(statics, models)
    angles = ik.joint_angles[0]
    inertia = reflected_inertia(hand, angles, pose[:3], rotation[0])
    return statics, models, stability, angles, rotation[0], inertia


def run_json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_locked_joints_keep_their_angles_in_the_reduced_model():
    hand = paper_hand()
    rng = np.random.default_rng(4)
    equilibrium = rng.uniform(0.2, 1.4, hand.joint_count)
    bases = [0, 3, 6]
    chain = simulated_chain(hand, bases, equilibrium)
    assert chain.model.nv == hand.model.nv - 3 and list(np.flatnonzero(chain.locked)) == bases
    full_data, reduced_data = hand.model.createData(), chain.model.createData()
    names = {frame.name for frame in chain.model.frames} & {f.name for f in hand.model.frames}
    assert {f.tip_frame for f in hand.fingers} <= names
    for _ in range(3):
        # other angles asked of the locked joints are not taken: the lock holds them
        asked = rng.uniform(0.2, 1.4, hand.joint_count)
        pose = np.r_[rng.normal(0, 0.1, 2), 1.2, pin.Quaternion(pin.exp3(rng.normal(0, 0.2, 3)))
                     .coeffs()]  # fmt: skip
        q = chain.configuration(asked, pose)
        angles = chain.joint_angles(q)
        assert np.array_equal(angles[bases], equilibrium[bases])
        pin.framesForwardKinematics(chain.model, reduced_data, q)
        pin.framesForwardKinematics(hand.model, full_data, hand.configuration(angles, pose))
        for name in names:
            reduced = reduced_data.oMf[chain.model.getFrameId(name)]
            full = full_data.oMf[hand.model.getFrameId(name)]
            assert np.abs(reduced.homogeneous - full.homogeneous).max() < 1e-12, name
        # the contact constraints rebuilt on the reduced model give the full model's gaps
        gaps = []
        pin.forwardKinematics(chain.model, reduced_data, q)
        for constraint, data in chain.constraints():
            constraint.calc(chain.model, reduced_data, data)
            gaps.append(data.c1Mc2.translation.copy())
        pin.forwardKinematics(hand.model, full_data, hand.configuration(angles, pose))
        for (constraint, data), gap in zip(contact_constraints(hand), gaps, strict=True):
            constraint.calc(hand.model, full_data, data)
            assert np.abs(data.c1Mc2.translation - gap).max() < 1e-12
            assert np.abs(gap).max() > 1e-3  # an open loop: the comparison means something


def test_the_restricted_inertia_is_the_reduced_model_s_kinetic_energy():
    hand = paper_hand()
    statics, models, stability, angles, rotation, inertia = grasp(STABLE)
    modes = grasp_modes(stability, 0, inertia)
    assert stability.free_dof[0] == 3 and len(modes.squared) == 3
    chain = simulated_chain(hand, [0, 3, 6], angles)
    pose = np.r_[STABLE[:3], pin.Quaternion(rotation).coeffs()]
    q = chain.configuration(angles, pose)
    data = chain.model.createData()
    pin.computeJointJacobians(chain.model, data, q)
    rows = []
    for constraint, constraint_data in chain.constraints():
        constraint.calc(chain.model, data, constraint_data)
        rows.append(pin.getConstraintJacobian(chain.model, data, constraint, constraint_data))
    jacobian = np.vstack(rows)  # (9, 12): six free finger joints, the object

    def reduced_velocity(x):
        """The reduced model's v for the object's x_dot = (dp_dot, dphi_dot), fingers following."""
        v = np.zeros(chain.model.nv)
        v[chain.object_v] = np.r_[rotation.T @ x[:3], rotation.T @ x[3:]]
        object_part = jacobian[:, chain.object_v] @ v[chain.object_v]
        v[chain.finger_v] = np.linalg.lstsq(jacobian[:, chain.finger_v], -object_part,
                                            rcond=None)[0]  # fmt: skip
        # the mode is a motion the locked bases allow: the loop closes without them
        assert np.abs(jacobian @ v).max() < 1e-10
        return v

    velocities = [reduced_velocity(mode) for mode in modes.modes.T]
    for i, v in enumerate(velocities):  # unit M-norm: kinetic energy 1/2 at unit rate
        assert pin.computeKineticEnergy(chain.model, data, q, v) == pytest.approx(0.5, rel=1e-9)
        for w in velocities[i + 1 :]:  # M_r-orthogonal: no cross term in the reduced model
            energy = pin.computeKineticEnergy(chain.model, data, q, v + w)
            assert energy == pytest.approx(1.0, rel=1e-9)


def test_a_held_base_grasp_oscillates_at_the_restricted_frequency(capsys):
    pose = [str(v) for v in STABLE]
    plain = run_json(capsys, "stiffness", "--pose", *pose)
    assert plain["stable"] is False  # with free bases the cables' squeeze tips it
    out = run_json(capsys, "stiffness", "--pose", *pose, "--actuator-model", HELD_BASES,
                   "--simulate", "8")  # fmt: skip
    assert out["stable"] and out["free_dof"] == 3
    sim = out["simulation"]
    assert sim["kind"] == "frequency" and sim["predicted"] == out["frequencies"][0]
    assert sim["measured"] is not None
    assert abs(sim["relative_difference"]) < FREQUENCY_TOLERANCE
    assert sim["measured"] == pytest.approx(sim["predicted"], rel=FREQUENCY_TOLERANCE)
    # the restricted frequency is not one of the free-base problem's: the lock is in the run
    others = np.sqrt(np.abs(np.linalg.eigvals(
        np.linalg.solve(np.asarray(plain["inertia_matrix"]), np.asarray(plain["stiffness_matrix"]))
    )))  # fmt: skip
    assert np.abs(others - sim["measured"]).min() > 0.2 * sim["measured"]
    assert sim["max_loop_residual"] < 1e-8
    assert 8 * sim["predicted"] / (2 * np.pi) >= 2  # two periods measured


def test_a_squeezed_held_base_grasp_departs_at_its_rate(capsys):
    # the docs' example command, verbatim
    out = run_json(capsys, "stiffness", "--pose", "0.1", "0", "1.0", "0", "0.2", "0",
                   "--actuator-model", HELD_BASES, "--simulate", "2")  # fmt: skip
    assert out["stable"] is False and out["eigenvalues"][0] < 0
    sim = out["simulation"]
    assert sim["kind"] == "growth rate" and sim["predicted"] == out["departure_rates"][0]
    assert sim["measured"] is not None
    assert abs(sim["relative_difference"]) < GROWTH_TOLERANCE
    displacement = np.abs(np.asarray(sim["displacement"])).max(axis=1)
    assert displacement[-1] > 100 * displacement[0]  # it grows


def test_the_simulated_motion_is_the_full_model_s_with_the_bases_fixed():
    hand = paper_hand()
    statics, models, stability, angles, rotation, inertia = grasp(STABLE)
    modes = grasp_modes(stability, 0, inertia)
    check = check_modes(hand, statics, angles, rotation, modes, inertia, models, 1.0)
    assert check.kind == "frequency"
    position = np.asarray(STABLE[:3])
    assert np.abs(check.displacement).max() > 1e-5  # it moves: a stuck object would pass too
    for displacement in check.displacement[:: len(check.displacement) // 5]:
        moved_p, moved_r = displaced_pose(position, rotation, displacement)
        # the full model's fingers on the moved object have their bases at the equilibrium's
        # angles: the reduced model moved the object only as the locked hand lets it
        ik = inverse_kinematics(hand, moved_p[None], moved_r[None], method="pinocchio")
        assert ik.reachable[0]
        assert np.abs(ik.joint_angles[0][[0, 3, 6]] - angles[[0, 3, 6]]).max() < 1e-9


@pytest.mark.parametrize("models", ["position", "force,position,force,position,force,position"])
def test_a_held_cable_is_refused_in_one_line(capsys, models):
    argv = ["stiffness", "--pose", *map(str, STABLE), "--actuator-model", models]
    assert main([*argv, "--simulate", "1"]) == 2
    err = capsys.readouterr().err
    assert "position-held finger1_cable_motor drives 2 joints (a cable)" in err
    assert len(err.strip().splitlines()) == 1


def test_bad_locks_are_refused():
    hand = paper_hand()
    with pytest.raises(InvalidInput, match="joint index 9 outside 0..8"):
        simulated_chain(hand, [9], np.zeros(hand.joint_count))
    with pytest.raises(InvalidInput, match="needs the angles they keep"):
        simulated_chain(hand, [0])
    unlocked = simulated_chain(hand)  # nothing locked: the hand's own model, gravity off
    assert unlocked.model.nv == hand.model.nv and not unlocked.locked.any()
    assert np.allclose(unlocked.model.gravity.vector, 0) and not np.allclose(
        hand.model.gravity.vector, 0
    )
