"""A hand from its own URDF and a sidecar: the URDF files assembled into one grasp model.

The URDF (or xacro) files are read unmodified. The assembled model adds what the toolkit's
kinematics needs, all as plain URDF: a root link ``palm`` whose frame is the palm frame (z
normal to the palm, pointing to the object), the object as a free body on ``object_joint``
with a ``<finger>_contact`` link at each contact, and a ``<finger>_fingertip`` link at each
fingertip's contact offset. The result is built like any of the project's models
(:func:`.build.build_hand`).
"""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET

import numpy as np

from ..errors import ModelError, UnreadableFile
from ..files import read_text
from .build import build_hand, build_pinocchio_model
from .extension import HandDeclaration, Transmission, read_mimics, read_transmissions
from .grasped_object import (
    OBJECT_JOINT,
    OBJECT_LINK,
    PALM_LINK,
    add_object,
    contact_normals,
    fixed_joint,
)
from .hand import Finger, HandModel, ik_box_problem
from .packages import mesh_package_dirs
from .sidecar import ObjectSpec, Part, Sidecar, read_sidecar
from .xacro_source import generate_urdf

MOUNT_LINK = "mount"


def _part_root(part: Part, source: str, key: str) -> ET.Element:
    """The ``<robot>`` element of one part, every name prefixed."""
    if part.path.name.endswith(".xacro"):
        text = generate_urdf(part.path, part.args)
    else:
        try:
            text = read_text(part.path)
        except UnreadableFile as e:
            raise ModelError(source, f"key {key}: {e}") from e
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise ModelError(str(part.path), f"malformed XML: {e}") from e
    if part.root is not None:
        root = _subtree(root, part.root, source, f"{key}.root")
    if not part.prefix:
        return root
    for el in root.iter():
        if el.tag in ("link", "joint", "material", "transmission", "actuator") and el.get("name"):
            el.set("name", part.prefix + el.get("name"))
        if el.tag in ("parent", "child") and el.get("link"):
            el.set("link", part.prefix + el.get("link"))
        if el.tag == "mimic" and el.get("joint"):
            el.set("joint", part.prefix + el.get("joint"))
    return root


def _subtree(robot: ET.Element, link: str, source: str, key: str) -> ET.Element:
    """The links under ``link`` (itself included), the joints between them, the rest kept.

    Transmissions and ``<gazebo>`` elements that name a dropped joint or link are dropped too.
    """
    if link not in {el.get("name") for el in robot.findall("link")}:
        raise ModelError(source, f"key {key}: no link named {link!r} in the URDF")
    below: dict[str, list[ET.Element]] = {}
    for joint in robot.findall("joint"):
        parent = joint.find("parent")
        if parent is not None:
            below.setdefault(parent.get("link"), []).append(joint)
    links, joints, todo = {link}, set(), [link]
    while todo:
        for joint in below.get(todo.pop(), []):
            child = joint.find("child")
            if child is not None and child.get("link") not in links:
                joints.add(joint.get("name"))
                links.add(child.get("link"))
                todo.append(child.get("link"))
    kept = ET.Element("robot", robot.attrib)
    for el in robot:
        names_joint = {j.get("name") for j in el.iter("joint")} - {None}
        if el.tag == "link" and el.get("name") not in links:
            continue
        if el.tag == "joint" and el.get("name") not in joints:
            continue
        if el.tag == "transmission" and not names_joint <= joints:
            continue
        if el.tag == "gazebo" and el.get("reference") not in links | joints | {None}:
            continue
        kept.append(el)
    return kept


def _root_link(robot: ET.Element, source: str) -> str:
    links = [el.get("name") for el in robot.findall("link")]
    children = {el.get("link") for el in robot.iter("child")}
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        raise ModelError(source, f"the URDF files give {len(roots)} root links: {roots}")
    return roots[0]


