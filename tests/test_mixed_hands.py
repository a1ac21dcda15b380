"""Fingers of different joint counts in one hand: the bundled G1 hand (a three-joint thumb and
two two-joint fingers), its mobility, statics checked by virtual work, and the commands."""

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from parallelgrasp.cli import main
from parallelgrasp.errors import InvalidInput, ModelError
from parallelgrasp.kinematics import (
    contact_constraint_residual,
    grasp_mobility,
    inverse_kinematics,
    rotation_matrices,
)
from parallelgrasp.model import load_hand, packages
from parallelgrasp.statics import Load, solve_statics
from parallelgrasp.workspace import deficient_mobility, grasp_jacobians, home_pose

from .builders import paper_hand

G1_URDF = "robots/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf"


@pytest.fixture(scope="module")
def g1():
    return load_hand("g1")


@pytest.fixture(scope="module")
def home_grasp(g1):
    pose = home_pose(g1)
    positions, rotations = pose[None, :3], rotation_matrices(pose[3:4], pose[4:5], pose[5:6])
    ik = inverse_kinematics(g1, positions, rotations, method="pinocchio")
    assert ik.reachable[0]
    jacobians, screws = grasp_jacobians(g1, ik.joint_angles, "pinocchio")
    assert screws is None  # not every finger has three joints
    load = Load(np.concatenate([g1.weight, np.zeros(3)]))
    result = solve_statics(
        g1, ik.joint_angles, None, positions, ik.contact_points, load=load,
        jacobians=jacobians, torque_limit=g1.torque_limit,
    )  # fmt: skip
    return positions, rotations, ik, jacobians, result


def test_the_g1_hand_is_cut_from_the_humanoid_at_its_palm(g1):
    assert g1.finger_joint_counts == (3, 2, 2) and g1.uniform_joints is None
    assert g1.max_joints == 3 and [len(c) for c in g1.finger_columns] == [3, 2, 2]
    with pytest.raises(ModelError, match="3\\+2\\+2 joints"):
        g1.joints_per_finger  # noqa: B018  code that needs one count must not guess
    # Only the hand's seven joints and the object's free joint: no leg, arm or waist.
    assert g1.model.njoints == 1 + 7 + 1
    # Default torque limits: the URDF's effort limits, read here straight from the file.
    root = ET.parse(packages.robot_data_share() / G1_URDF).getroot()
    efforts = {
        j.get("name"): float(j.find("limit").get("effort"))
        for j in root.iter("joint")
        if j.find("limit") is not None
    }
    assert g1.torque_limit == tuple(efforts[name] for name in g1.joint_names)
    assert len(set(g1.torque_limit)) == 2  # they differ: a per-actuator limit


def test_a_finger_group_is_a_hand_of_one_joint_count(g1):
    groups = g1.finger_groups()
    assert [fingers for fingers, _ in groups] == [(0,), (1, 2)]
    for fingers, sub in groups:
        assert sub.finger_count == len(fingers)
        assert sub.joint_names == tuple(j for k in fingers for j in g1.fingers[k].joint_names)
        np.testing.assert_array_equal(sub.contact_points, g1.contact_points[list(fingers)])
    assert g1.finger_groups()[1][1] is groups[1][1]  # cached: the IK's seed tables are reused
    assert paper_hand().finger_groups()[0][0] == (0, 1, 2)


def test_g1_mobility_counts_and_ranks(home_grasp, g1):
    positions, _, ik, jacobians, _ = home_grasp
    mobility = grasp_mobility(jacobians[0], g1.finger_joint_counts, ik.contact_points[0],
                              positions[0])  # fmt: skip
    assert mobility.grubler == 6 - 3 * 3 + 7
    # The two planar fingers move in parallel planes whose normal joins their contacts, so
    # their two constraints on the object are one: rank 8, not 9, and 5 object DoF.
    assert (mobility.constraint_rank, mobility.object_dof, mobility.self_motions) == (8, 5, 0)
    thumb, index, middle = mobility.fingers
    assert thumb.rank == 3 and len(thumb.constrained) == 0
    for finger, part in zip(g1.fingers[1:], (index, middle), strict=True):
        assert part.rank == 2 and part.constrained.shape == (1, 3)
        k = g1.fingers.index(finger)
        # J_k^T u = 0: a force along u reaches no joint of the finger.
        np.testing.assert_allclose(jacobians[0, k, :3, :2].T @ part.constrained[0], 0, atol=1e-14)
    assert deficient_mobility(g1) is not None and deficient_mobility(paper_hand()) is None


