"""The physics engine: the grasp's statics held in unilateral frictional contact (Pinocchio).

The statics and the engine are independent computations: the statics solve the grasp
problem (eq. 6 for the paper's hand), the engine Pinocchio's NCP with the fingers' and the
object's inertia. At rest, the first step's sticking forces are the unique forces that keep
every contact point still, which are the statics' where the contact forces are determinate;
the solver's tolerance (1e-12 in force units) leaves them equal to about 1e-10 relative,
hence the tests' bound of 1e-6.
"""

import numpy as np
import pytest

from parallelgrasp import inverse_kinematics, solve_statics
from parallelgrasp.errors import InvalidInput, SolverFailure
from parallelgrasp.kinematics import resolve_method
from parallelgrasp.physics import (
    LoadStep,
    confirm_first_steps,
    friction_only_infeasible,
    simulate_hold,
    step_count,
)
from parallelgrasp.physics import engine as physics_engine
from parallelgrasp.statics import Design, hand_design
from parallelgrasp.workspace import grasp_jacobians
from tests.builders import paper_hand, random_reachable_poses, workspace_poses

HOME = (np.array([[0.0, 0.0, 1.15]]), np.eye(3)[None])


def statics_of(hand, positions, rotations, design=None, load=None):
    """The IK and the statics of N poses (the paper's load unless given)."""
    design = design or hand_design(hand)
    ik = inverse_kinematics(hand, positions, rotations)
    jacobians, screws = grasp_jacobians(hand, ik.joint_angles, resolve_method(hand, "auto"))
    options = {} if load is None else {"load": load}
    statics = solve_statics(hand, ik.joint_angles, screws, positions, ik.contact_points, design,
                            jacobians=jacobians, **options)  # fmt: skip
    return ik, statics, design


def hold(hand, ik, statics, design, rotations, row=0, duration=1e-3, dt=1e-3, **options):
    return simulate_hold(hand, statics, design, ik.joint_angles[row], rotations[row], duration,
                         dt, row=row, **options)  # fmt: skip


def test_friction_is_set_on_every_constraint_and_read_back():
    hand = paper_hand()
    for mu in (hand_design(hand).friction, 0.3):  # the model's 0.7, and another; never 0.5
        design = Design(**{**hand_design(hand).__dict__, "friction": mu})
        ik, statics, _ = statics_of(hand, *HOME, design)
        run = hold(hand, ik, statics, design, HOME[1])
        assert run.frictions.shape == (3,)
        np.testing.assert_array_equal(run.frictions, mu)


def test_cone_axis_is_the_inward_normal():
    import pinocchio as pin

    from parallelgrasp.physics import frictional_contacts

    hand = paper_hand()
    positions, rotations = workspace_poses(hand, 3, seed=4)
    ik, statics, _ = statics_of(hand, positions, rotations)
    for row in range(3):
        q = hand.configuration(ik.joint_angles[row], np.r_[positions[row], pin.Quaternion(
            rotations[row]).coeffs()])  # fmt: skip
        model = hand.model
        data = model.createData()
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        contacts = frictional_contacts(hand, model, data, statics.problem.frames[row],
                                       ik.contact_points[row], 0.7)  # fmt: skip
        for k, constraint in enumerate(contacts.models):
            inner = constraint.extract()
            for joint, placement in ((inner.joint1_id, inner.joint1_placement),
                                     (inner.joint2_id, inner.joint2_placement)):  # fmt: skip
                palm_from_contact = data.oMi[joint] * placement
                inward = positions[row] - ik.contact_points[row, k]
                inward /= np.linalg.norm(inward)
                np.testing.assert_allclose(palm_from_contact.rotation[:, 2], inward, atol=1e-12)
                np.testing.assert_allclose(palm_from_contact.translation,
                                           ik.contact_points[row, k], atol=1e-12)  # fmt: skip


def test_first_step_forces_equal_the_statics_at_feasible_grasps():
    hand = paper_hand()
    positions, rotations = random_reachable_poses(hand, 40, seed=11, spread=0.15)
    positions = np.r_[HOME[0], positions]
    rotations = np.r_[HOME[1], rotations]
    ik, statics, design = statics_of(hand, positions, rotations)
    rows = np.flatnonzero(statics.feasible)
    assert len(rows) >= 5  # enough feasible grasps to mean something
    for row in rows:
        run = hold(hand, ik, statics, design, rotations, row, duration=5e-3)
        assert run.undetermined == 0  # the paper's hand: determinate forces
        assert run.first_step_difference() < 1e-6, row
        assert run.first_slip is None and run.max_slip_speed < 1e-9
        assert not run.separated.any()