def assemble_hand_urdf(sidecar: Sidecar) -> ET.Element:
    """The parts mounted together: one ``<robot>``, without palm, object or fingertips."""
    robot = ET.Element("robot", name=sidecar.name)
    part_roots = []
    for i, part in enumerate(sidecar.parts):  # root is a key of the list form only
        root = _part_root(part, sidecar.source, f"urdf[{i}]")
        part_roots.append(_root_link(root, str(part.path)))
        robot.extend(list(root))
    mounted = len(sidecar.parts) > 1 or any(any(p.xyz) or any(p.rpy) for p in sidecar.parts)
    if mounted:
        ET.SubElement(robot, "link", name=MOUNT_LINK)
        for part, root_link in zip(sidecar.parts, part_roots, strict=True):
            fixed_joint(
                robot, f"{MOUNT_LINK}_to_{root_link}", MOUNT_LINK, root_link, part.xyz, part.rpy
            )
    names = [el.get("name") for el in robot if el.tag in ("link", "joint")]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ModelError(
            sidecar.source, f"names used twice once assembled: {duplicates} (give each "
            "urdf part its own prefix)"
        )  # fmt: skip
    return robot


def _palm_placement(robot: ET.Element, sidecar: Sidecar):
    """``rootMpalm``: the palm frame in the assembled hand's root link, rigidly attached."""
    import pinocchio as pin

    model = build_pinocchio_model(ET.tostring(robot, encoding="unicode"), sidecar.source)
    if not model.existFrame(sidecar.palm_link, pin.FrameType.BODY):
        kind = _frame_kind(model, sidecar.palm_link)
        raise ModelError(
            sidecar.source, f"key palm.link: no link named {sidecar.palm_link!r} in the URDF"
            + (f" ({sidecar.palm_link!r} is {kind}; name a link)" if kind else "")
        )  # fmt: skip
    frame = model.frames[model.getFrameId(sidecar.palm_link, pin.FrameType.BODY)]
    if frame.parentJoint != 0:
        raise ModelError(
            sidecar.source, f"key palm.link: {sidecar.palm_link!r} moves with joint "
            f"{model.names[frame.parentJoint]!r}; the palm must be fixed to the root link"
        )  # fmt: skip
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    offset = pin.SE3(pin.rpy.rpyToMatrix(*sidecar.palm_rpy), np.array(sidecar.palm_xyz))
    return data.oMf[model.getFrameId(sidecar.palm_link, pin.FrameType.BODY)] * offset


def _frame_kind(model, name: str) -> str:
    """What a name that is not a link is in the URDF ("a joint", "a fixed joint"), or ""."""
    import pinocchio as pin

    kinds = {pin.FrameType.JOINT: "a joint", pin.FrameType.FIXED_JOINT: "a fixed joint"}
    for frame in model.frames:
        if frame.name == name and frame.type in kinds:
            return kinds[frame.type]
    return ""


def grasp_urdf(sidecar: Sidecar) -> str:
    """The assembled URDF text: hand parts, palm root, object, contacts and fingertips."""
    import pinocchio as pin

    robot = assemble_hand_urdf(sidecar)
    link_names = {el.get("name") for el in robot.findall("link")}
    root_link = _root_link(robot, sidecar.source)
    palm = _palm_placement(robot, sidecar).inverse()
    taken = link_names & {PALM_LINK, OBJECT_LINK}
    for finger in sidecar.fingers:
        taken |= link_names & {f"{finger.name}_contact", f"{finger.name}_fingertip"}
    if taken:
        raise ModelError(sidecar.source, f"the URDF already has links named {sorted(taken)}")
    ET.SubElement(robot, "link", name=PALM_LINK)
    fixed_joint(
        robot, f"{PALM_LINK}_to_{root_link}", PALM_LINK, root_link, palm.translation,
        pin.rpy.matrixToRpy(palm.rotation),
    )  # fmt: skip
    joint_names = {joint.get("name") for joint in robot.iter("joint")}
    for k, finger in enumerate(sidecar.fingers):
        if finger.tip not in link_names:
            kind = f" ({finger.tip!r} is a joint; name a link)" if finger.tip in joint_names else ""
            raise ModelError(
                sidecar.source, f"key fingers[{k}].tip: no link named {finger.tip!r} in the URDF"
                + kind
            )  # fmt: skip
        ET.SubElement(robot, "link", name=f"{finger.name}_fingertip")
        fixed_joint(
            robot, f"{finger.name}_fingertip_joint", finger.tip, f"{finger.name}_fingertip",
            finger.contact_offset, (0, 0, 0),
        )  # fmt: skip
    add_object(robot, sidecar)
    ET.indent(robot)
    return ET.tostring(robot, encoding="unicode")


