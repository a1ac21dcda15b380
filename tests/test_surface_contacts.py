"""Contact frames from the object's surface, and fingertip pads.

The normal at a contact is the surface's (a box face's, a cylinder's side or cap, a sphere's),
rotated with the object; a pad of radius r touches the surface at ``pad centre - r n``, the
contact being the fingertip body's point there (a spherical pair: no rolling). Checked
against the old centre formula where they must agree, and by virtual work through Pinocchio's
own contact constraints where they must not.
"""

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

import parallelgrasp.model.hand as hand_module
from parallelgrasp.errors import ModelError
from parallelgrasp.kinematics import (
    inverse_kinematics,
    rotated_normals,
    rotation_matrices,
    surface_contacts,
)
from parallelgrasp.model import load_hand
from parallelgrasp.model.sidecar.surface import OffSurface, primitive_normal
from parallelgrasp.statics import Load, contact_frames, solve_statics
from parallelgrasp.workspace import grasp_jacobians, home_pose, make_slice, map_workspace

from .builders import paper_hand, random_reachable_poses

EXAMPLES = Path(__file__).resolve().parents[1] / "models" / "examples"
OFF_CENTRE = EXAMPLES / "trifinger_off_centre.yaml"


# --- the normals of primitives ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("shape", "size", "point", "normal"),
    [
        ("box", (0.065,) * 3, (-0.0325, 0.006, -0.005), (1, 0, 0)),  # off a face's centre
        ("box", (1, 2, 3), (0.3, -0.2, 1.5), (0, 0, -1)),
        ("sphere", (2.0,), (0.6, 0.0, 0.8), (-0.6, 0.0, -0.8)),
        ("cylinder", (2.0, 4.0), (0.0, 1.0, 1.7), (0.0, -1.0, 0.0)),  # side, off mid-height
        ("cylinder", (2.0, 4.0), (0.3, -0.4, -2.0), (0.0, 0.0, 1.0)),  # cap, off its centre
    ],
)
def test_the_normal_is_the_surface_s(shape, size, point, normal):
    np.testing.assert_allclose(primitive_normal(shape, size, point), normal, atol=1e-15)


@pytest.mark.parametrize(
    ("shape", "size", "point", "message"),
    [
        ("box", (1, 1, 1), (0.5, 0.5, 0.1), "on an edge or corner"),
        ("box", (1, 1, 1), (0.5, 0.5, 0.5), "on an edge or corner"),
        ("box", (1, 1, 1), (0.2, 0.1, 0.0), "this one is inside"),
        ("box", (1, 1, 1), (0.7, 0.1, 0.0), "on the surface of the box"),
        ("cylinder", (2, 4), (1.0, 0.0, 2.0), "on an edge or corner"),  # the rim
        ("sphere", (2,), (0.5, 0.0, 0.0), "on the sphere"),
    ],
)
def test_no_normal_is_refused(shape, size, point, message):
    with pytest.raises(OffSurface, match=re.escape(message)):
        primitive_normal(shape, size, point)


def test_a_stated_normal_is_taken_where_the_surface_has_none():
    edge = primitive_normal("box", (1, 1, 1), (0.5, 0.5, 0.0), stated=(-1, -1, 0))
    np.testing.assert_allclose(edge, [-math.sqrt(0.5), -math.sqrt(0.5), 0], atol=1e-15)
    with pytest.raises(OffSurface, match="pointing into the object"):
        primitive_normal("box", (1, 1, 1), (0.5, 0.5, 0.0), stated=(1, 0, 0))


# --- where the normals point to the centre, nothing changes --------------------------------


def _with_normals(monkeypatch, radial):
    """Frames by the old centre formula (radial) or by ``R n~_k`` (the general path)."""
    monkeypatch.setattr(hand_module, "_radial_normals", lambda hand: radial)


def test_rotated_normals_are_the_centre_formula_on_a_sphere():
    hand = paper_hand()
    positions, rotations = random_reachable_poses(hand, 50, seed=3)
    contacts = positions[:, None, :] + np.einsum("nij,kj->nki", rotations, hand.contact_points)
    old = contact_frames(positions, contacts)[:, :, 0]
    # both are unit vectors computed in a few flops: a few ulps apart
    np.testing.assert_allclose(rotated_normals(hand, positions, contacts), old, atol=1e-14)


@pytest.mark.parametrize("slice_name", ["orientation", "position"])
def test_the_paper_hand_s_feasible_sets_do_not_change(monkeypatch, slice_name):
    hand = paper_hand()
    workspace_slice = make_slice(hand, slice_name, 13)
    _with_normals(monkeypatch, True)
    before = map_workspace(hand, workspace_slice)
    _with_normals(monkeypatch, False)
    after = map_workspace(hand, workspace_slice)
    assert before.kinematic.sum() > 20  # a slice worth comparing
    np.testing.assert_array_equal(before.feasible, after.feasible)
    rows = before.statics.feasible
    # palm-frame forces: the same equations with normals a few ulps apart (1e-12 of ~1 N)
    np.testing.assert_allclose(
        after.statics.fingertip_forces[rows], before.statics.fingertip_forces[rows], atol=1e-12
    )


