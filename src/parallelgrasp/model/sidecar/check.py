"""A sidecar file read: every key of its document checked into a :class:`.spec.Sidecar`.

Types and ranges only (a finger's 2 to 4 joints, positive sizes, contacts on the object's
surface, ...); the names are checked against the URDF by :mod:`parallelgrasp.model.assemble`.
Every error names the file, the key and what was expected.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ..couplings import Coupling
from ..extension import MAX_FRICTION, Spring, Transmission
from ..packages import resolve_uri
from .document import parse_document
from .objects import read_object
from .reader import Reader
from .spec import (
    CONTACT_MODELS,
    GRAVITY,
    FingerSpec,
    Part,
    Sidecar,
)

TOP_KEYS = (
    "name", "description", "urdf", "package_dirs", "palm", "fingers", "object", "springs",
    "transmission", "torque_limit", "friction", "contact", "gravity", "home_pose", "couplings",
)  # fmt: skip


def read_sidecar(path: str | Path) -> Sidecar:
    """Read and type-check a sidecar file.

    Raises:
        ModelError: naming the file, the key and what was expected.
    """
    path = Path(path)
    source = str(path)
    reader = Reader(source)
    doc = reader.table(parse_document(path), "", TOP_KEYS)
    base = path.resolve().parent
    package_dirs = tuple(
        (base / d).resolve()
        for d in (
            reader.names(doc["package_dirs"], "package_dirs") if "package_dirs" in doc else ()
        )
    )
    parts = _read_parts(reader, reader.required(doc, "urdf", ""), base, package_dirs)
    palm = reader.table(reader.required(doc, "palm", ""), "palm", ("link", "xyz", "rpy"))
    fingers = _read_fingers(reader, reader.required(doc, "fingers", ""))
    obj = read_object(
        reader, reader.required(doc, "object", ""), len(fingers), base, package_dirs
    )
    contact = reader.table(
        doc.get("contact", {}), "contact", ("model", "friction", "torsional_friction")
    )
    contact_model = reader.text(contact.get("model", "point"), "contact.model")
    if contact_model not in CONTACT_MODELS:
        raise reader.fail("contact.model", "'point' or 'soft'", contact_model)
    gamma = reader.number(contact.get("torsional_friction", 0.0), "contact.torsional_friction", 0)
    if contact_model == "soft" and gamma <= 0:
        raise reader.fail("contact.torsional_friction", "a positive length for a soft contact")
    limit = _read_limit(reader, doc.get("torque_limit"))
    gravity = reader.numbers(doc["gravity"], "gravity", 3) if "gravity" in doc else (0, 0, -GRAVITY)
    return Sidecar(
        source=source,
        name=reader.text(doc.get("name", path.stem.split(".")[0]), "name"),
        description=str(doc.get("description", "")).strip(),
        parts=parts,
        package_dirs=package_dirs,
        palm_link=reader.text(reader.required(palm, "link", "palm."), "palm.link"),
        palm_xyz=reader.numbers(palm.get("xyz", [0, 0, 0]), "palm.xyz", 3),
        palm_rpy=reader.numbers(palm.get("rpy", [0, 0, 0]), "palm.rpy", 3),
        fingers=fingers,
        object=obj,
        springs=_read_springs(reader, doc.get("springs", [])),
        transmissions=_read_transmission(reader, doc.get("transmission", "urdf")),
        torque_limit=limit,
        friction=reader.number(
            contact.get("friction", 0.7), "contact.friction", positive=True, maximum=MAX_FRICTION
        ),
        contact_model=contact_model,
        torsional_friction=gamma,
        gravity=gravity,
        home_pose=reader.numbers(reader.required(doc, "home_pose", ""), "home_pose", 6),
        couplings=_read_couplings(reader, doc.get("couplings", [])),
    )


def _read_parts(reader: Reader, value: object, base: Path, package_dirs) -> tuple[Part, ...]:
    """``urdf``: one file name, or a list of parts ``{file, prefix, xyz, rpy, args, root}``."""
    entries = [{"file": value}] if isinstance(value, str) else reader.items(value, "urdf")
    parts = []
    for i, entry in enumerate(entries):
        key = "urdf" if isinstance(value, str) else f"urdf[{i}]"
        entry = reader.table(entry, key, ("file", "prefix", "xyz", "rpy", "args", "root"))
        file_key = key if isinstance(value, str) else f"{key}.file"
        uri = reader.text(reader.required(entry, "file", f"{key}."), file_key)
        path = resolve_uri(uri, base, package_dirs, reader.source, file_key)
        args = reader.table(entry.get("args", {}), f"{key}.args", tuple(entry.get("args", {})))
        if args and not path.name.endswith(".xacro"):
            raise reader.fail(f"{key}.args", "no xacro args for a plain URDF file")
        parts.append(
            Part(
                path=path,
                prefix=str(entry.get("prefix", "")),
                xyz=reader.numbers(entry.get("xyz", [0, 0, 0]), f"{key}.xyz", 3),
                rpy=reader.numbers(entry.get("rpy", [0, 0, 0]), f"{key}.rpy", 3),
                args={str(k): str(v) for k, v in args.items()},
                root=reader.text(entry["root"], f"{key}.root") if "root" in entry else None,
            )
        )
    return tuple(parts)


FINGER_KEYS = (
    "name", "joints", "tip", "contact_offset", "radius", "ik_seed", "ik_lower", "ik_upper",
)  # fmt: skip


def _read_fingers(reader: Reader, value: object) -> tuple[FingerSpec, ...]:
    fingers = []
    for k, entry in enumerate(reader.items(value, "fingers")):
        key = f"fingers[{k}]"
        entry = reader.table(entry, key, FINGER_KEYS)
        joints = reader.names(reader.required(entry, "joints", f"{key}."), f"{key}.joints")
        if not 2 <= len(joints) <= 4:
            raise reader.fail(f"{key}.joints", "2 to 4 joints", list(joints))
        box = {
            name: reader.numbers(entry[name], f"{key}.{name}", len(joints))
            if name in entry
            else None
            for name in ("ik_seed", "ik_lower", "ik_upper")
        }
        fingers.append(
            FingerSpec(
                name=reader.text(entry.get("name", f"finger{k + 1}"), f"{key}.name"),
                joints=joints,
                tip=reader.text(reader.required(entry, "tip", f"{key}."), f"{key}.tip"),
                contact_offset=reader.numbers(
                    entry.get("contact_offset", [0, 0, 0]), f"{key}.contact_offset", 3
                ),
                radius=reader.number(entry.get("radius", 0.0), f"{key}.radius", minimum=0.0),
                **box,
            )
        )
    if len(fingers) < 3:
        raise reader.fail("fingers", "at least 3 fingers (a precision grasp)", len(fingers))
    names = [f.name for f in fingers]
    if len(set(names)) != len(names):
        raise reader.fail("fingers", "distinct finger names", names)
    return tuple(fingers)


def _read_limit(reader: Reader, value: object) -> float | tuple[float, ...] | None:
    """``torque_limit``: one positive number, or a list of them (one an actuator)."""
    if value is None:
        return None
    if isinstance(value, (list, tuple)):
        limits = reader.numbers(value, "torque_limit")
        for i, v in enumerate(limits):
            if v <= 0:
                raise reader.fail(f"torque_limit[{i}]", "a positive number", v)
        return limits
    return reader.number(value, "torque_limit", positive=True)


def _read_springs(reader: Reader, value: object) -> tuple[Spring, ...]:
    """``springs``: a list of ``{joints: [...], stiffness: K, rest_angle: delta}``."""
    if value in ([], None):
        return ()
    springs = []
    for i, entry in enumerate(reader.items(value, "springs")):
        key = f"springs[{i}]"
        entry = reader.table(entry, key, ("joints", "stiffness", "rest_angle"))
        joints = reader.names(reader.required(entry, "joints", f"{key}."), f"{key}.joints")
        stiffness = reader.number(entry.get("stiffness", 0.0), f"{key}.stiffness", minimum=0.0)
        rest = reader.number(entry.get("rest_angle", 0.0), f"{key}.rest_angle")
        for joint in joints:  # a joint has one spring: a second one would silently win
            if any(spring.joint == joint for spring in springs):
                raise reader.fail(f"{key}.joints", f"a joint in one spring, once ({joint!r} again)")
            springs.append(Spring(joint, stiffness, rest))
    return tuple(springs)


def _read_transmission(reader: Reader, value: object) -> tuple[Transmission, ...] | None:
    """``transmission``: ``urdf``, ``direct``, or a list of actuators.

    ``urdf``: its ``<transmission>`` elements; ``direct``: a motor a joint; a list:
    ``{name, joints: {joint: reduction}, pull_only}`` each.
    """
    if value == "urdf":
        return None
    if value == "direct":
        return ()
    if isinstance(value, str):
        raise reader.fail("transmission", "'urdf', 'direct' or a list of actuators", value)
    actuators = []
    for i, entry in enumerate(reader.items(value, "transmission")):
        key = f"transmission[{i}]"
        entry = reader.table(entry, key, ("name", "joints", "pull_only"))
        joints = reader.table(
            reader.required(entry, "joints", f"{key}."), f"{key}.joints",
            tuple(entry.get("joints", {}) if isinstance(entry.get("joints"), Mapping) else ()),
        )  # fmt: skip
        if not joints:
            raise reader.fail(f"{key}.joints", "a table joint: reduction with one joint or more")
        reductions = tuple(reader.number(r, f"{key}.joints.{j}") for j, r in joints.items())
        if any(r == 0 for r in reductions):
            raise reader.fail(f"{key}.joints", "non-zero reductions", list(reductions))
        pull = entry.get("pull_only", len(joints) > 1)
        if not isinstance(pull, bool):
            raise reader.fail(f"{key}.pull_only", "true or false", pull)
        name = reader.text(entry.get("name", f"motor{i + 1}"), f"{key}.name")
        actuators.append(Transmission(name, name, tuple(joints), reductions, pull))
    return tuple(actuators)


def _read_couplings(reader: Reader, value: object) -> tuple[Coupling, ...]:
    """``couplings``: a list of ``{joint, follows, multiplier, offset}``, beyond the ``<mimic>``.

    ``theta_joint = multiplier * theta_follows + offset`` (multiplier 1 and offset 0 by default).
    """
    if value in ([], None):
        return ()
    couplings = []
    for i, entry in enumerate(reader.items(value, "couplings")):
        key = f"couplings[{i}]"
        entry = reader.table(entry, key, ("joint", "follows", "multiplier", "offset"))
        joint = reader.text(reader.required(entry, "joint", f"{key}."), f"{key}.joint")
        leader = reader.text(reader.required(entry, "follows", f"{key}."), f"{key}.follows")
        multiplier = reader.number(entry.get("multiplier", 1.0), f"{key}.multiplier")
        if multiplier == 0:
            raise reader.fail(f"{key}.multiplier", "a non-zero number", multiplier)
        offset = reader.number(entry.get("offset", 0.0), f"{key}.offset")
        couplings.append(Coupling(joint, leader, multiplier, offset, f"key {key}"))
    return tuple(couplings)