def friction_only_rows(hand, count=40, seed=5):
    """Poses infeasible by friction alone (solved, cables pulling) among workspace poses."""
    positions, rotations = workspace_poses(hand, count, seed=seed)
    ik, statics, design = statics_of(hand, positions, rotations)
    return ik, statics, design, rotations, np.flatnonzero(friction_only_infeasible(statics))


def test_a_grasp_infeasible_by_friction_alone_slides():
    hand = paper_hand()
    ik, statics, design, rotations, rows = friction_only_rows(hand)
    assert len(rows) >= 3
    kinds = set()
    for row in rows:
        assert statics.cable_positive[row].all() and not statics.in_friction_cone[row].all()
        run = hold(hand, ik, statics, design, rotations, row, duration=0.02)
        assert run.first_slip is not None and not run.sticks
        slip = run.first_slip
        k = slip.contact
        force, velocity = run.contact_forces[-1, k], run.contact_velocities[-1, k]
        scale = np.abs(run.contact_forces[-1]).max()
        kinds.add(slip.kind)
        # Coulomb's law as the NCP states it, solved to 1e-12 of the force scale: a separating
        # contact carries no force; a sliding one's sits on its cone's edge, against the slip
        if slip.kind == "separate":
            assert velocity[2] > 0 and np.abs(force).max() < 1e-6 * scale, row
        else:
            assert slip.kind == "slip" and np.linalg.norm(velocity[:2]) > 0, row
            assert abs(run.margins[-1, k]) < 1e-6, row
            assert force[:2] @ velocity[:2] < 0, row
    assert kinds == {"slip", "separate"}  # both laws are exercised by these grasps


@pytest.mark.parametrize("factor", [0.8, 1.25, 1 - 1e-4, 1 + 1e-4])
def test_less_friction_than_the_grasp_needs_makes_the_home_grasp_slide(factor):
    # 1 +- 1e-4 puts the forces 1e-5 from the cone's edge (friction margin): still beyond the
    # stated agreement threshold (1e-6), so engine and statics must agree there too
    hand = paper_hand()
    ik, statics, design = statics_of(hand, *HOME)
    forces = statics.contact_wrenches[0]
    needed = float(np.max(np.hypot(forces[:, 1], forces[:, 2]) / forces[:, 0]))
    for mu, slides in ((factor * needed, factor < 1),):
        design_mu = Design(**{**design.__dict__, "friction": mu})
        ik, statics, _ = statics_of(hand, *HOME, design_mu)
        run = hold(hand, ik, statics, design_mu, HOME[1], duration=0.01)
        assert (run.first_slip is not None) == slides, mu
        assert bool(statics.feasible[0]) != slides


def test_a_load_step_acts_from_its_time_on():
    hand = paper_hand()
    ik, statics, design = statics_of(hand, *HOME)
    at = 0.005
    step = LoadStep(np.array([3.0, 0.0, 0.0, 0.0, 0.0, 0.0]), at)
    run = hold(hand, ik, statics, design, HOME[1], duration=0.05, load_step=step)
    before = run.times <= at
    assert before.sum() >= 4
    np.testing.assert_allclose(run.contact_forces[before], run.contact_forces[:1].repeat(
        before.sum(), axis=0), rtol=0, atol=1e-9)  # fmt: skip
    assert np.abs(run.contact_forces[~before][0] - run.contact_forces[0]).max() > 0.1
    assert run.first_slip is None or run.first_slip.time > at


def test_first_step_agreement_on_sampled_grasps():
    hand = paper_hand()
    positions, rotations = random_reachable_poses(hand, 60, seed=21, spread=0.25)
    ik, statics, design = statics_of(hand, positions, rotations)
    feasible = np.flatnonzero(statics.feasible)
    infeasible = np.flatnonzero(friction_only_infeasible(statics))
    rows = np.r_[feasible, infeasible]
    expected = np.r_[np.ones(len(feasible), bool), np.zeros(len(infeasible), bool)]
    check = confirm_first_steps(hand, statics, design, ik.joint_angles, rotations, rows,
                                expected)  # fmt: skip
    far = check.far()
    assert far.sum() >= 10
    assert check.agrees[far].all()
    assert np.all(check.force_differences[check.expected_stick] < 1e-6)