def test_the_trifinger_s_map_does_not_change(monkeypatch):
    hand = load_hand("trifinger")
    workspace_slice = make_slice(hand, "position", 7)
    load = Load(np.concatenate([hand.weight, np.zeros(3)]))
    kwargs = dict(load=load, method="pinocchio", torque_limit=hand.torque_limit)
    _with_normals(monkeypatch, True)
    before = map_workspace(hand, workspace_slice, **kwargs)
    _with_normals(monkeypatch, False)
    after = map_workspace(hand, workspace_slice, **kwargs)
    assert before.feasible.sum() > 5
    np.testing.assert_array_equal(before.feasible, after.feasible)
    rows = before.statics.feasible
    scale = np.abs(hand.weight).max()
    np.testing.assert_allclose(
        after.statics.fingertip_forces[rows], before.statics.fingertip_forces[rows],
        atol=1e-9 * scale,
    )  # fmt: skip


@pytest.mark.parametrize("name", ["g1", "romeo_left"])
def test_home_statics_of_radial_hands_do_not_change(monkeypatch, name):
    """The G1 (five DoF: no map, refused) and Romeo (a structure): their home statics."""
    hand = load_hand(name)
    _with_normals(monkeypatch, True)
    *_, before = _grasp(hand)
    _with_normals(monkeypatch, False)
    *_, after = _grasp(hand)
    np.testing.assert_array_equal(before.feasible, after.feasible)
    scale = np.abs(hand.weight).max()
    np.testing.assert_allclose(after.fingertip_forces, before.fingertip_forces, atol=1e-9 * scale)
    np.testing.assert_allclose(
        after.actuation_torques, before.actuation_torques, atol=1e-9 * scale * 0.1
    )  # torques ~ forces x 0.1 m lever arms


# --- off the face centres and with pads: equilibrium and virtual work ----------------------


def _grasp(hand, pose=None):
    pose = home_pose(hand) if pose is None else np.asarray(pose, dtype=float)
    positions, rotations = pose[None, :3], rotation_matrices(pose[3:4], pose[4:5], pose[5:6])
    ik = inverse_kinematics(hand, positions, rotations, method="pinocchio")
    assert ik.reachable[0]
    jacobians, _ = grasp_jacobians(hand, ik.joint_angles, "pinocchio")
    load = Load(np.concatenate([hand.weight, np.zeros(3)]))
    result = solve_statics(
        hand, ik.joint_angles, None, positions, ik.contact_points, load=load,
        jacobians=jacobians, torque_limit=None,
    )  # fmt: skip
    return positions, rotations, ik, result


def _point_constraints(hand, angles, positions, rotations, points):
    """Pinocchio CONTACT_3D models joining, per finger, the fingertip body's point and the
    object's point at ``points`` (palm frame, at this grasp): spherical pairs there."""
    import pinocchio as pin

    model, data = hand.model, hand.model.createData()
    quaternion = pin.Quaternion(rotations[0]).coeffs()
    q = hand.configuration(angles[0], np.concatenate([positions[0], quaternion]))
    pin.forwardKinematics(model, data, q)
    body = model.getJointId(hand.object_joint)
    constraints = []
    for finger, point in zip(hand.fingers, points, strict=True):
        joint = model.frames[model.getFrameId(finger.tip_frame)].parentJoint
        at = pin.SE3(np.eye(3), np.asarray(point, dtype=float))
        constraint = pin.RigidConstraintModel(
            pin.ContactType.CONTACT_3D, model, joint, data.oMi[joint].actInv(at), body,
            data.oMi[body].actInv(at), pin.LOCAL,
        )  # fmt: skip
        constraints.append((constraint, constraint.createData()))
    return constraints


def _gaps(hand, constraints, angles, position, rotation):
    import pinocchio as pin

    data = hand.model.createData()
    q = hand.configuration(angles, np.concatenate([position, pin.Quaternion(rotation).coeffs()]))
    pin.forwardKinematics(hand.model, data, q)
    out = []
    for constraint, cdata in constraints:
        constraint.calc(hand.model, data, cdata)
        out.append(cdata.c1Mc2.translation.copy())
    return np.concatenate(out)