def _fingers(sidecar: Sidecar, model) -> tuple[Finger, ...]:
    """The fingers, with the joint limits as the default assembly-mode box."""
    fingers = []
    for k, spec in enumerate(sidecar.fingers):
        for joint in spec.joints:
            if not model.existJointName(joint):
                raise ModelError(
                    sidecar.source, f"key fingers[{k}].joints: no joint named {joint!r}"
                )
        q = [model.idx_qs[model.getJointId(j)] for j in spec.joints]
        lower = spec.ik_lower or tuple(-math.inf for _ in q)
        upper = spec.ik_upper or tuple(math.inf for _ in q)
        problem = ik_box_problem(
            spec.joints, lower, upper, model.lowerPositionLimit[q], model.upperPositionLimit[q]
        )
        if problem is not None:
            raise ModelError(sidecar.source, f"key fingers[{k}] ({spec.name}): {problem}")
        low = np.maximum(lower, model.lowerPositionLimit[q])
        high = np.minimum(upper, model.upperPositionLimit[q])
        middle = np.where(np.isfinite(low + high), 0.5 * (low + high), 0.0)
        seed = spec.ik_seed or tuple(float(v) for v in middle)
        fingers.append(
            Finger(spec.name, spec.joints, f"{spec.name}_fingertip", f"{spec.name}_contact",
                   seed, tuple(lower), tuple(upper))
        )  # fmt: skip
    return tuple(fingers)


def _check_joints_once(sidecar: Sidecar) -> None:
    """A joint belongs to one finger and is listed once there; each finger has its own tip."""
    owner: dict[str, int] = {}
    for k, spec in enumerate(sidecar.fingers):
        for joint in spec.joints:
            if joint in owner:
                first = owner[joint]
                where = "twice" if first == k else f"in fingers[{first}] too"
                raise ModelError(
                    sidecar.source, f"key fingers[{k}].joints: joint {joint!r} listed {where}; "
                    "a joint belongs to one finger, once"
                )  # fmt: skip
            owner[joint] = k
    tips = [spec.tip for spec in sidecar.fingers]
    for k, tip in enumerate(tips):
        if tips.index(tip) != k:
            raise ModelError(
                sidecar.source, f"key fingers[{k}].tip: {tip!r} is also the tip of "
                f"fingers[{tips.index(tip)}]; each finger has its own"
            )  # fmt: skip


def _transmissions(sidecar: Sidecar, urdf: str, joints: set[str]) -> tuple[Transmission, ...]:
    """The sidecar's actuators, or the URDF's ``<transmission>`` elements on finger joints."""
    if sidecar.transmissions is not None:
        return sidecar.transmissions
    found = read_transmissions(ET.fromstring(urdf), sidecar.source)
    return tuple(t for t in found if set(t.joints) & joints)


def _couplings(sidecar: Sidecar, urdf: str, model) -> tuple:
    """The URDF's ``<mimic>`` couplings and the sidecar's; a joint of neither is refused."""
    declared = sidecar.couplings
    for coupling in declared:
        for joint in (coupling.follower, coupling.leader):
            if not model.existJointName(joint):
                raise ModelError(sidecar.source, f"{coupling.origin}: no joint named {joint!r}")
    return read_mimics(ET.fromstring(urdf), sidecar.source) + declared


