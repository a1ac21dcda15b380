"""Hand models: xacro source -> URDF text -> :class:`HandModel` (Pinocchio model plus metadata).

The URDF is the single source of truth. Fingertip frames, contact points, springs, the cable
coupling and the closed-loop constraints are read from it: springs, contacts and loops from the
``<parallelgrasp>`` extension element, the coupling from URDF ``<transmission>`` elements
(``<mechanicalReduction>`` per joint), the limits from ``<limit>``.
"""

from __future__ import annotations

import ast
import functools
import io
import math
import operator
import os
import tempfile
import threading
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InvalidParameter, ModelError, UnknownParameter

XACRO_NS = "http://www.ros.org/wiki/xacro"
_XACRO_LOCK = threading.Lock()  # xacro keeps module-global state


def models_dir() -> Path:
    """The folder holding the bundled ``*.urdf.xacro`` models (wheel or source checkout)."""
    packaged = Path(__file__).parent / "models"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[2] / "models"


def default_model_path() -> Path:
    """The paper's hand, ``models/three_urs_hand.urdf.xacro``."""
    return models_dir() / "three_urs_hand.urdf.xacro"


# ---------------------------------------------------------------------------------------------
# xacro parameters


@dataclass(frozen=True)
class XacroParameter:
    """One ``<xacro:arg>`` of a model, with its default text."""

    name: str
    default: str


