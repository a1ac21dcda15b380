"""Real hands bundled by name: sidecars in ``models/hands/`` over example-robot-data's URDFs."""

from __future__ import annotations

from pathlib import Path

from .xacro_source import models_dir

BUNDLED = ("trifinger", "allegro", "g1", "romeo_left")


def bundled_sidecar(name: str) -> Path | None:
    """The sidecar of a bundled hand, None when ``name`` is not one."""
    if name not in BUNDLED:
        return None
    return models_dir() / "hands" / f"{name}.yaml"