def _moved(positions, rotations, twist, epsilon):
    """Poses moved by the twist ``(v, w)`` (velocity of the point at the palm origin)."""
    v, w = twist[:3], twist[3:]
    angle = np.linalg.norm(w) * epsilon
    axis = w / np.linalg.norm(w) if angle else np.zeros(3)
    cross = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    turn = np.eye(3) + math.sin(angle) * cross + (1 - math.cos(angle)) * cross @ cross
    return positions @ turn.T + epsilon * v, np.einsum("ij,njk->nik", turn, rotations)


def _constraint_jacobian(hand, angles, positions, rotations, step=1e-6):
    """``(3 n, m + 6)`` d(contact gap)/d(joint angles, object twist) by central differences of
    Pinocchio's closed-loop constraint models (independent of the statics' J_h and G)."""
    columns = []
    for j in range(hand.joint_count + 6):
        offset, twist = np.zeros(hand.joint_count), np.zeros(6)
        if j < hand.joint_count:
            offset[j] = step
            plus = contact_constraint_residual(hand, angles + offset, positions, rotations)
            minus = contact_constraint_residual(hand, angles - offset, positions, rotations)
        else:
            twist[j - hand.joint_count] = 1.0
            plus = contact_constraint_residual(hand, angles, *_moved(positions, rotations,
                                                                     twist, step))  # fmt: skip
            minus = contact_constraint_residual(hand, angles, *_moved(positions, rotations,
                                                                      twist, -step))  # fmt: skip
        columns.append(((plus - minus) / (2 * step)).reshape(-1))
    return np.array(columns).T


def test_g1_home_statics_hold_by_equilibrium_and_by_virtual_work(home_grasp, g1):
    positions, rotations, ik, jacobians, result = home_grasp
    assert result.solver == "conic" and result.feasible[0]
    weight = np.abs(g1.weight).max()
    # 1) the problem's own equations, and the fingertip forces summed as wrenches
    assert result.equilibrium_residual()[0] < 1e-9 * weight
    assert result.fingertip_wrench_residual()[0] < 1e-9 * weight
    # 2) virtual work: every motion (theta', t) that keeps the fingertips on the contacts
    # (the null space of Pinocchio's constraint Jacobian, by finite differences) does no
    # work: tau . theta' + F_ext . t = 0 (t = (v at the palm origin, omega)).
    phi = _constraint_jacobian(g1, ik.joint_angles, positions, rotations)
    _, values, vt = np.linalg.svd(phi)
    rank = int(np.sum(values > 1e-6 * values[0]))  # differences are good to ~1e-9
    assert rank == 8  # as the analytic mobility says
    motions = vt[rank:]
    assert len(motions) == 5
    power = motions[:, : g1.joint_count] @ result.joint_torques[0]
    power += motions[:, g1.joint_count :] @ result.external_wrench[0]
    # finite-difference error ~1e-9 relative, times torques of ~0.05 N m
    assert np.abs(power).max() < 1e-6 * np.abs(result.joint_torques[0]).max()
    # and a twist the grasp forbids is resisted: the residual constraint has nonzero work
    assert values[rank - 1] > 1e-3 * values[0]


