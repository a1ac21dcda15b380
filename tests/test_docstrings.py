"""Every public function and class that takes or returns arrays gives their shapes and frames.

"Takes or returns arrays": a parameter, return value or field annotated with ``np.ndarray``,
or an array-like parameter (annotated ``object``) of a name the toolkit gives arrays.
Each such item's own entry in the Google docstring (``Args``, ``Returns``, ``Attributes``)
gives its shape, ``(N, 6, m)``; the docstring says in which frame (or space) they are or,
for arrays that are not geometric, what indexes them (per grasp, indices into a slice).
"""

import dataclasses
import functools
import importlib
import inspect
import re

import pytest

from .public_api import public_faces

ARRAY = re.compile(r"\bndarray\b|ArrayLike")
# a shape: (N, 3), (6,), (...), (..., q), (N, n(n-1)/2); or words that give one
SHAPE = re.compile(
    r"\(\s*(?:\.\.\.|\w+(?:\s*[-+*/]\s*\w+)*)\s*,[^()]*(?:\([^()]*\)[^()]*)*\)"
    r"|\(\s*(?:\.\.\.|[A-Za-z]|\d+)\s*\)|\bshape\b|\bscalar\b"
)
# parameters that take array-likes (``object``) under these names take arrays
ARRAY_NAMES = {
    "joint_angles", "positions", "position", "rotations", "rotation", "poses", "pose",
    "contact_points", "actuator_positions", "displacement", "efforts", "times", "signal",
    "fractions", "centres", "inputs", "neighbours", "start", "goal", "first", "second",
}  # fmt: skip
# a statement of frame or space (palm frame, palm axes, joint space [rad], the scaled
# coordinates, [model length], finger-major), or, for arrays that are not geometric, of what
# indexes them (per grasp, one a finger, indices into the slice, a boolean mask, grid order)
FRAME = re.compile(
    r"(?i:\bframes?\b|\bpalm\b|\baxes\b|\bspace\b|\bcoordinates\b|\[model length|finger-major"
    r"|\bper (?:joint|finger|contact|actuator|grasp|pose)"
    r"|\bone (?:a|an|per) (?:grasp|joint|finger|contact|actuator|pose)\b"
    r"|\bindices into\b|\bmasks?\b|\bbool(?:ean)?\b|\bof the grid\b|\bgrid order\b)"
    r"|\[(?:rad|m|N|Nm)\b"
)


def documented_objects():
    seen, found = set(), []
    for face, names in public_faces().items():
        module = __import__(face, fromlist=["_"])
        for name in names:
            obj = getattr(module, name)
            if (inspect.isclass(obj) or inspect.isfunction(obj)) and id(obj) not in seen:
                seen.add(id(obj))
                found.append((f"{face}.{name}", obj))
    return found


def array_items(obj):
    """``(kind, name)`` of the parameters, return value and fields annotated as arrays."""
    items = []
    if inspect.isclass(obj):
        if dataclasses.is_dataclass(obj):
            fields = dataclasses.fields(obj)
            items += [("field", f.name) for f in fields if ARRAY.search(str(f.type))]
        function = obj.__init__ if "__init__" in vars(obj) else None
    else:
        function = obj
    if function is not None and not dataclasses.is_dataclass(obj):
        signature = inspect.signature(function)
        items += [
            ("parameter", p.name)
            for p in signature.parameters.values()
            if ARRAY.search(str(p.annotation))
            or (str(p.annotation) in ("object", "'object'") and p.name in ARRAY_NAMES)
        ]
        if ARRAY.search(str(signature.return_annotation)):
            items.append(("return", "return"))
    return items


REFERRAL = re.compile(r"Args: as :func:`\.?([\w.]+)`")


def docstring(obj):
    """The docstring, with ``__init__``'s and that of an ``Args: as :func:`other``` referral."""
    text = inspect.getdoc(obj) or ""
    if inspect.isclass(obj) and "__init__" in vars(obj):
        text += "\n\n" + (inspect.getdoc(obj.__init__) or "")
    referral = REFERRAL.search(text)
    if referral is not None:
        module = importlib.import_module(obj.__module__)
        package = importlib.import_module(obj.__module__.rpartition(".")[0])
        *modules, name = referral[1].split(".")
        for base in (module, package):
            try:
                target = functools.reduce(getattr, [*modules, name], base)
            except AttributeError:
                continue
            text += "\n\n" + (inspect.getdoc(target) or "")
            break
    return text


def entry(text, name):
    """The docstring entry of ``name``: the first item of a section that names it.

    An item starts at a line indented by at most four spaces (Google style, dedented); entries
    that document several names at once (``position: (3,); rotation (3, 3): ...``) count for
    each; without such an item, the first paragraph that names it. The returned value's entry
    is its ``Returns`` section, else the summary paragraph.
    """
    blocks = re.split(r"\n(?=(?: {4})?\S)", text)
    if name == "return":
        after = [i for i, block in enumerate(blocks) if block.startswith(("Returns:", "Yields:"))]
        if after:
            return "\n".join(blocks[after[0] + 1 : after[0] + 4])
        return text.split("\n\n")[0]
    word = re.compile(rf"(?<![\w.]){re.escape(name)}(?!\w)")
    items = [block for block in blocks if block.startswith("    ") and word.search(block)]
    items.sort(key=lambda block: not word.search(block.split(":")[0]))  # its own item first
    if items:
        return items[0]
    # no section documents it: a paragraph that names it, "of ``scores (N,)``"
    return next((para for para in text.split("\n\n") if word.search(para)), "")


CASES = [(path, obj) for path, obj in documented_objects() if array_items(obj)]


def test_the_frame_check_can_fail():
    """A docstring that names no frame fails; naming one, or what indexes the array, passes."""
    for text in (
        "Returns: ``(N, 3)`` values.",
        "``(N,)`` the joint torques of each grasp, for the object and its contacts.",
        "``(n, s)`` each finger's slice.",
        "``(N,)`` the samples x[n] of the signal.",
    ):
        assert not FRAME.search(text), text
    for text in (
        "Returns: ``(N, 3)`` values, palm frame.",
        "``(m,)`` joint angles [rad].",
        "``(N,)`` one value per grasp.",
        "``(a,)`` the limits, one an actuator.",
        "``(S,)`` indices into the slice.",
        "``(N, 6)`` in the scaled coordinates ``(dp / L, dphi)``.",
    ):
        assert FRAME.search(text), text


def test_the_enumeration_finds_the_array_api():
    paths = {path for path, _ in CASES}
    assert {"parallelgrasp.screws.finger_jacobians", "parallelgrasp.IKSolution"} <= paths
    assert len(CASES) > 50


@pytest.mark.parametrize("path, obj", CASES, ids=[path for path, _ in CASES])
def test_array_docstrings_give_shapes_and_frames(path, obj):
    text = docstring(obj)
    lacking = [
        f"{kind} {name}" for kind, name in array_items(obj) if not SHAPE.search(entry(text, name))
    ]
    assert not lacking, f"{path}: no shape in the docstring entry of {lacking}"
    assert FRAME.search(text), f"{path}: the docstring names no frame or space"