def _moved(position, rotation, twist, epsilon):
    """A pose moved by the twist ``(v, w)`` (velocity of the point at the palm origin)."""
    v, w = twist[:3], twist[3:]
    angle = np.linalg.norm(w) * epsilon
    axis = w / np.linalg.norm(w) if angle else np.zeros(3)
    cross = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    turn = np.eye(3) + math.sin(angle) * cross + (1 - math.cos(angle)) * cross @ cross
    return turn @ position + epsilon * v, turn @ rotation


def _virtual_power(hand, ik, positions, rotations, result, points, step=1e-6):
    """Largest ``|tau . theta' + F_ext . t|`` over the motions that keep the spherical pairs at
    ``points`` closed (null space of the constraints' central differences), over max |tau|."""
    constraints = _point_constraints(hand, ik.joint_angles, positions, rotations, points)
    angles, p, rotation = ik.joint_angles[0], positions[0], rotations[0]
    columns = []
    for j in range(hand.joint_count + 6):
        if j < hand.joint_count:
            offset = np.zeros(hand.joint_count)
            offset[j] = step
            plus = _gaps(hand, constraints, angles + offset, p, rotation)
            minus = _gaps(hand, constraints, angles - offset, p, rotation)
        else:
            twist = np.zeros(6)
            twist[j - hand.joint_count] = 1.0
            plus = _gaps(hand, constraints, angles, *_moved(p, rotation, twist, step))
            minus = _gaps(hand, constraints, angles, *_moved(p, rotation, twist, -step))
        columns.append((plus - minus) / (2 * step))
    phi = np.array(columns).T
    _, values, vt = np.linalg.svd(phi)
    rank = int(np.sum(values > 1e-6 * values[0]))  # central differences: ~1e-9 relative
    motions = vt[rank:]
    power = motions[:, : hand.joint_count] @ result.joint_torques[0]
    power += motions[:, hand.joint_count :] @ result.external_wrench[0]
    return np.abs(power).max() / np.abs(result.joint_torques[0]).max(), len(motions)


def _off_centre(tmp_path, radius=None):
    """The shipped off-centre TriFinger, with pads of ``radius`` when given."""
    text = OFF_CENTRE.read_text()
    if radius is not None:
        text = text.replace("    tip: ", f"    radius: {radius}\n    tip: ")
    path = tmp_path / "trifinger_off_centre.yaml"
    path.write_text(text)
    return load_hand(path)


def test_the_off_centre_trifinger_takes_its_faces_normals(tmp_path):
    hand = _off_centre(tmp_path)
    assert not hand.radial_normals
    np.testing.assert_array_equal(hand.surface_normals, [[1, 0, 0], [0, 1, 0], [0, -1, 0]])
    # the old centre formula would tilt these normals by up to ~14 degrees
    radial = -hand.contact_points / np.linalg.norm(hand.contact_points, axis=1, keepdims=True)
    assert np.degrees(np.arccos((radial * hand.surface_normals).sum(axis=1))).max() > 10


@pytest.mark.parametrize("radius", [None, 0.008])
def test_off_centre_statics_hold_by_equilibrium_and_virtual_work(tmp_path, radius):
    hand = _off_centre(tmp_path, radius)
    positions, rotations, ik, result = _grasp(hand)
    assert result.feasible[0]
    weight = np.abs(hand.weight).max()
    assert result.equilibrium_residual()[0] < 1e-9 * weight
    assert result.fingertip_wrench_residual()[0] < 1e-9 * weight
    points, normals = surface_contacts(hand, positions, ik.contact_points)
    # on the cube's faces (the object frame's x = -a, y = -a, y = +a), whatever the pads
    local = (points[0] - positions[0]) @ rotations[0]
    np.testing.assert_allclose(
        [local[0, 0], local[1, 1], local[2, 1]], [-0.0325, -0.0325, 0.0325], atol=1e-12
    )
    np.testing.assert_allclose(result.contact_points, points, atol=1e-15)
    np.testing.assert_allclose(result.contact_normals, normals, atol=1e-15)
    # R n~: the box's face normals at the pose
    np.testing.assert_allclose(normals[0], hand.surface_normals @ rotations[0].T, atol=1e-12)
    power, count = _virtual_power(hand, ik, positions, rotations, result, points[0])
    assert count == 6  # the object's six DoF: nine joints, nine contact constraints
    # central differences good to ~1e-9 of the Jacobians: 1e-6 leaves a margin of 1000
    assert power < 1e-6


def test_pads_change_the_statics_and_the_pad_centre_model_fails_virtual_work(tmp_path):
    hand = _off_centre(tmp_path, 0.008)
    positions, rotations, ik, result = _grasp(hand)
    # the old model: pads' centres taken as the contact points, the moment r n x f_t lost
    no_pads = dataclasses.replace(hand, pad_radii=None)
    _, _, _, centred = _grasp(no_pads)  # same IK targets: the pad centres
    np.testing.assert_allclose(centred.contact_points, ik.contact_points, atol=1e-15)
    # the torques differ by about r |f_t| (up to 0.008 m x 0.6 N here)
    change = np.abs(result.joint_torques - centred.joint_torques).max()
    assert change > 1e-4
    points = surface_contacts(hand, positions, ik.contact_points)[0][0]
    power, _ = _virtual_power(hand, ik, positions, rotations, centred, points)
    assert power > 1e-3  # a model that misses the moment does work on the real contacts