def xacro_parameters(path: str | os.PathLike[str]) -> tuple[XacroParameter, ...]:
    """The ``<xacro:arg>`` declarations of a top-level xacro file, in file order."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except FileNotFoundError as e:
        raise ModelError(str(path), "file not found") from e
    except ET.ParseError as e:
        raise ModelError(str(path), f"malformed XML: {e}") from e
    return tuple(
        XacroParameter(el.get("name", ""), el.get("default", ""))
        for el in root.iter(f"{{{XACRO_NS}}}arg")
    )


def _number(name: str, value: str) -> float:
    try:
        number = float(value)
    except ValueError as e:
        raise InvalidParameter(name, value, "not a number") from e
    if not math.isfinite(number):
        raise InvalidParameter(name, value, "not finite")
    return number


_ARITHMETIC = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
    ast.USub: operator.neg,
    ast.UAdd: operator.pos,
}


def _default_expression(text: str) -> float | None:
    """The value of a default such as ``${-2*pi}``: numbers, ``pi`` and arithmetic only.

    Returns None for anything else (the value is then left to xacro and not checked here).
    """
    text = text.strip()
    if not (text.startswith("${") and text.endswith("}")):
        return None

    def value(node: ast.AST) -> float:
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _ARITHMETIC:
            return _ARITHMETIC[type(node.op)](value(node.left), value(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _ARITHMETIC:
            return _ARITHMETIC[type(node.op)](value(node.operand))
        raise ValueError(text)

    try:
        return value(ast.parse(text[2:-1], mode="eval").body)
    except (SyntaxError, ValueError, ZeroDivisionError, OverflowError):
        return None


def _check_color(name: str, value: str) -> None:
    parts = value.split()
    if len(parts) != 4:
        raise InvalidParameter(name, value, 'expected four numbers "r g b a" in [0, 1]')
    for part in parts:
        channel = _number(name, part)
        if not 0.0 <= channel <= 1.0:
            raise InvalidParameter(name, value, 'expected four numbers "r g b a" in [0, 1]')


def _check_lengths(name: str, value: str, finger_count: str) -> None:
    """A per-finger list "l_1 ... l_n" of positive lengths, one per finger (or empty)."""
    parts = value.split()
    if not parts:
        return
    count = int(_number("finger_count", finger_count))
    if len(parts) != count:
        raise InvalidParameter(name, value, f"need {count} lengths, one per finger")
    for part in parts:
        if _number(name, part) <= 0:
            raise InvalidParameter(name, value, "a length must be positive")


def validate_parameters(values: Mapping[str, str], declared: Mapping[str, str]) -> None:
    """Check xacro parameter values for type and physical sense.

    Args:
        values: the values the user sets (strings, as xacro takes them).
        declared: every declared parameter with its default text; defaults that are xacro
            expressions (``${...}``) are not checked.

    Raises:
        UnknownParameter: a name the model does not declare.
        InvalidParameter: a non-numeric or impossible value.
    """
    for name in values:
        if name not in declared:
            raise UnknownParameter(name, sorted(declared))
    merged = {**declared, **values}

    def numeric(name: str) -> float | None:
        text = merged.get(name)
        if text is None or "$(" in text:
            return None
        if "${" in text:
            return _default_expression(text)
        return _number(name, text)

    for name, text in values.items():
        if name.endswith("_color"):
            _check_color(name, text)
        elif name.endswith("_lengths"):
            _check_lengths(name, text, merged.get("finger_count", "3"))
        else:
            _number(name, text)

    count = numeric("finger_count")
    if count is not None and (count != int(count) or count < 3):
        raise InvalidParameter("finger_count", merged["finger_count"], "need an integer >= 3")
    if count is not None and count > 12:
        raise InvalidParameter("finger_count", merged["finger_count"], "at most 12 fingers")
    for name in merged:
        value = numeric(name) if not name.endswith(("_color", "_lengths")) else None
        if value is None:
            continue
        if (name.endswith(("_length", "_diameter"))) and value <= 0:
            raise InvalidParameter(name, merged[name], "a length must be positive")
        if name.endswith("_stiffness") and value < 0:
            raise InvalidParameter(name, merged[name], "a stiffness must be >= 0")
        if name in ("transmission_ratio", "friction") and value <= 0:
            raise InvalidParameter(name, merged[name], "must be positive")
    palm, obj = numeric("palm_diameter"), numeric("object_diameter")
    if palm is not None and obj is not None and obj >= palm:
        raise InvalidParameter(
            "object_diameter", merged["object_diameter"], f"wider than the palm ({palm:g})"
        )
    for j in range(1, 10):
        lower, upper = numeric(f"joint{j}_lower"), numeric(f"joint{j}_upper")
        if lower is not None and upper is not None and lower >= upper:
            raise InvalidParameter(f"joint{j}_lower", merged[f"joint{j}_lower"], "not below upper")
        rest = numeric(f"joint{j}_rest_angle")
        if rest is not None and lower is not None and upper is not None:
            if not lower <= rest <= upper:
                raise InvalidParameter(
                    f"joint{j}_rest_angle",
                    merged[f"joint{j}_rest_angle"],
                    f"outside the joint limits [{lower:g}, {upper:g}]",
                )


def generate_urdf(
    path: str | os.PathLike[str] | None = None, params: Mapping[str, object] | None = None
) -> str:
    """Expand a xacro model into URDF text.

    Args:
        path: a ``*.urdf.xacro`` file; the paper's hand when omitted.
        params: xacro args to set, ``{"palm_diameter": 2.4}``; values are converted to text.

    Returns:
        The URDF document as a string.
    """
    path = Path(path) if path is not None else default_model_path()
    path = path.resolve()
    values = {str(k): _as_text(v) for k, v in (params or {}).items()}
    declared = {p.name: p.default for p in xacro_parameters(path)}
    validate_parameters(values, declared)
    return _expand_cached(str(path), path.stat().st_mtime_ns, tuple(sorted(values.items())))


def _as_text(value: object) -> str:
    if isinstance(value, float):
        return repr(value)
    return str(value)


@functools.lru_cache(maxsize=64)
def _expand_cached(path: str, mtime: int, items: tuple[tuple[str, str], ...]) -> str:
    del mtime  # part of the cache key only: an edited file is expanded again
    import xacro

    with _XACRO_LOCK:
        try:
            document = xacro.process_file(path, mappings=dict(items))
        except xacro.XacroException as e:
            raise ModelError(path, f"xacro: {e}") from e
        except Exception as e:  # expat, file errors and xacro's own bugs surface here
            raise ModelError(path, f"xacro could not expand the file: {e}") from e
    return document.toprettyxml(indent="  ")


# ---------------------------------------------------------------------------------------------
# URDF -> HandModel


@contextmanager
def _captured_stderr_fd():
    """Capture what C code prints on file descriptor 2 (urdfdom explains its errors there)."""
    captured: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as sink:
        saved = os.dup(2)
        try:
            os.dup2(sink.fileno(), 2)
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            captured.append(sink.read().decode(errors="replace"))


def _build_pinocchio_model(urdf: str, source: str):
    import pinocchio as pin

    with _captured_stderr_fd() as err:
        try:
            model = pin.buildModelFromXML(urdf)
        except (ValueError, RuntimeError) as e:
            failure = e
        else:
            failure = None
    if failure is not None:
        reason = " ".join(line.strip() for line in err[0].splitlines() if line.strip())
        raise ModelError(source, f"Pinocchio rejected the URDF: {reason or failure}") from failure
    return model


@dataclass(frozen=True)
class Finger:
    """One finger: its joints (base to tip), fingertip frame and the object's contact frame.

    ``ik_lower``/``ik_upper`` bound the finger's assembly mode (the branch of its inverse
    kinematics that grasps), ``ik_seed`` is where the numeric IK starts inside it.
    """

    name: str
    joint_names: tuple[str, ...]
    tip_frame: str
    contact_frame: str
    ik_seed: tuple[float, ...]
    ik_lower: tuple[float, ...]
    ik_upper: tuple[float, ...]


@dataclass(frozen=True)
class Actuator:
    """One actuator and the joints it drives: ``tau_joint = reduction * effort``."""

    name: str
    joint_indices: tuple[int, ...]
    reductions: tuple[float, ...]

    @property
    def is_cable(self) -> bool:
        """True when the actuator couples two or more joints (a pulling cable)."""
        return len(self.joint_indices) > 1


@dataclass(frozen=True, eq=False)
class HandModel:
    """A hand read from URDF: the Pinocchio model and what the parallel-robot view needs.

    Joint arrays are finger-major, shape ``(m,)``: finger 1 joints 1..s, then finger 2, ...

    Attributes:
        name: the URDF robot name.
        source: where the model came from (a path or ``"<urdf text>"``).
        urdf: the URDF text.
        model: the ``pinocchio.Model`` (fingers and the object's free joint).
        fingers: the fingers, in order.
        joint_names: ``(m,)`` finger joint names.
        q_indices: ``(m,)`` index of each finger joint in Pinocchio's q (not v: the object's
            free joint may come first, with 7 coordinates but 6 velocities).
        lower, upper: ``(m,)`` joint limits [rad].
        stiffness: ``(m,)`` spring constants K [torque/rad]; ``c_tau = -K (theta - delta)``.
        rest_angles: ``(m,)`` spring rest angles delta [rad].
        actuators: the actuators from the URDF transmissions.
        friction: Coulomb friction coefficient mu at every contact.
        contact_points: ``(n, 3)`` contact points in the object frame.
        base_points: ``(n, 3)`` first-joint origins of the fingers, palm frame.
        tip_frame_ids: ``(n,)`` Pinocchio frame ids of the fingertips.
        object_joint: name of the object's floating joint.
        parameters: the xacro args the model was generated with (empty for plain URDF).
    """

    name: str
    source: str
    urdf: str
    model: object
    fingers: tuple[Finger, ...]
    joint_names: tuple[str, ...]
    q_indices: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    stiffness: np.ndarray
    rest_angles: np.ndarray
    actuators: tuple[Actuator, ...]
    friction: float
    contact_points: np.ndarray
    base_points: np.ndarray
    tip_frame_ids: np.ndarray
    object_joint: str
    parameters: Mapping[str, str] = field(default_factory=dict)

    @property
    def finger_count(self) -> int:
        """Number of fingers n."""
        return len(self.fingers)

    @property
    def joint_count(self) -> int:
        """Number of finger joints m."""
        return len(self.joint_names)

    @property
    def joints_per_finger(self) -> int:
        """Joints per finger s (every finger has the same number)."""
        return len(self.fingers[0].joint_names)

    def coupling_matrix(self, ratio: float | None = None) -> np.ndarray:
        """Joint torques from actuator efforts, ``a_tau = C @ effort``.

        Args:
            ratio: when given, every cable's transmission ratio: the reduction of each further
                joint of a cable becomes ``ratio`` times the reduction of its first joint.

        Returns:
            ``(m, n_act)`` matrix C.
        """
        matrix = np.zeros((self.joint_count, len(self.actuators)))
        for column, actuator in enumerate(self.actuators):
            reductions = list(actuator.reductions)
            if ratio is not None and actuator.is_cable:
                reductions = [reductions[0]] + [ratio * reductions[0]] * (len(reductions) - 1)
            matrix[list(actuator.joint_indices), column] = reductions
        return matrix

    @property
    def transmission_ratio(self) -> float:
        """The cable ratio r = r_3 / r_2 of the first cable (1.0 when there is no cable)."""
        for actuator in self.actuators:
            if actuator.is_cable:
                return actuator.reductions[1] / actuator.reductions[0]
        return 1.0

    def configuration(self, joint_angles: np.ndarray, object_pose: np.ndarray | None = None):
        """Pinocchio's q from finger joint angles ``(m,)`` and an optional object pose.

        Args:
            joint_angles: ``(m,)`` finger joint angles [rad].
            object_pose: ``(7,)`` ``[x, y, z, qx, qy, qz, qw]`` of the object in the palm frame.
        """
        import pinocchio as pin

        q = pin.neutral(self.model)
        q[self.q_indices] = joint_angles
        if object_pose is not None:
            joint_id = self.model.getJointId(self.object_joint)
            start = self.model.idx_qs[joint_id]
            q[start : start + 7] = object_pose
        return q


def _floats(text: str | None, name: str, source: str) -> tuple[float, ...]:
    try:
        return tuple(float(x) for x in (text or "").split())
    except ValueError as e:
        raise ModelError(source, f"{name}: expected numbers, got {text!r}") from e


def _parse_extension(urdf: str, source: str):
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as e:
        raise ModelError(source, f"malformed XML: {e}") from e
    ext = root.find("parallelgrasp")
    if ext is None:
        raise ModelError(source, "no <parallelgrasp> element: fingers and contacts are undeclared")
    return root, ext


def load_urdf(urdf: str, source: str = "<urdf text>", parameters=None) -> HandModel:
    """Build a :class:`HandModel` from URDF text.

    Raises:
        ModelError: the URDF is malformed, Pinocchio rejects it, or the extension element is
            missing or inconsistent.
    """
    root, ext = _parse_extension(urdf, source)
    model = _build_pinocchio_model(urdf, source)
    frame_names = {f.name for f in model.frames}

    fingers = []
    for el in ext.findall("finger"):
        joints = tuple((el.get("joints") or "").split())
        tip, contact = el.get("tip_frame", ""), el.get("contact_frame", "")
        for frame in (tip, contact):
            if frame not in frame_names:
                raise ModelError(source, f"finger {el.get('name')}: no frame named {frame!r}")
        for joint in joints:
            if not model.existJointName(joint):
                raise ModelError(source, f"finger {el.get('name')}: no joint named {joint!r}")
        seed = _floats(el.get("ik_seed"), "ik_seed", source) or (0.0,) * len(joints)
        lower = _floats(el.get("ik_lower"), "ik_lower", source) or (-math.inf,) * len(joints)
        upper = _floats(el.get("ik_upper"), "ik_upper", source) or (math.inf,) * len(joints)
        if not len(seed) == len(lower) == len(upper) == len(joints):
            raise ModelError(
                source,
                f"finger {el.get('name')}: ik_seed, ik_lower, ik_upper need one value a joint",
            )
        fingers.append(
            Finger(
                el.get("name", f"finger{len(fingers) + 1}"),
                joints,
                tip,
                contact,
                seed,
                lower,
                upper,
            )
        )
    if len(fingers) < 3:
        raise ModelError(source, f"{len(fingers)} fingers declared; a grasp needs at least 3")
    if len({len(f.joint_names) for f in fingers}) != 1:
        raise ModelError(source, "every finger must have the same number of joints")

    joint_names = tuple(j for f in fingers for j in f.joint_names)
    joint_ids = [model.getJointId(j) for j in joint_names]
    for jid, name in zip(joint_ids, joint_names, strict=True):
        if model.nqs[jid] != 1 or model.nvs[jid] != 1:
            raise ModelError(source, f"joint {name!r} is not a one-degree-of-freedom joint")
    q_indices = np.array([model.idx_qs[j] for j in joint_ids])
    index_of = {name: i for i, name in enumerate(joint_names)}

    stiffness = np.zeros(len(joint_names))
    rest = np.zeros(len(joint_names))
    for el in ext.findall("spring"):
        joint = el.get("joint", "")
        if joint not in index_of:
            raise ModelError(source, f"spring on unknown finger joint {joint!r}")
        (k_value,) = _floats(el.get("stiffness", "0"), "stiffness", source)
        (d_value,) = _floats(el.get("rest_angle", "0"), "rest_angle", source)
        stiffness[index_of[joint]], rest[index_of[joint]] = k_value, d_value

    actuators = []
    for el in root.findall("transmission"):
        indices, reductions = [], []
        for joint_el in el.findall("joint"):
            name = joint_el.get("name", "")
            if name not in index_of:
                raise ModelError(source, f"transmission {el.get('name')}: unknown joint {name!r}")
            text = joint_el.findtext("mechanicalReduction", default="1")
            indices.append(index_of[name])
            reductions.append(_floats(text, "mechanicalReduction", source)[0])
        actuator_el = el.find("actuator")
        name = actuator_el.get("name") if actuator_el is not None else el.get("name", "")
        actuators.append(Actuator(name, tuple(indices), tuple(reductions)))
    driven = [i for a in actuators for i in a.joint_indices]
    if len(driven) != len(set(driven)):
        raise ModelError(source, "a joint is driven by two transmissions")
    for i, name in enumerate(joint_names):  # undeclared joints are driven directly
        if i not in driven:
            actuators.append(Actuator(f"{name}_motor", (i,), (1.0,)))

    object_joint = ext.get("object_joint", "")
    if not model.existJointName(object_joint):
        raise ModelError(source, f"object_joint {object_joint!r} is not a joint of the model")
    (friction,) = _floats(ext.get("friction", "nan"), "friction", source)
    if not friction > 0:
        raise ModelError(source, f"friction must be positive, got {friction}")

    import pinocchio as pin

    data = model.createData()
    q0 = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q0)
    object_id = model.getJointId(object_joint)
    oMobject = data.oMi[object_id]
    contact_points = np.array(
        [
            (oMobject.actInv(data.oMf[model.getFrameId(f.contact_frame)])).translation
            for f in fingers
        ]
    )
    base_points = np.array(
        [data.oMi[model.getJointId(f.joint_names[0])].translation for f in fingers]
    )
    lower = np.array([model.lowerPositionLimit[i] for i in q_indices])
    upper = np.array([model.upperPositionLimit[i] for i in q_indices])
    for i in np.flatnonzero((rest < lower) | (rest > upper)):
        raise ModelError(
            source,
            f"spring rest angle {rest[i]:g} of {joint_names[i]} is outside its joint limits "
            f"[{lower[i]:g}, {upper[i]:g}]",
        )
    return HandModel(
        name=root.get("name", "hand"),
        source=source,
        urdf=urdf,
        model=model,
        fingers=tuple(fingers),
        joint_names=joint_names,
        q_indices=q_indices,
        lower=lower,
        upper=upper,
        stiffness=stiffness,
        rest_angles=rest,
        actuators=tuple(actuators),
        friction=friction,
        contact_points=contact_points,
        base_points=base_points,
        tip_frame_ids=np.array([model.getFrameId(f.tip_frame) for f in fingers]),
        object_joint=object_joint,
        parameters=dict(parameters or {}),
    )


def load_hand(
    source: str | os.PathLike[str] | None = None, params: Mapping[str, object] | None = None
) -> HandModel:
    """Load a hand from a xacro file (with parameters), a URDF file, or URDF text.

    Args:
        source: ``*.xacro`` path, ``*.urdf`` path, or URDF text (starting with ``<``); the
            paper's hand when omitted.
        params: xacro args, only for xacro sources.

    Raises:
        ModelError: missing or malformed file; UnknownParameter / InvalidParameter for params.
    """
    if source is None:
        source = default_model_path()
    text = str(source)
    if text.lstrip().startswith("<"):
        if params:
            raise ModelError("<urdf text>", "xacro parameters need a xacro source")
        return load_urdf(text)
    path = Path(text)
    if not path.is_file():
        raise ModelError(text, "file not found")
    if path.name.endswith(".xacro"):
        values = {str(k): _as_text(v) for k, v in (params or {}).items()}
        return load_urdf(generate_urdf(path, values), str(path), values)
    if params:
        raise ModelError(text, "xacro parameters need a xacro source, not plain URDF")
    return load_urdf(path.read_text(), str(path))


def load_with_yourdfpy(urdf: str):
    """Load URDF text with yourdfpy (a second, independent parser)."""
    import yourdfpy

    return yourdfpy.URDF.load(io.BytesIO(urdf.encode()))
