"""A :class:`HandModel` built from the Pinocchio model and the URDF's declaration.

Each step checks one part of the declaration (:mod:`.extension`) against the kinematic model
and turns it into the arrays the toolkit computes with.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from contextlib import contextmanager

import numpy as np

from ..errors import ModelError
from .extension import HandDeclaration, Spring, Transmission
from .hand import Actuator, Finger, HandModel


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


def build_pinocchio_model(urdf: str, source: str):
    """The ``pinocchio.Model`` of URDF text, with urdfdom's reason when Pinocchio rejects it."""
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


def check_fingers(model, fingers: Sequence[Finger], source: str) -> None:
    """Every finger's frames and joints exist in the model."""
    frame_names = {f.name for f in model.frames}
    for finger in fingers:
        for frame in (finger.tip_frame, finger.contact_frame):
            if frame not in frame_names:
                raise ModelError(source, f"finger {finger.name}: no frame named {frame!r}")
        for joint in finger.joint_names:
            if not model.existJointName(joint):
                raise ModelError(source, f"finger {finger.name}: no joint named {joint!r}")


def finger_joints(
    model, fingers: Sequence[Finger], source: str
) -> tuple[tuple[str, ...], np.ndarray]:
    """Finger-major joint names ``(m,)`` and their indices in Pinocchio's q ``(m,)``."""
    joint_names = tuple(j for f in fingers for j in f.joint_names)
    joint_ids = [model.getJointId(j) for j in joint_names]
    for jid, name in zip(joint_ids, joint_names, strict=True):
        if model.nqs[jid] != 1 or model.nvs[jid] != 1:
            raise ModelError(source, f"joint {name!r} is not a one-degree-of-freedom joint")
    return joint_names, np.array([model.idx_qs[j] for j in joint_ids])


def spring_arrays(
    springs: Sequence[Spring], joint_names: Sequence[str], source: str
) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness K ``(m,)`` and rest angles delta ``(m,)``; joints without a spring get 0."""
    index_of = {name: i for i, name in enumerate(joint_names)}
    stiffness = np.zeros(len(joint_names))
    rest = np.zeros(len(joint_names))
    for spring in springs:
        if spring.joint not in index_of:
            raise ModelError(source, f"spring on unknown finger joint {spring.joint!r}")
        stiffness[index_of[spring.joint]] = spring.stiffness
        rest[index_of[spring.joint]] = spring.rest_angle
    return stiffness, rest


def hand_actuators(
    transmissions: Sequence[Transmission], joint_names: Sequence[str], source: str
) -> tuple[Actuator, ...]:
    """One actuator a transmission, and a direct motor for every joint none drives."""
    index_of = {name: i for i, name in enumerate(joint_names)}
    actuators = []
    for transmission in transmissions:
        for name in transmission.joints:
            if name not in index_of:
                raise ModelError(
                    source, f"transmission {transmission.name}: unknown joint {name!r}"
                )
        indices = tuple(index_of[name] for name in transmission.joints)
        actuators.append(
            Actuator(
                transmission.actuator, indices, transmission.reductions, transmission.pull_only
            )
        )
    driven = [i for a in actuators for i in a.joint_indices]
    if len(driven) != len(set(driven)):
        raise ModelError(source, "a joint is driven by two transmissions")
    for i, name in enumerate(joint_names):  # undeclared joints are driven directly
        if i not in driven:
            actuators.append(Actuator(f"{name}_motor", (i,), (1.0,)))
    return tuple(actuators)


def contact_and_base_points(
    model, fingers: Sequence[Finger], object_joint: str, source: str
) -> tuple[np.ndarray, np.ndarray]:
    """Contacts ``(n, 3)`` in the object frame and first-joint origins ``(n, 3)``, palm frame."""
    import pinocchio as pin

    if not model.existJointName(object_joint):
        raise ModelError(source, f"object_joint {object_joint!r} is not a joint of the model")
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    oMobject = data.oMi[model.getJointId(object_joint)]
    contact_points = np.array(
        [oMobject.actInv(data.oMf[model.getFrameId(f.contact_frame)]).translation for f in fingers]
    )
    base_points = np.array(
        [data.oMi[model.getJointId(f.joint_names[0])].translation for f in fingers]
    )
    return contact_points, base_points


def joint_limits(
    model,
    q_indices: np.ndarray,
    rest: np.ndarray,
    joint_names: Sequence[str],
    source: str,
    stiffness: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper limits ``(m,)`` [rad], which must hold every spring's rest angle.

    With ``stiffness``, joints without a spring (K = 0) are not checked.
    """
    lower = np.array([model.lowerPositionLimit[i] for i in q_indices])
    upper = np.array([model.upperPositionLimit[i] for i in q_indices])
    sprung = np.ones(len(rest), dtype=bool) if stiffness is None else stiffness > 0
    for i in np.flatnonzero(sprung & ((rest < lower) | (rest > upper))):
        raise ModelError(
            source,
            f"spring rest angle {rest[i]:g} of {joint_names[i]} is outside its joint limits "
            f"[{lower[i]:g}, {upper[i]:g}]",
        )
    return lower, upper


def build_hand(
    urdf: str,
    source: str,
    model,
    declaration: HandDeclaration,
    parameters: Mapping[str, str] | None = None,
    unsprung_rest_free: bool = False,
) -> HandModel:
    """Check the declaration against the Pinocchio model and assemble the hand.

    ``unsprung_rest_free``: a joint without a spring (K = 0) may have its limits exclude 0
    (its rest angle is moved into them); otherwise every rest angle must lie within them.
    """
    fingers = declaration.fingers
    check_fingers(model, fingers, source)
    joint_names, q_indices = finger_joints(model, fingers, source)
    stiffness, rest = spring_arrays(declaration.springs, joint_names, source)
    sprung_only = stiffness if unsprung_rest_free else None
    actuators = hand_actuators(declaration.transmissions, joint_names, source)
    contacts, bases = contact_and_base_points(model, fingers, declaration.object_joint, source)
    lower, upper = joint_limits(model, q_indices, rest, joint_names, source, sprung_only)
    if sprung_only is not None:  # a joint without a spring rests anywhere: keep it in range
        rest = np.where(stiffness > 0, rest, np.clip(rest, lower, upper))
    return HandModel(
        name=declaration.name,
        source=source,
        urdf=urdf,
        model=model,
        fingers=fingers,
        joint_names=joint_names,
        q_indices=q_indices,
        lower=lower,
        upper=upper,
        stiffness=stiffness,
        rest_angles=rest,
        actuators=actuators,
        friction=declaration.friction,
        contact_points=contacts,
        base_points=bases,
        tip_frame_ids=np.array([model.getFrameId(f.tip_frame) for f in fingers]),
        object_joint=declaration.object_joint,
        parameters=dict(parameters or {}),
    )
