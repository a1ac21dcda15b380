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
from .couplings import Coupling, check_couplings, independent_coordinates
from .extension import HandDeclaration, Spring, Transmission
from .hand import Actuator, Finger, HandModel

# Transmission types whose mechanics are a linear map: a reduction per joint. A one-joint
# SimpleTransmission is a gear; several sharing one actuator couple their joints' positions;
# a transmission over several joints (the project's cables) is a tendon, tau = T e.
LINEAR_TRANSMISSIONS = ("SimpleTransmission", "DifferentialTransmission", "")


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


def check_transmission(transmission: Transmission, source: str) -> None:
    """Refuse, naming it, a transmission whose mechanics no reduction per joint holds."""
    kind = transmission.kind.rsplit("/", 1)[-1]
    if kind not in LINEAR_TRANSMISSIONS:
        extra = f" ({', '.join(transmission.unmodelled)})" if transmission.unmodelled else ""
        raise ModelError(
            source, f"transmission {transmission.name}: type {transmission.kind}{extra} cannot "
            "be modelled (a reduction per joint is; give the sidecar key transmission instead)"
        )  # fmt: skip
    if transmission.unmodelled:
        raise ModelError(
            source, f"transmission {transmission.name}: <{transmission.unmodelled[0]}> cannot "
            "be modelled (a saturation or dead band is no reduction)"
        )  # fmt: skip


def shared_actuator(
    transmissions: Sequence[Transmission], source: str
) -> tuple[Transmission, tuple[Coupling, ...]]:
    """One-joint transmissions sharing an actuator: a gear on the first joint, the rest coupled.

    ROS's SimpleTransmission reads ``actuator position = reduction x joint position``, so with
    reductions ``r_i`` on one actuator ``theta_j = (r_1 / r_j) theta_1``; the actuator's effort
    acts on that one coordinate (``r_1`` on joint 1; the coupling carries the rest).
    """
    names = ", ".join(str(t.name) for t in transmissions)
    if any(len(t.joints) != 1 for t in transmissions):
        raise ModelError(
            source, f"actuator {transmissions[0].actuator!r} is shared by transmissions {names}: "
            "only one-joint SimpleTransmissions can share an actuator"
        )  # fmt: skip
    lead = transmissions[0]
    couplings = tuple(
        Coupling(t.joints[0], lead.joints[0], lead.reductions[0] / t.reductions[0], 0.0,
                 f"transmission {t.name} (actuator {t.actuator!r})")
        for t in transmissions[1:]
    )  # fmt: skip
    return lead, couplings


def hand_actuators(
    transmissions: Sequence[Transmission],
    joint_names: Sequence[str],
    source: str,
    followers: Sequence[str] = (),
) -> tuple[tuple[Actuator, ...], tuple[Coupling, ...]]:
    """One actuator a transmission, and a direct motor for every free joint none drives.

    Transmissions that share an actuator couple their joints (:func:`shared_actuator`); a
    joint that follows another (``followers``, or coupled so) gets no motor of its own.

    Returns:
        The actuators and the couplings the shared actuators make.
    """
    index_of = {name: i for i, name in enumerate(joint_names)}
    groups: dict[str, list[Transmission]] = {}
    for transmission in transmissions:
        check_transmission(transmission, source)
        for name in transmission.joints:
            if name not in index_of:
                raise ModelError(
                    source, f"transmission {transmission.name}: unknown joint {name!r}"
                )
        groups.setdefault(transmission.actuator, []).append(transmission)
    actuators, couplings = [], []
    for group in groups.values():
        transmission = group[0]
        if len(group) > 1:
            transmission, shared = shared_actuator(group, source)
            couplings.extend(shared)
        indices = tuple(index_of[name] for name in transmission.joints)
        actuators.append(
            Actuator(
                transmission.actuator, indices, transmission.reductions, transmission.pull_only
            )
        )
    driven = [i for a in actuators for i in a.joint_indices]
    if len(driven) != len(set(driven)):
        raise ModelError(source, "a joint is driven by two transmissions")
    coupled = set(followers) | {c.follower for c in couplings}
    for i, name in enumerate(joint_names):  # undeclared free joints are driven directly
        if i not in driven and name not in coupled:
            actuators.append(Actuator(f"{name}_motor", (i,), (1.0,)))
    return tuple(actuators), tuple(couplings)


def check_mimic_joints(
    model, couplings: Sequence[Coupling], joint_names: Sequence[str], source: str
) -> None:
    """Every finger joint's coupling follows a joint of the model.

    A mimic between joints outside the fingers moves no contact (they are held at rest):
    a broken one elsewhere in a whole robot's URDF does not stop its hand.
    """
    fingers = set(joint_names)
    for coupling in couplings:
        if coupling.follower in fingers and not model.existJointName(coupling.leader):
            raise ModelError(
                source, f"{coupling.origin}: follows joint {coupling.leader!r}, which does "
                "not exist"
            )  # fmt: skip


def hand_couplings(
    model, declared: Sequence[Coupling], shared: Sequence[Coupling],
    joint_names: Sequence[str], lower: np.ndarray, upper: np.ndarray, source: str,
) -> tuple[Coupling, ...]:  # fmt: skip
    """The checked couplings; every coordinate keeps a position within every joint's limits."""
    check_mimic_joints(model, declared, joint_names, source)
    couplings = check_couplings(tuple(declared) + tuple(shared), joint_names, source)
    if couplings:
        coordinates = independent_coordinates(joint_names, couplings)
        low, high = coordinates.box(lower, upper)
        for name, a, b in zip(coordinates.names, low, high, strict=True):
            if a > b:
                raise ModelError(
                    source, f"the couplings of joint {name!r} leave it no position within "
                    "every coupled joint's limits (check the multipliers' sign and scale)"
                )  # fmt: skip
    return couplings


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
    followers = [c.follower for c in declaration.couplings]
    actuators, shared = hand_actuators(declaration.transmissions, joint_names, source, followers)
    contacts, bases = contact_and_base_points(model, fingers, declaration.object_joint, source)
    lower, upper = joint_limits(model, q_indices, rest, joint_names, source, sprung_only)
    couplings = hand_couplings(
        model, declaration.couplings, shared, joint_names, lower, upper, source
    )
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
        couplings=couplings,
    )
