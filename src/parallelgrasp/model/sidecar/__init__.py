"""A hand's sidecar file (YAML or TOML) read into plain data: what its URDF cannot say.

The sidecar sits beside an unmodified URDF or xacro and names the palm link, each finger's
joints and fingertip, the grasped object and its contact points, springs, transmission,
torque limit, friction, contact model and a home grasp (``docs/sidecar.md``). Nothing here
knows Pinocchio: :mod:`parallelgrasp.model.assemble` checks the names against the kinematic
model.

``spec`` (the data types) and ``reader`` (the parsed document, typed access) <- ``surface``
(a primitive's normal at a contact) and ``mesh`` (a mesh object, read with trimesh) <-
``objects`` (the ``object`` key) <- ``check`` (:func:`read_sidecar`, every key checked);
``document`` parses the file (:func:`parse_document`, bounded).
"""

from .check import FINGER_KEYS, TOP_KEYS, read_sidecar
from .document import parse_document
from .mesh import MeshObject
from .objects import check_contact
from .spec import (
    CONTACT_MODELS,
    GRAVITY,
    SHAPES,
    SUFFIXES,
    FingerSpec,
    ObjectSpec,
    Part,
    Sidecar,
    Vector,
)

__all__ = [
    "CONTACT_MODELS",
    "FINGER_KEYS",
    "GRAVITY",
    "SHAPES",
    "SUFFIXES",
    "TOP_KEYS",
    "FingerSpec",
    "MeshObject",
    "ObjectSpec",
    "Part",
    "Sidecar",
    "Vector",
    "check_contact",
    "parse_document",
    "read_sidecar",
]
