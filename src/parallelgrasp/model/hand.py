"""Hand models: xacro source -> URDF text -> :class:`HandModel` (Pinocchio model plus metadata).

The URDF is the single source of truth. Fingertip frames, contact points, springs, the cable
coupling and the closed-loop constraints are read from it: springs, contacts and loops from the
``<parallelgrasp>`` extension element, the coupling from URDF ``<transmission>`` elements
(``<mechanicalReduction>`` per joint), the limits from ``<limit>``.
"""

from __future__ import annotations

import io
import math
import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ModelError
from ..xacro_model import default_model_path as default_model_path
from ..xacro_model import generate_urdf as generate_urdf
from ..xacro_model import models_dir as models_dir
from ..xacro_model import parameter_text
from ..xacro_model import xacro_parameters as xacro_parameters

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
        values = {str(k): parameter_text(v) for k, v in (params or {}).items()}
        return load_urdf(generate_urdf(path, values), str(path), values)
    if params:
        raise ModelError(text, "xacro parameters need a xacro source, not plain URDF")
    return load_urdf(path.read_text(), str(path))


def load_with_yourdfpy(urdf: str):
    """Load URDF text with yourdfpy (a second, independent parser)."""
    import yourdfpy

    return yourdfpy.URDF.load(io.BytesIO(urdf.encode()))
