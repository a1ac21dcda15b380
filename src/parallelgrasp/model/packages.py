"""Where third-party model files live: ``package://`` URIs and the installed example-robot-data.

Nothing is downloaded: the URDF and meshes of a bundled real hand are read from the share
folder of the installed ``example-robot-data`` package (a pure-data wheel whose files sit under
``cmeel.prefix/share/example-robot-data`` in the environment).
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Sequence
from pathlib import Path

from ..errors import ModelError

ROBOT_DATA = "example-robot-data"
INSTALL_HINT = "pip install example-robot-data (the bundled real hands read its URDF and meshes)"


class MissingPackage(ModelError):
    """A model needs a package that is not installed; the message says how to install it."""

    def __init__(self, package: str, hint: str) -> None:
        self.package = package
        self.hint = hint
        super().__init__(package, f"not installed; {hint}")


@functools.lru_cache(maxsize=1)
def robot_data_share() -> Path | None:
    """The installed ``share/example-robot-data`` folder, or None when the package is missing."""
    from importlib import metadata

    try:
        distribution = metadata.distribution(ROBOT_DATA)
    except metadata.PackageNotFoundError:
        distribution = None
    candidates = []
    if distribution is not None:
        candidates.append(Path(distribution.locate_file("cmeel.prefix/share/example-robot-data")))
    candidates.append(Path(sys.prefix) / "share" / "example-robot-data")  # conda, system
    for folder in candidates:
        if (folder / "robots").is_dir():
            return folder
    return None


def require_robot_data() -> Path:
    """The share folder of example-robot-data.

    Raises:
        MissingPackage: the package is not installed (one line with the install command).
    """
    share = robot_data_share()
    if share is None:
        raise MissingPackage(ROBOT_DATA, INSTALL_HINT)
    return share


def package_roots(extra: Sequence[str | Path] = ()) -> dict[str, Path]:
    """Package name -> folder for ``package://`` URIs.

    Example-robot-data when installed, and every folder of ``extra`` (a folder named after
    its package, as ROS lays them out).
    """
    roots = {Path(folder).name: Path(folder) for folder in extra}
    share = robot_data_share()
    if share is not None:
        roots.setdefault(ROBOT_DATA, share)
    return roots


def resolve_uri(uri: str, base: Path, extra: Sequence[str | Path], source: str, key: str) -> Path:
    """A file named in a sidecar: ``package://pkg/path``, absolute, or relative to ``base``.

    Raises:
        MissingPackage: ``package://example-robot-data/...`` without the package installed.
        ModelError: an unknown package or a missing file (naming ``key``).
    """
    if uri.startswith("package://"):
        package, _, rest = uri[len("package://") :].partition("/")
        roots = package_roots(extra)
        if package not in roots:
            if package == ROBOT_DATA:
                raise MissingPackage(ROBOT_DATA, INSTALL_HINT)
            raise ModelError(
                source, f"key {key}: unknown package {package!r} (list its folder in package_dirs)"
            )
        path = roots[package] / rest
    else:
        path = Path(uri)
        if not path.is_absolute():
            path = base / path
    if not path.is_file():
        raise ModelError(source, f"key {key}: file not found: {path}")
    return path


def mesh_package_dirs(extra: Sequence[str | Path] = ()) -> tuple[str, ...]:
    """Folders that hold packages, for Pinocchio's geometry builders (``package://pkg/...``)."""
    return tuple(sorted({str(folder.parent) for folder in package_roots(extra).values()}))
