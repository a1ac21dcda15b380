"""A hand's sidecar file (YAML or TOML) read into plain data: what its URDF cannot say.

The sidecar sits beside an unmodified URDF or xacro and names the palm link, each finger's
joints and fingertip, the grasped object and its contact points, springs, transmission,
torque limit, friction, contact model and a home grasp (``docs/sidecar.md``). Nothing here
knows Pinocchio: :mod:`.assemble` checks the names against the kinematic model. Every error
names the file, the key and what was expected.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..errors import ModelError
from .extension import Spring, Transmission
from .packages import resolve_uri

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
        contacts: one point a finger on the surface, object frame [m], where the inward
            normal passes through the centre (any point of a sphere, face centres of a box).
    """

    shape: str
    size: tuple[float, ...]
    mass: float
    contacts: tuple[Vector, ...]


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


class _Reader:
    """Typed access to the parsed document; every failure names the file and the key."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, expected: str, got: object = None) -> ModelError:
        shown = "" if got is None else f", got {got!r}"
        return ModelError(self.source, f"key {key}: expected {expected}{shown}")

    def table(self, value: object, key: str, known: tuple[str, ...]) -> Mapping[str, object]:
        if not isinstance(value, Mapping):
            raise self.fail(key, "a table of keys", value)
        for name in value:
            if name not in known:
                where = f"{key}." if key else ""
                raise ModelError(
                    self.source,
                    f"unknown key {where}{name} (expected one of: {', '.join(known)})",
                )
        return value

    def required(self, table: Mapping[str, object], key: str, where: str) -> object:
        if key not in table:
            raise ModelError(self.source, f"missing key {where}{key}")
        return table[key]

    def text(self, value: object, key: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(key, "a non-empty string", value)
        return value.strip()

    def number(self, value: object, key: str, minimum: float | None = None,
               positive: bool = False) -> float:  # fmt: skip
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, "a number", value)
        number = float(value)
        if not math.isfinite(number):
            raise self.fail(key, "a finite number", value)
        if positive and number <= 0:
            raise self.fail(key, "a positive number", value)
        if minimum is not None and number < minimum:
            raise self.fail(key, f"a number >= {minimum:g}", value)
        return number

    def numbers(self, value: object, key: str, length: int | None = None) -> tuple[float, ...]:
        count = "" if length is None else f"{length} "
        if not isinstance(value, (list, tuple)) or (length is not None and len(value) != length):
            raise self.fail(key, f"a list of {count}numbers", value)
        return tuple(self.number(v, f"{key}[{i}]") for i, v in enumerate(value))

    def names(self, value: object, key: str) -> tuple[str, ...]:
        if not isinstance(value, (list, tuple)) or not value:
            raise self.fail(key, "a non-empty list of names", value)
        return tuple(self.text(v, f"{key}[{i}]") for i, v in enumerate(value))

    def items(self, value: object, key: str) -> list[object]:
        if not isinstance(value, (list, tuple)) or not value:
            raise self.fail(key, "a non-empty list", value)
        return list(value)


def parse_document(path: Path) -> Mapping[str, object]:
    """The sidecar's top-level table, from YAML (``.yaml``/``.yml``) or TOML (``.toml``).

    Raises:
        ModelError: a missing file, or text that does not parse (with the parser's reason).
    """
    source = str(path)
    try:
        text = path.read_text()
    except FileNotFoundError as e:
        raise ModelError(source, "file not found") from e
    except OSError as e:
        raise ModelError(source, f"cannot read: {e.strerror}") from e
    if path.suffix == ".toml":
        try:
            import tomllib
        except ModuleNotFoundError:  # Python 3.10
            import tomli as tomllib
        try:
            document = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise ModelError(source, f"malformed TOML: {e}") from e
    else:
        import yaml

        try:
            document = yaml.safe_load(text)
        except yaml.YAMLError as e:
            reason = " ".join(str(e).split())
            raise ModelError(source, f"malformed YAML: {reason}") from e
    if not isinstance(document, Mapping):
        raise ModelError(source, "expected a table of keys at the top level")
    return document


TOP_KEYS = (
    "name", "description", "urdf", "package_dirs", "palm", "fingers", "object", "springs",
    "transmission", "torque_limit", "friction", "contact", "gravity", "home_pose",
)  # fmt: skip


def read_sidecar(path: str | Path) -> Sidecar:
    """Read and type-check a sidecar file.

    Raises:
        ModelError: naming the file, the key and what was expected.
    """
    path = Path(path)
    source = str(path)
    reader = _Reader(source)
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
    obj = _read_object(reader, reader.required(doc, "object", ""), len(fingers))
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
        friction=reader.number(contact.get("friction", 0.7), "contact.friction", positive=True),
        contact_model=contact_model,
        torsional_friction=gamma,
        gravity=gravity,
        home_pose=reader.numbers(reader.required(doc, "home_pose", ""), "home_pose", 6),
    )


def _read_parts(reader: _Reader, value: object, base: Path, package_dirs) -> tuple[Part, ...]:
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


def _read_fingers(reader: _Reader, value: object) -> tuple[FingerSpec, ...]:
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


def _read_limit(reader: _Reader, value: object) -> float | tuple[float, ...] | None:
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


def _read_object(reader: _Reader, value: object, finger_count: int) -> ObjectSpec:
    obj = reader.table(value, "object", ("shape", "size", "mass", "contacts"))
    shape = reader.text(reader.required(obj, "shape", "object."), "object.shape")
    if shape not in SHAPES:
        raise reader.fail("object.shape", "one of " + ", ".join(SHAPES), shape)
    size = reader.numbers(reader.required(obj, "size", "object."), "object.size", SHAPES[shape])
    for i, v in enumerate(size):
        if v <= 0:
            raise reader.fail(f"object.size[{i}]", "a positive length", v)
    contacts = reader.items(reader.required(obj, "contacts", "object."), "object.contacts")
    if len(contacts) != finger_count:
        raise reader.fail("object.contacts", f"{finger_count} points, one a finger", len(contacts))
    points = tuple(reader.numbers(c, f"object.contacts[{k}]", 3) for k, c in enumerate(contacts))
    for k, point in enumerate(points):
        check_contact(reader, shape, size, point, f"object.contacts[{k}]")
    return ObjectSpec(
        shape, size, reader.number(obj.get("mass", 0.0), "object.mass", minimum=0.0), points
    )


def check_contact(reader: _Reader, shape: str, size, point: Vector, key: str) -> None:
    """A contact on the surface where the inward normal passes through the centre.

    The statics take the normal at a contact as pointing from it to the object's centre, so
    a box is touched at face centres and a cylinder at mid-height or at a cap's centre.
    """
    scale = max(size)
    tolerance = 1e-3 * scale
    x, y, z = point
    if shape == "sphere":
        ok = abs(math.sqrt(x * x + y * y + z * z) - 0.5 * size[0]) <= tolerance
        expected = f"a point on the sphere (distance {0.5 * size[0]:g} from the centre)"
    elif shape == "box":
        half = [0.5 * s for s in size]
        off = [abs(abs(c) - h) <= tolerance for c, h in zip(point, half, strict=True)]
        centred = [abs(c) <= tolerance for c in point]
        ok = any(off[i] and all(centred[j] for j in range(3) if j != i) for i in range(3))
        expected = "the centre of a face of the box"
    else:
        radius, half = 0.5 * size[0], 0.5 * size[1]
        side = abs(math.hypot(x, y) - radius) <= tolerance and abs(z) <= tolerance
        cap = math.hypot(x, y) <= tolerance and abs(abs(z) - half) <= tolerance
        ok = side or cap
        expected = "a point of the cylinder's side at mid-height, or a cap's centre"
    if not ok:
        raise reader.fail(key, expected, list(point))


def _read_springs(reader: _Reader, value: object) -> tuple[Spring, ...]:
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
        springs.extend(Spring(joint, stiffness, rest) for joint in joints)
    return tuple(springs)


def _read_transmission(reader: _Reader, value: object) -> tuple[Transmission, ...] | None:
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