def test_per_actuator_limits_at_the_g1_home_grasp(home_grasp, g1):
    positions, _, ik, jacobians, result = home_grasp
    torques = np.abs(result.actuation_torques[0])
    assert np.all(torques <= np.array(g1.torque_limit)) and result.within_limit[0]

    def solve(limit):
        return solve_statics(
            g1, ik.joint_angles, None, positions, ik.contact_points, load=result.problem.load,
            jacobians=jacobians, torque_limit=limit,
        )  # fmt: skip

    # A uniform list is the same problem as its one number.
    same = solve([1.4] * 7)
    assert same.torque_limit == 1.4
    np.testing.assert_allclose(same.actuation_torques, solve(1.4).actuation_torques, atol=1e-12)
    # Tight on one actuator only: that actuator stays within its own limit, others may exceed it.
    tight = list(g1.torque_limit)
    tight[1] = 0.8 * torques[1]  # thumb_1 needed the most in the nominal solution
    held = solve(tight)
    if held.feasible[0]:
        assert abs(held.actuation_torques[0, 1]) <= tight[1] * (1 + 1e-9)
    # Below what any member needs on one actuator: infeasible, and the limit is the reason.
    starved = list(g1.torque_limit)
    starved[3] = 1e-6  # the index base joint must push the ball against its weight
    blocked = solve(starved)
    assert not blocked.feasible[0] and blocked.limit_blocks[0]
    with pytest.raises(InvalidInput, match="expected one number or 7"):
        solve([1.0, 2.0])


def test_cli_commands_on_the_g1_hand(capsys):
    assert main(["info", "--model", "g1"]) == 0
    out = capsys.readouterr().out
    assert "fingers (3+2+2 joints)" in out and "Grubler count 6 - 3 x 3 + 7 = 4" in out
    assert "rank 8 here: 5 DoF, the object 5" in out
    assert out.count("a constraint wrench no motor controls") == 2
    assert "feasible: True" in out

    pose = [repr(float(v)) for v in home_pose(load_hand("g1"))]
    assert main(["statics", "--model", "g1", "--pose", *pose, "--json"]) == 0
    statics = json.loads(capsys.readouterr().out)
    assert statics["feasible"] and statics["parameters"]["torque_limit"] == [2.45] + [1.4] * 6
    assert [len(a) for a in statics["actuation_torques"]] == [3, 2, 2]

    assert main(["statics", "--model", "g1", "--pose", *pose, "--torque-limit", "1,2,3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--torque-limit: expected one number or 7" in err[0]

    for command in ("workspace", "indices"):
        assert main([command, "orientation", "--model", "g1"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "5 DoF" in err[0] and "measure zero" in err[0]
        assert err[0].startswith(f"parallelgrasp: error: {command}:")

    assert main(["hands"]) == 0
    listed = capsys.readouterr().out
    assert "g1         3 fingers (3+2+2 joints), 7 coordinates, 7 actuators" in listed


def test_the_viewer_finds_every_g1_mesh(g1):
    import pinocchio as pin

    visuals = pin.buildGeomFromUrdfString(
        g1.model, g1.urdf, pin.GeometryType.VISUAL, package_dirs=list(g1.package_dirs)
    )
    meshes = [g.meshPath for g in visuals.geometryObjects if g.meshPath.endswith(".STL")]
    assert len(meshes) == 8  # the palm and the seven finger links, nothing of the humanoid
    assert all(packages.robot_data_share().as_posix() in m for m in meshes)


def test_a_sidecar_root_that_is_not_a_link_is_named(tmp_path, g1):
    original = open(g1.source).read()  # package:// URIs: it loads from any folder
    path = tmp_path / "hand.yaml"
    path.write_text(original.replace("root: right_hand_palm_link", "root: no_such_link"))
    with pytest.raises(ModelError, match=r"key urdf\[0\]\.root: no link named 'no_such_link'"):
        load_hand(str(path))
    path.write_text(original.replace("transmission: direct", "transmission: direct\n"
                                     "torque_limit: [1, 2]"))  # fmt: skip
    with pytest.raises(ModelError, match="key torque_limit: expected one number or 7"):
        load_hand(str(path))
