"""MkDocs hooks of the documentation site (mkdocs.yml's ``hooks:``).

- The API reference: one page per public face (``parallelgrasp`` and every subpackage with an
  ``__all__``, the command line's own packages aside), generated at build time so that a new
  subpackage gets its page without anyone listing it.
- The home page, ``README.md`` with its links made relative to ``docs/``.
- The tutorial page, read from ``examples/tutorial.ipynb`` (its text and code cells; run the
  notebook for the outputs).
- Formulas: ``$...$`` and ``$$...$$`` (found by ``pymdownx.arithmatex``) become MathML at build
  time, so the pages render them with no script and no network.
"""

from __future__ import annotations

import html
import importlib
import importlib.util
import json
import pkgutil
import re
import sys
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "src"))  # document this tree's package, installed or not
NOTEBOOK = ROOT / "examples" / "tutorial.ipynb"
README = ROOT / "README.md"
PACKAGE = "parallelgrasp"
PRIVATE_TREES = ("parallelgrasp.commands",)  # the CLI's parsers: documented on commands.md
# top-level modules of the public face that have no ``__all__``: their own public names count
PUBLIC_MODULES = ("parallelgrasp.errors", "parallelgrasp.indices", "parallelgrasp.quality",
                  "parallelgrasp.screws")
INLINE_MATH = re.compile(r'<span class="arithmatex">\\\((.*?)\\\)</span>', re.S)
BLOCK_MATH = re.compile(r'<div class="arithmatex">\\\[(.*?)\\\]</div>', re.S)


def public_faces() -> list[str]:
    """``parallelgrasp`` and its subpackages that declare ``__all__``, sorted."""
    root = importlib.import_module(PACKAGE)
    names = [PACKAGE]
    for info in pkgutil.walk_packages(root.__path__, prefix=f"{PACKAGE}."):
        if not info.ispkg or info.name.startswith(PRIVATE_TREES):
            continue
        if hasattr(importlib.import_module(info.name), "__all__"):
            names.append(info.name)
    return sorted(names + list(PUBLIC_MODULES))


def face_names(face: str) -> list[str]:
    """The public names of a face: its ``__all__``, else what the module itself defines."""
    module = importlib.import_module(face)
    if hasattr(module, "__all__"):
        return sorted(module.__all__)
    return sorted(
        name
        for name, value in vars(module).items()
        if not name.startswith("_") and getattr(value, "__module__", None) == face
    )


def api_page_uri(face: str) -> str:
    """The page of a public face, ``api/parallelgrasp.statics.md``."""
    return f"api/{face}.md"


def _api_page(face: str) -> str:
    module = importlib.import_module(face)
    names = face_names(face)
    lines = [f"# `{face}`", ""]
    if face == PACKAGE:
        lines += [
            "The names a script imports from the top level. Each is documented once, on the",
            "page of the subpackage that defines it; the list links there.",
            "",
            "| name | defined in |",
            "|---|---|",
        ]
        for name in names:
            home = _defining_face(getattr(module, name), name)
            lines.append(f"| [`{name}`][{home}.{name}] | [`{home}`]({home}.md) |")
        return "\n".join(lines) + "\n"
    shadowing = [n for n in names if _shadows_submodule(face, n)]
    lines += [
        f"::: {face}",
        "    options:",
        "      show_root_heading: false",
        "      show_submodules: false",
        f"      members: {json.dumps([n for n in names if n not in shadowing])}",
        "",
    ]
    for name in shadowing:  # e.g. the function forward of the module forward: its own path
        obj = getattr(module, name)
        lines += [f"[](){{#{face}.{name}}}", "", f"::: {obj.__module__}.{obj.__qualname__}", ""]
    return "\n".join(lines)


def _shadows_submodule(face: str, name: str) -> bool:
    """A name of the face that is also the name of one of its submodules."""
    module = importlib.import_module(face)
    return hasattr(module, "__path__") and importlib.util.find_spec(f"{face}.{name}") is not None


def _defining_face(obj: object, name: str) -> str:
    """The deepest public face that exports ``name`` and holds the object's module."""
    module = getattr(obj, "__module__", None) or ""
    faces = [f for f in public_faces() if f != PACKAGE and name in face_names(f)]
    holding = [f for f in faces if module.startswith(f + ".") or module == f]
    candidates = holding or faces
    if not candidates:
        raise ValueError(f"{PACKAGE}.{name} is exported by no subpackage's __all__")
    return max(candidates, key=len)


def _tutorial_page() -> str:
    notebook = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    parts = []
    for cell in notebook["cells"]:
        source = "".join(cell["source"])
        if cell["cell_type"] == "markdown":
            parts.append(source)
        elif cell["cell_type"] == "code":
            parts.append(f"```python\n{source}\n```")
    note = (
        "!!! note\n    This page is the text and code of `examples/tutorial.ipynb`. Run the"
        " notebook (`jupyter lab examples/tutorial.ipynb`) for its outputs: the printed screws"
        " and statics, the workspace figure and the grasp viewer in the page."
    )
    return "\n\n".join(parts[:1] + [note] + parts[1:]) + "\n"


def _home_page() -> str:
    text = README.read_text(encoding="utf-8")
    text = text.replace("](examples/tutorial.ipynb)", "](tutorial.md)")
    return text.replace("](docs/", "](")


def on_config(config):
    """Append the API reference's pages to the navigation."""
    faces = public_faces()
    config["nav"].append({"API reference": [{face: api_page_uri(face)} for face in faces]})
    return config


def on_files(files, config):
    """Add the generated pages: the API reference, the tutorial and the home page."""
    for face in public_faces():
        files.append(File.generated(config, api_page_uri(face), content=_api_page(face)))
    files.append(File.generated(config, "tutorial.md", content=_tutorial_page()))
    files.append(File.generated(config, "index.md", content=_home_page()))
    return files


def _mathml(latex: str, display: str) -> str:
    from latex2mathml.converter import convert

    return convert(html.unescape(latex).strip(), display=display)


def on_page_content(text, page, config, files):
    """Formulas into MathML."""
    text = BLOCK_MATH.sub(lambda m: f'<div class="math">{_mathml(m[1], "block")}</div>', text)
    return INLINE_MATH.sub(lambda m: _mathml(m[1], "inline"), text)
