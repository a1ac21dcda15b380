"""What a sidecar file says, as plain data: the hand's parts, fingers, object and limits.

:func:`.read.read_sidecar` fills these in from the file; :mod:`parallelgrasp.model.assemble`
checks the names against the URDF.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..couplings import Coupling
from ..extension import Spring, Transmission

SHAPES = {"box": 3, "sphere": 1, "cylinder": 2}  # size values: edges; diameter; diameter, length
CONTACT_MODELS = ("point", "soft")
SUFFIXES = (".yaml", ".yml", ".toml")
GRAVITY = 9.81  # [m/s^2]

Vector = tuple[float, float, float]


@dataclass(frozen=True)
class Part:
    """One URDF or xacro file of the hand, mounted under the sidecar's ``mount`` link.

    Attributes:
        path: the file.
        prefix: put before every link, joint and material name of the file ('' for none).
        xyz, rpy: placement of the file's root link in the mount link [m, rad].
        args: xacro args (xacro files only).
        root: keep only the subtree under this link of the file (its own name, before the
            prefix): a hand inside a whole robot; None keeps every link.
    """

    path: Path
    prefix: str
    xyz: Vector
    rpy: Vector
    args: Mapping[str, str]
    root: str | None = None


@dataclass(frozen=True)
class FingerSpec:
    """One finger: its joints (base to tip), fingertip link, contact offset and pad radius.

    Attributes:
        name: the finger's name.
        joints: joint names, base to tip.
        tip: the link whose frame carries the fingertip.
        contact_offset: ``(3,)`` the fingertip point in the tip link's frame [m].
        radius: fingertip pad radius [m]: the pad's centre sits this far out of the object
            along the surface normal at the contact.
        ik_seed, ik_lower, ik_upper: the assembly-mode box and where the numeric IK starts
            inside it (one value a joint; None: the joint limits and their midpoint).
    """

    name: str
    joints: tuple[str, ...]
    tip: str
    contact_offset: Vector
    radius: float
    ik_seed: tuple[float, ...] | None
    ik_lower: tuple[float, ...] | None
    ik_upper: tuple[float, ...] | None


@dataclass(frozen=True)
class ObjectSpec:
    """The grasped object; its frame's origin is its centre (of the shape and of mass).

    Attributes:
        shape: ``"box"``, ``"sphere"`` or ``"cylinder"`` (axis along the object's z).
        size: box edge lengths (3); sphere diameter (1); cylinder diameter and length (2) [m].
        mass: [kg].
        contacts: one point a finger on the surface, object frame [m].
        normals: the unit inward surface normal at each contact, object frame (the
            surface's, or the one the sidecar states).
        mesh: a mesh object's mesh (:class:`.mesh.MeshObject`), None for a primitive; its
            ``shape`` is then ``"mesh"`` and ``size`` its bounding box's extents.
        projections: a mesh object's distance of each contact as given from the surface
            point that replaced it [m].
    """

    shape: str
    size: tuple[float, ...]
    mass: float
    contacts: tuple[Vector, ...]
    normals: tuple[Vector, ...] = ()
    mesh: object = None
    projections: tuple[float, ...] = ()


@dataclass(frozen=True)
class Sidecar:
    """A sidecar file read and checked for types; names are checked against the URDF later.

    Attributes:
        source: the sidecar's path (for messages).
        name: the hand's name.
        description: one line on where the hand comes from.
        parts: the URDF/xacro files, in order.
        package_dirs: folders named after packages, for ``package://`` URIs.
        palm_link, palm_xyz, palm_rpy: the palm frame is this link's frame moved by the
            offset; its z must be the palm normal, pointing to the object.
        fingers: in order.
        object: the object.
        springs: joint springs.
        transmissions: the actuators; None: the URDF's ``<transmission>`` elements.
        torque_limit: limit on |actuation torque|, one for every actuator or one an actuator
            (in the order of the transmission); None: the URDF effort limits.
        friction: Coulomb coefficient mu; contact_model ``"point"`` or ``"soft"``;
        torsional_friction: a soft contact's gamma [m].
        gravity: ``(3,)`` gravity in the palm frame [m/s^2] (the load is mass x gravity).
        home_pose: ``(6,)`` ``PX PY PZ YAW PITCH ROLL`` of the home grasp [m, rad].
        couplings: position couplings beyond the URDF's ``<mimic>`` elements (key
            ``couplings``).
    """

    source: str
    name: str
    description: str
    parts: tuple[Part, ...]
    package_dirs: tuple[Path, ...]
    palm_link: str
    palm_xyz: Vector
    palm_rpy: Vector
    fingers: tuple[FingerSpec, ...]
    object: ObjectSpec
    springs: tuple[Spring, ...]
    transmissions: tuple[Transmission, ...] | None
    torque_limit: float | tuple[float, ...] | None
    friction: float
    contact_model: str
    torsional_friction: float
    gravity: Vector
    home_pose: tuple[float, ...]
    couplings: tuple[Coupling, ...] = ()