def test_bad_steps_and_durations_are_refused():
    with pytest.raises(InvalidInput, match="positive finite step"):
        step_count(0.1, 0.0)
    with pytest.raises(InvalidInput, match="positive finite step"):
        step_count(0.1, -1e-3)
    with pytest.raises(InvalidInput, match="longer than the duration"):
        step_count(0.01, 0.1)
    with pytest.raises(InvalidInput, match=r"more than the 100000 allowed; it would take about"):
        step_count(1000.0, 1e-3)
    assert step_count(0.1, 1e-3) == 100


def test_a_solver_that_does_not_converge_is_said(monkeypatch):
    hand = paper_hand()
    ik, statics, design = statics_of(hand, *HOME)
    monkeypatch.setattr(physics_engine, "MAX_ITERATIONS", 1)
    with pytest.raises(SolverFailure, match=r"did not converge at t = 0 .* iterations\)$"):
        hold(hand, ik, statics, design, HOME[1])  # no flag named: the caller words the advice


def test_a_sample_whose_solver_does_not_converge_is_counted_not_raised(monkeypatch):
    from parallelgrasp.commands.confirm import check_json, check_text

    hand = paper_hand()
    positions, rotations = random_reachable_poses(hand, 20, seed=21, spread=0.25)
    ik, statics, design = statics_of(hand, positions, rotations)
    feasible = np.flatnonzero(statics.feasible)[:2]
    infeasible = np.flatnonzero(friction_only_infeasible(statics))[:1]
    assert len(feasible) == 2 and len(infeasible) == 1
    rows = np.r_[feasible, infeasible]
    expected = np.array([True, True, False])
    real, limit = physics_engine.ContactStepper.step, physics_engine.MAX_ITERATIONS
    calls = []

    def fails_at_the_first_row(self, *args):  # the first sample's solver stops at 1 iteration
        calls.append(None)
        self.settings.max_iterations = 1 if len(calls) == 1 else limit
        return real(self, *args)

    monkeypatch.setattr(physics_engine.ContactStepper, "step", fails_at_the_first_row)
    check = confirm_first_steps(hand, statics, design, ik.joint_angles, rotations, rows,
                                expected)  # fmt: skip
    np.testing.assert_array_equal(check.converged, [False, True, True])
    assert not check.agrees[0] and not check.disagrees[0]
    assert check.agrees[1:].all()
    out = check_json(check, np.arange(len(positions)), positions)
    assert out["feasible"]["unconverged"] == 1 and out["feasible"]["agree"] == 1
    assert out["friction_infeasible"]["unconverged"] == 0
    assert out["disagreements"] == []
    assert np.isfinite(out["max_force_difference"])
    assert "1 of 2 feasible grasps stick (1 where the contact solver did not converge)" in (
        check_text(out)
    )


def test_the_report_section_tables_both_slices_and_the_paper_designs(tmp_path):
    import io

    from parallelgrasp.report.common import Progress
    from parallelgrasp.report.physics import FIGURE, physics_section

    section = physics_section(paper_hand(), {"orientation": 11, "position": 7},
                              Progress(3, io.StringIO()), tmp_path)  # fmt: skip
    assert [(r["slice"], r["design"]) for r in section["rows"]] == [
        (s, d) for s in ("orientation", "position") for d in ("eq14", "eq15", "eq16")
    ]
    assert (tmp_path / FIGURE).stat().st_size > 0
    for row in section["rows"]:
        for key in ("feasible", "friction_infeasible"):
            counts = row[key]
            assert counts["far_from_edge"] > 0, (row["slice"], key)
            assert counts["far_agree"] >= 0.99 * counts["far_from_edge"], (row["slice"], key)
    assert "| orientation | eq14 |" in section["markdown"]
    # the stated step and torque limit are the run's own
    assert {row["dt"] for row in section["rows"]} == {1e-3}
    assert "First step (dt = 0.001)" in section["markdown"]
    limits = {row["torque_limit"] for row in section["rows"]}
    assert len(limits) == 1
    (limit,) = limits
    stated = "no torque limit" if limit is None else f"within the torque limit {limit:g}"
    assert stated in section["markdown"]