def _effort_limit(hand: HandModel) -> float | tuple[float, ...] | None:
    """The actuators' torque limits from the URDF effort limits of their first joints.

    One number when they agree, one an actuator when they differ; None when the URDF gives
    none (a zero or missing effort limit on any actuator's joint).
    """
    model = hand.model
    efforts = [
        float(
            model.effortLimit[model.idx_vs[model.getJointId(hand.joint_names[a.joint_indices[0]])]]
        )
        for a in hand.actuators
    ]
    if not efforts or not all(0 < e < math.inf for e in efforts):
        return None
    return efforts[0] if len(set(efforts)) == 1 else tuple(efforts)


def _check_limit(sidecar: Sidecar, hand: HandModel) -> None:
    """A list ``torque_limit`` has one value an actuator."""
    limit = sidecar.torque_limit
    if isinstance(limit, tuple) and len(limit) != len(hand.actuators):
        raise ModelError(
            sidecar.source, f"key torque_limit: expected one number or {len(hand.actuators)} "
            f"(one an actuator), got {len(limit)}"
        )  # fmt: skip


def load_sidecar(path) -> HandModel:
    """A :class:`HandModel` from a sidecar file and the URDF files it names.

    Raises:
        ModelError: the sidecar or a URDF is malformed, or they disagree (naming the key).
        MissingPackage: a ``package://example-robot-data`` file without that package.
    """
    sidecar = read_sidecar(path)
    _check_joints_once(sidecar)  # before the URDF work: a joint or tip named twice
    urdf = grasp_urdf(sidecar)
    model = build_pinocchio_model(urdf, sidecar.source)
    fingers = _fingers(sidecar, model)
    finger_joints = {j for f in fingers for j in f.joint_names}
    declaration = HandDeclaration(
        sidecar.name,
        fingers,
        sidecar.springs,
        _transmissions(sidecar, urdf, finger_joints),
        OBJECT_JOINT,
        sidecar.friction,
        _couplings(sidecar, urdf, model),
    )
    hand = build_hand(urdf, sidecar.source, model, declaration, unsprung_rest_free=True)
    _check_limit(sidecar, hand)
    limit = sidecar.torque_limit if sidecar.torque_limit is not None else _effort_limit(hand)
    if isinstance(limit, tuple) and len(set(limit)) == 1:
        limit = limit[0]
    return dataclasses.replace(
        hand,
        home_pose=tuple(sidecar.home_pose),
        torque_limit=limit,
        weight=tuple(sidecar.object.mass * g for g in sidecar.gravity),
        contact_model=sidecar.contact_model,
        torsional_friction=sidecar.torsional_friction,
        package_dirs=mesh_package_dirs(sidecar.package_dirs),
        description=sidecar.description,
        contact_normals=contact_normals(sidecar),
        pad_radii=np.array([f.radius for f in sidecar.fingers], dtype=float),
        object_summary=_object_summary(sidecar.object),
    )


def _object_summary(obj: ObjectSpec) -> str:
    """One line on the object, for ``info``."""
    if obj.mesh is None:
        size = ", ".join(f"{s:g}" for s in obj.size)
        return f"object: {obj.shape} ({size}) m, mass {obj.mass:g} kg"
    mesh = obj.mesh
    scale = ", ".join(f"{s:g}" for s in mesh.scale)
    centre = ", ".join(f"{c:.6g}" for c in mesh.centre)
    moved = ", ".join(f"{1e3 * d:.3g}" for d in obj.projections)
    return (
        f"object: mesh {mesh.path.name} (scale {scale}), {len(mesh.faces)} faces, volume "
        f"{mesh.volume:.4g} m^3, mass {obj.mass:.4g} kg; the object frame's origin is its mass "
        f"centre, at ({centre}) m in the file's scaled coordinates; contacts moved onto the "
        f"surface by {moved} mm"
    )
