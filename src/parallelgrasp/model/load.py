"""Loading a hand: a xacro file with parameters, a URDF file or URDF text -> :class:`HandModel`.

The URDF is the single source of truth. Fingertip frames, contact points and springs are read
from its ``<parallelgrasp>`` extension element, the coupling from URDF ``<transmission>``
elements (``<mechanicalReduction>`` per joint), the limits from ``<limit>``.
"""

from __future__ import annotations

import io
import os
from collections.abc import Mapping
from pathlib import Path

from ..errors import ModelError, UnreadableFile
from ..files import read_text
from .assemble import load_sidecar
from .build import build_hand, build_pinocchio_model
from .extension import parse_urdf, read_declaration
from .hand import HandModel
from .refused import REFUSED, refuse_hand
from .registry import BUNDLED, bundled_sidecar
from .sidecar import SUFFIXES
from .xacro_source import default_model_path, generate_urdf, parameter_text


def load_urdf(
    urdf: str, source: str = "<urdf text>", parameters: Mapping[str, str] | None = None
) -> HandModel:
    """Build a :class:`HandModel` from URDF text.

    Args:
        urdf: the URDF text, with a ``<parallelgrasp>`` element.
        source: where the text came from, for messages.
        parameters: the xacro args the text was generated with.

    Raises:
        ModelError: the URDF is malformed, Pinocchio rejects it, or the extension element is
            missing or inconsistent.
    """
    root, ext = parse_urdf(urdf, source)
    model = build_pinocchio_model(urdf, source)
    declaration = read_declaration(root, ext, source)
    return build_hand(urdf, source, model, declaration, parameters)


def load_hand(
    source: str | os.PathLike[str] | None = None, params: Mapping[str, object] | None = None
) -> HandModel:
    """Load a hand: xacro (with parameters), URDF, a sidecar file or a bundled hand's name.

    A sidecar is a ``*.yaml``, ``*.yml`` or ``*.toml`` file (``docs/sidecar.md``).

    Args:
        source: ``*.xacro`` path, ``*.urdf`` path, URDF text (starting with ``<``), a sidecar
            path, or a name of :data:`~parallelgrasp.model.registry.BUNDLED`; the paper's hand
            when omitted.
        params: xacro args, only for xacro sources.

    Raises:
        ModelError: missing or malformed file; UnknownParameter / InvalidParameter for params;
            MissingPackage when a bundled hand's package is not installed.
    """
    if source is None:
        source = default_model_path()
    text = str(source)
    if text.lstrip().startswith("<"):
        if params:
            raise ModelError("<urdf text>", "xacro parameters need a xacro source")
        return load_urdf(text)
    path = Path(text)
    sidecar = bundled_sidecar(text) if not path.is_file() else None
    if sidecar is not None or path.suffix in SUFFIXES:
        if params:
            raise ModelError(text, "xacro parameters go in the sidecar (urdf: args)")
        return load_sidecar(sidecar or path)
    if sidecar is None and path.is_dir():
        raise ModelError(text, "is a folder; expected a *.urdf.xacro or *.urdf file")
    if not path.is_file() and text in REFUSED:
        refuse_hand(text)
    if not path.is_file():
        names = ", ".join(BUNDLED)
        raise ModelError(text, f"file not found (and not a bundled hand: {names})")
    if path.name.endswith(".xacro"):
        values = {str(k): parameter_text(v) for k, v in (params or {}).items()}
        return load_urdf(generate_urdf(path, values), str(path), values)
    if params:
        raise ModelError(text, "xacro parameters need a xacro source, not plain URDF")
    return load_urdf(_read_text(path), str(path))


def _read_text(path: Path) -> str:
    """The UTF-8 text of a model file, or a :class:`ModelError` saying why not."""
    try:
        return read_text(path)
    except UnreadableFile as e:
        raise ModelError(str(path), e.detail) from e


def load_with_yourdfpy(urdf: str):
    """Load URDF text with yourdfpy (a second, independent parser)."""
    import yourdfpy

    return yourdfpy.URDF.load(io.BytesIO(urdf.encode()))