def test_allegro_pads_hold_by_virtual_work():
    hand = load_hand("allegro")
    positions, rotations, ik, result = _grasp(hand)
    assert result.equilibrium_residual()[0] < 1e-9 * np.abs(hand.weight).max()
    points = surface_contacts(hand, positions, ik.contact_points)[0][0]
    # each real contact is on the 70 mm ball (the sidecar's points are written to 0.1 um: they
    # are that far from it), one pad radius from its pad centre (2r off were the sign wrong)
    np.testing.assert_allclose(np.linalg.norm(points - positions[0], axis=1), 0.035, atol=1e-6)
    np.testing.assert_allclose(
        np.linalg.norm(ik.contact_points[0] - points, axis=1), hand.pads, atol=1e-15
    )
    power, count = _virtual_power(hand, ik, positions, rotations, result, points)
    assert count == 16 + 6 - 12
    assert power < 1e-6


def test_a_box_contact_on_an_edge_is_refused_in_one_line(tmp_path):
    text = OFF_CENTRE.read_text().replace("[-0.0325, 0.006, -0.005]", "[-0.0325, 0.0325, 0.0]")
    path = tmp_path / "edge.yaml"
    path.write_text(text)
    with pytest.raises(ModelError, match=r"object.contacts\[0\]: expected a point inside one face"):
        load_hand(path)


# --- the compiled design search reads the model's normals -----------------------------------


def _tilted(hand, degrees=12.0):
    """The hand with every normal turned by ``degrees`` about the contact's tangent ``z x n``."""
    radial = hand.surface_normals
    axes = np.cross([0.0, 0.0, 1.0], radial)
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angle = np.radians(degrees)
    turned = radial * np.cos(angle) + np.cross(axes, radial) * np.sin(angle)
    return dataclasses.replace(hand, contact_normals=turned)


def test_the_design_kernel_follows_the_model_s_normals():
    from parallelgrasp.design.affine import affine_statics
    from parallelgrasp.design.kernel import count_feasible
    from parallelgrasp.statics import PAPER_LOAD, hand_design
    from parallelgrasp.workspace import reachable_grasps

    radial = paper_hand()
    hand = _tilted(radial)
    assert not hand.radial_normals
    workspace_slice = make_slice(hand, "orientation", 21)
    _, grasps = reachable_grasps(hand, workspace_slice.poses)
    rows = np.random.default_rng(5).choice(len(grasps.indices), 30, replace=False)
    fixed = hand_design(hand)
    k2, d2, k3, d3 = (np.array([0.0, 1.5]), np.array([0.0, 0.8]), np.array([0.2, 2.0]),
                      np.array([0.1, 1.2]))  # fmt: skip
    seen = set()
    for row in rows:
        args = (grasps.joint_angles[[row]], grasps.screws[[row]], grasps.positions[[row]],
                grasps.contact_points[[row]], 1.0, PAPER_LOAD, fixed)  # fmt: skip
        counts, _ = count_feasible(affine_statics(hand, *args), k2, d2, k3, d3)
        counts_radial, _ = count_feasible(affine_statics(radial, *args), k2, d2, k3, d3)
        for index in np.ndindex(2, 2, 2, 2):
            values = {"K2": k2[index[0]], "delta2": d2[index[1]], "K3": k3[index[2]],
                      "delta3": d3[index[3]], "r": 1.0}  # fmt: skip
            design = hand_design(hand, values)
            reference = solve_statics(
                hand, grasps.joint_angles[[row]], grasps.screws[[row]], grasps.positions[[row]],
                grasps.contact_points[[row]], design, PAPER_LOAD,
            )  # fmt: skip
            assert bool(counts[index]) == bool(reference.feasible[0])
            seen.add((bool(counts[index]), bool(counts_radial[index])))
    # the sample holds grasps the tilt makes feasible or infeasible: the normals matter
    assert {(True, False), (False, True)} & seen and (True, True) in seen


def test_the_design_search_refuses_pads():
    from parallelgrasp.design import design_space
    from parallelgrasp.design.affine import check_fast_path
    from parallelgrasp.errors import InvalidInput

    hand = dataclasses.replace(paper_hand(), pad_radii=np.full(3, 0.05))
    with pytest.raises(InvalidInput, match="has fingertip pads: the compiled design search"):
        check_fast_path(hand, design_space(hand).spring_joints)
