"""The grasped object in an assembled URDF: its free link, inertia and contact links.

Plain URDF, written with :mod:`xml.etree.ElementTree`: the object as a free body on
``grasped_object_joint`` under the palm, its visual (a primitive, or a mesh drawn from its
file and moved so that its mass centre is the origin), and a ``<finger>_contact`` link at each
fingertip point (the pad's centre where the finger has a pad).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence

import numpy as np

from .sidecar import ObjectSpec, Sidecar

PALM_LINK = "grasp_palm"
OBJECT_LINK = "grasped_object"
OBJECT_JOINT = "grasped_object_joint"
OBJECT_RGBA = "0.30 0.75 0.40 0.9"


def _fmt(values: Sequence[float]) -> str:
    return " ".join(repr(float(v)) for v in values)


def _origin(parent: ET.Element, xyz: Sequence[float], rpy: Sequence[float]) -> None:
    ET.SubElement(parent, "origin", xyz=_fmt(xyz), rpy=_fmt(rpy))


def fixed_joint(robot: ET.Element, name: str, parent: str, child: str, xyz, rpy) -> None:
    """A fixed ``<joint>`` in ``robot`` from ``parent`` to ``child`` at ``xyz``, ``rpy``."""
    joint = ET.SubElement(robot, "joint", name=name, type="fixed")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    _origin(joint, xyz, rpy)


def _inertia(obj: ObjectSpec) -> np.ndarray:
    """``(3, 3)`` inertia of the uniform solid about its centre, object axes [kg m^2]."""
    m = obj.mass
    if obj.mesh is not None:
        return m / obj.mesh.volume * obj.mesh.unit_inertia
    if obj.shape == "sphere":
        value = 0.1 * m * obj.size[0] ** 2
        return np.diag([value, value, value])
    if obj.shape == "box":
        a, b, c = obj.size
        x, y, z = m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12
        return np.diag([x, y, z])
    radius, length = 0.5 * obj.size[0], obj.size[1]
    side = m * (3 * radius * radius + length * length) / 12
    return np.diag([side, side, 0.5 * m * radius * radius])


def contact_targets(sidecar: Sidecar) -> np.ndarray:
    """``(n, 3)`` where each fingertip point sits, object frame.

    That is the surface contact moved out of the object along the surface's normal by the
    finger's pad radius: the pad's centre (the fingertip point) when the pad touches there.
    """
    points = np.array(sidecar.object.contacts, dtype=float)
    radii = np.array([f.radius for f in sidecar.fingers])
    return points - radii[:, None] * contact_normals(sidecar)


def contact_normals(sidecar: Sidecar) -> np.ndarray:
    """``(n, 3)`` unit inward normals at the contacts, object frame."""
    return np.array(sidecar.object.normals, dtype=float).reshape(-1, 3)


def add_object(robot: ET.Element, sidecar: Sidecar) -> None:
    """The object's free joint and link (inertia, visual) and its contact links, in ``robot``."""
    obj = sidecar.object
    joint = ET.SubElement(robot, "joint", name=OBJECT_JOINT, type="floating")
    ET.SubElement(joint, "parent", link=PALM_LINK)
    ET.SubElement(joint, "child", link=OBJECT_LINK)
    link = ET.SubElement(robot, "link", name=OBJECT_LINK)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "mass", value=repr(obj.mass))
    tensor = _inertia(obj)
    ET.SubElement(
        inertial, "inertia", ixx=repr(float(tensor[0, 0])), iyy=repr(float(tensor[1, 1])),
        izz=repr(float(tensor[2, 2])), ixy=repr(float(tensor[0, 1])),
        ixz=repr(float(tensor[0, 2])), iyz=repr(float(tensor[1, 2])),
    )  # fmt: skip
    visual = ET.SubElement(link, "visual")
    # a mesh is drawn from its file, scaled, then moved so that its mass centre is the origin
    shift = (0, 0, 0) if obj.mesh is None else tuple(-c for c in obj.mesh.centre)
    _origin(visual, shift, (0, 0, 0))
    geometry = ET.SubElement(visual, "geometry")
    if obj.mesh is not None:
        ET.SubElement(
            geometry, "mesh", filename=str(obj.mesh.path.resolve()), scale=_fmt(obj.mesh.scale)
        )
    elif obj.shape == "box":
        ET.SubElement(geometry, "box", size=_fmt(obj.size))
    elif obj.shape == "sphere":
        ET.SubElement(geometry, "sphere", radius=repr(0.5 * obj.size[0]))
    else:
        ET.SubElement(
            geometry, "cylinder", radius=repr(0.5 * obj.size[0]), length=repr(obj.size[1])
        )
    material = ET.SubElement(visual, "material", name=f"{PALM_LINK}_object_material")
    ET.SubElement(material, "color", rgba=OBJECT_RGBA)
    for finger, target in zip(sidecar.fingers, contact_targets(sidecar), strict=True):
        ET.SubElement(robot, "link", name=f"{finger.name}_contact")
        fixed_joint(
            robot, f"{finger.name}_contact_joint", OBJECT_LINK, f"{finger.name}_contact",
            target, (0, 0, 0),
        )  # fmt: skip
