"""Real hands asked for by name that cannot be modelled: their own URDF says why, in one line.

TIAGo's Hey5 (``tiago_description/robots/tiago.urdf``) drives its finger joints through
``tiago_transmissions/Hey5Reducer`` transmissions, each with a saturation and a dead band
between its motor and its joint: no reduction per joint (a tendon or a gear) holds that, so
the hand is refused, naming the first such transmission, rather than misread. The refusal is
read from the installed URDF every time (not written down here): a URDF whose transmissions
became linear would be reported as loadable instead.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from ..errors import ModelError
from .assemble import _subtree
from .build import check_transmission
from .extension import read_transmissions
from .packages import resolve_uri

# name: (URDF, the hand's root link)
REFUSED = {
    "hey5": (
        "package://example-robot-data/robots/tiago_description/robots/tiago.urdf",
        "hand_palm_link",
    ),
}


def refuse_hand(name: str) -> None:
    """Raise the one-line reason why the hand ``name`` of :data:`REFUSED` is not modelled.

    Raises:
        ModelError: naming the transmission and its type; MissingPackage without the URDF.
    """
    uri, root_link = REFUSED[name]
    path = resolve_uri(uri, Path.cwd(), (), name, "urdf")
    hand = _subtree(ET.parse(path).getroot(), root_link, name, "root")
    joints = {j.get("name") for j in hand.findall("joint")}
    for transmission in read_transmissions(hand, name):
        if set(transmission.joints) <= joints:
            check_transmission(transmission, f"{name} ({path.name})")
    raise ModelError(name, f"its transmissions are linear now: write a sidecar for {path}")
