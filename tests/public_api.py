"""The public face of the package: what the API reference documents and the tests enumerate."""

import importlib
import pkgutil

import parallelgrasp

# top-level modules that are plumbing, not part of the public face
PRIVATE_MODULES = {"cli", "files", "jsonio", "lifeline", "machine"}


def public_faces():
    """``{face: names}``: subpackages with ``__all__`` and the public top-level modules.

    The command line's own packages are left out (``docs/commands.md`` documents them); a
    top-level module without ``__all__`` offers the public names it defines.
    """
    faces = {"parallelgrasp": sorted(parallelgrasp.__all__)}
    for info in pkgutil.walk_packages(parallelgrasp.__path__, prefix="parallelgrasp."):
        short = info.name.split(".")
        if short[1] == "commands" or any(part.startswith("_") for part in short):
            continue
        module = importlib.import_module(info.name)
        if hasattr(module, "__all__"):
            faces[info.name] = sorted(module.__all__)
        elif not info.ispkg and len(short) == 2 and short[1] not in PRIVATE_MODULES:
            faces[info.name] = sorted(
                name
                for name, value in vars(module).items()
                if not name.startswith("_") and getattr(value, "__module__", None) == info.name
            )
    return faces
