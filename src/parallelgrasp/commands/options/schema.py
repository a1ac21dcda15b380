"""The keys every command's JSON gives the concepts the commands share.

One schema: a command that solves statics puts, at the top level of its JSON object,
``actuation``, ``contact_model``, ``torsional_friction``, ``load`` (the six numbers FX FY FZ
MX MY MZ), ``load_point``, ``torque_limit``, ``solver`` and ``objective`` (which member of an
indeterminate grasp's family was reported: ``min-torque``, ``max-margin`` or ``min-force``),
always read from a result's own description
(:meth:`parallelgrasp.statics.StaticsResult.describe`), never re-derived.
"""

from __future__ import annotations

from collections.abc import Mapping

SHARED_KEYS = (
    "actuation",
    "contact_model",
    "torsional_friction",
    "load",
    "load_point",
    "torque_limit",
    "solver",
    "objective",
)


def shared_keys(description: Mapping[str, object]) -> dict[str, object]:
    """The shared keys of a result's description, in :data:`SHARED_KEYS` order.

    Args:
        description: a result's ``describe()`` (a :class:`~parallelgrasp.statics.StaticsResult`
            or a search's), holding at least every key of :data:`SHARED_KEYS`.

    Raises:
        KeyError: a shared key is missing (a programming error: a result that does not say
            how it was made).
    """
    missing = [key for key in SHARED_KEYS if key not in description]
    if missing:
        raise KeyError(f"a result's description lacks {', '.join(missing)}")
    out = {key: description[key] for key in SHARED_KEYS}
    out["load"] = [float(v) for v in out["load"]]  # type: ignore[union-attr]
    return out
