"""A hand's URDF read into plain data: the extension, ``<transmission>`` and ``<mimic>``.

Nothing here knows Pinocchio: the names read are checked against the kinematic model when the
:class:`~parallelgrasp.model.HandModel` is built (:mod:`.build`). The ``<loop>`` elements of
the extension are not read: the contact constraints are built from each finger's
``tip_frame`` and ``contact_frame`` (:func:`parallelgrasp.kinematics.contact_constraint_residual`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

from ..errors import ModelError
from .couplings import Coupling
from .hand import Finger, ik_box_problem

# The largest friction coefficient a model or a flag may give: real contacts have mu below
# about 2, and as mu grows the cones' edges n + mu t lose the normal force n in round-off (the
# quality measures read 0 past about 1e16, the statics' cone tests flip).
MAX_FRICTION = 100.0
MAX_FRICTION_REASON = (
    "contacts have mu below about 2, and past it the cones lose the normal in round-off"
)
# Children of a transmission's <joint> or <actuator> that only name a ROS control interface.
INTERFACE_TAGS = ("hardwareInterface", "mechanicalReduction")


@dataclass(frozen=True)
class Spring:
    """A joint spring of the extension: ``c_tau = -stiffness (theta - rest_angle)``."""

    joint: str
    stiffness: float
    rest_angle: float


@dataclass(frozen=True)
class Transmission:
    """A URDF ``<transmission>``: its actuator drives each joint with ``tau = reduction * e``.

    ``pull_only``: a cable (effort >= 0); None: a cable when it drives two joints or more.
    ``kind``: its declared type (``transmission_interface/SimpleTransmission``; empty for a
    sidecar's or an untyped one); ``unmodelled``: the tags of its joints and actuators beyond a
    reduction and a control interface (a saturation, a dead band), which no linear map holds.
    """

    name: str | None
    actuator: str
    joints: tuple[str, ...]
    reductions: tuple[float, ...]
    pull_only: bool | None = None
    kind: str = ""
    unmodelled: tuple[str, ...] = ()


@dataclass(frozen=True)
class HandDeclaration:
    """Everything the URDF declares beyond its kinematic tree.

    Attributes:
        name: the robot name.
        fingers: the ``<finger>`` elements, in order.
        springs: the ``<spring>`` elements.
        transmissions: the ``<transmission>`` elements.
        object_joint: the name of the object's floating joint.
        friction: Coulomb friction coefficient mu at every contact (positive).
        couplings: the position couplings declared (``<mimic>``, a sidecar's ``couplings``).
    """

    name: str
    fingers: tuple[Finger, ...]
    springs: tuple[Spring, ...]
    transmissions: tuple[Transmission, ...]
    object_joint: str
    friction: float
    couplings: tuple[Coupling, ...] = ()


def _floats(text: str | None, name: str, source: str) -> tuple[float, ...]:
    try:
        return tuple(float(x) for x in (text or "").split())
    except ValueError as e:
        raise ModelError(source, f"{name}: expected numbers, got {text!r}") from e


def _number(text: str | None, name: str, source: str) -> float:
    """The one finite number of an attribute."""
    values = _floats(text, name, source)
    if len(values) != 1 or not math.isfinite(values[0]):
        raise ModelError(source, f"{name}: expected one finite number, got {text!r}")
    return values[0]


def parse_urdf(urdf: str, source: str) -> tuple[ET.Element, ET.Element]:
    """The ``<robot>`` root and its ``<parallelgrasp>`` element.

    Raises:
        ModelError: malformed XML, or no extension element.
    """
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as e:
        raise ModelError(source, f"malformed XML: {e}") from e
    ext = root.find("parallelgrasp")
    if ext is None:
        raise ModelError(source, "no <parallelgrasp> element: fingers and contacts are undeclared")
    return root, ext


def read_fingers(ext: ET.Element, source: str) -> tuple[Finger, ...]:
    """The ``<finger>`` elements: at least three, with the same number of joints each."""
    fingers = []
    for el in ext.findall("finger"):
        joints = tuple((el.get("joints") or "").split())
        seed = _floats(el.get("ik_seed"), "ik_seed", source) or (0.0,) * len(joints)
        lower = _floats(el.get("ik_lower"), "ik_lower", source) or (-math.inf,) * len(joints)
        upper = _floats(el.get("ik_upper"), "ik_upper", source) or (math.inf,) * len(joints)
        if not len(seed) == len(lower) == len(upper) == len(joints):
            raise ModelError(
                source,
                f"finger {el.get('name')}: ik_seed, ik_lower, ik_upper need one value a joint",
            )
        name = el.get("name", f"finger{len(fingers) + 1}")
        problem = ik_box_problem(joints, lower, upper)
        if problem is not None:
            raise ModelError(source, f"finger {name}: {problem}")
        tip, contact = el.get("tip_frame", ""), el.get("contact_frame", "")
        fingers.append(Finger(name, joints, tip, contact, seed, lower, upper))
    if len(fingers) < 3:
        raise ModelError(source, f"{len(fingers)} fingers declared; a grasp needs at least 3")
    if len({len(f.joint_names) for f in fingers}) != 1:
        raise ModelError(source, "every finger must have the same number of joints")
    return tuple(fingers)


def read_springs(ext: ET.Element, source: str) -> tuple[Spring, ...]:
    """The ``<spring>`` elements (stiffness and rest angle default to 0)."""
    springs = []
    for el in ext.findall("spring"):
        stiffness = _number(el.get("stiffness", "0"), "stiffness", source)
        rest_angle = _number(el.get("rest_angle", "0"), "rest_angle", source)
        if stiffness < 0:
            raise ModelError(
                source, f"spring of {el.get('joint')}: a stiffness must be >= 0, got {stiffness:g}"
            )
        springs.append(Spring(el.get("joint", ""), stiffness, rest_angle))
    return tuple(springs)


def read_transmissions(root: ET.Element, source: str) -> tuple[Transmission, ...]:
    """The URDF ``<transmission>`` elements.

    A joint's reduction is its ``mechanicalReduction`` times the actuator's (each 1 when
    missing): ROS puts it on either side. What else the joint or actuator elements hold is kept
    in ``unmodelled``, for :mod:`.build` to refuse by name where it drives a finger joint.
    """
    transmissions = []
    for el in root.findall("transmission"):
        actuator_el = el.find("actuator")
        actuator = actuator_el.get("name") if actuator_el is not None else el.get("name", "")
        scale = (
            1.0
            if actuator_el is None
            else _number(
                actuator_el.findtext("mechanicalReduction", default="1"),
                "mechanicalReduction",
                source,
            )
        )
        joints, reductions, unmodelled = [], [], []
        for joint_el in el.findall("joint"):
            text = joint_el.findtext("mechanicalReduction", default="1")
            joints.append(joint_el.get("name", ""))
            reductions.append(_number(text, "mechanicalReduction", source) * scale)
        for part in el.findall("joint") + el.findall("actuator"):
            unmodelled += [c.tag for c in part if c.tag not in INTERFACE_TAGS]
        kind = (el.findtext("type") or el.get("type") or "").strip()
        transmissions.append(
            Transmission(
                el.get("name"),
                actuator,
                tuple(joints),
                tuple(reductions),
                None,
                kind,
                tuple(dict.fromkeys(unmodelled)),
            )  # fmt: skip
        )
    return tuple(transmissions)


def read_mimics(root: ET.Element, source: str) -> tuple[Coupling, ...]:
    """The ``<mimic joint multiplier offset>`` of every ``<joint>``: a position coupling."""
    couplings = []
    for joint in root.findall("joint"):
        mimic = joint.find("mimic")
        if mimic is None:
            continue
        name = joint.get("name", "")
        where = f"joint {name!r}: <mimic>"
        leader = (mimic.get("joint") or "").strip()
        if not leader:
            raise ModelError(source, f"{where} names no joint to follow")
        multiplier = _number(mimic.get("multiplier", "1"), f"{where} multiplier", source)
        offset = _number(mimic.get("offset", "0"), f"{where} offset", source)
        couplings.append(Coupling(name, leader, multiplier, offset, f"<mimic> of {name!r}"))
    return tuple(couplings)


def read_object(ext: ET.Element, source: str) -> tuple[str, float]:
    """The object's joint name and the friction coefficient (in (0, :data:`MAX_FRICTION`])."""
    friction = _number(ext.get("friction", "nan"), "friction", source)
    if not friction > 0:
        raise ModelError(source, f"friction must be positive, got {friction}")
    if friction > MAX_FRICTION:
        raise ModelError(
            source, f"friction {friction:g} is above {MAX_FRICTION:g}: {MAX_FRICTION_REASON}"
        )
    return ext.get("object_joint", ""), friction


def read_declaration(root: ET.Element, ext: ET.Element, source: str) -> HandDeclaration:
    """Read the whole declaration of :func:`parse_urdf`'s elements."""
    fingers = read_fingers(ext, source)
    springs = read_springs(ext, source)
    transmissions = read_transmissions(root, source)
    object_joint, friction = read_object(ext, source)
    return HandDeclaration(
        root.get("name", "hand"), fingers, springs, transmissions, object_joint, friction,
        read_mimics(root, source),
    )  # fmt: skip
