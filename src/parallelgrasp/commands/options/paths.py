"""Files on the command line: no output may be one of the command's inputs or another output."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ...errors import InvalidInput
from ...model.sidecar import SUFFIXES, read_sidecar

# attribute of the parsed options -> the flag as the user typed it
OUTPUT_FLAGS = {
    "out": "--out",
    "output": "-o/--output",
    "save": "--save",
    "plot": "--plot",
    "figure": "--figure",
    "export": "--export",
    "screenshot": "--screenshot",
}
INPUT_FLAGS = {"model": "--model", "actuator_path": "--actuator-path", "resume": "--resume"}
# explore checkpoints over the file it resumed: the atomic write keeps it whole meanwhile
MAY_BE_THE_SAME = {("save", "resume")}


def same_file(first: str | os.PathLike[str], second: str | os.PathLike[str]) -> bool:
    """Whether two paths name one file: the same resolved path, or one file by two names."""
    try:
        if Path(first).resolve() == Path(second).resolve():
            return True
        return os.path.samefile(first, second)
    except OSError:  # one of them does not exist (yet): only the names could have agreed
        return False


def check_outputs(args: argparse.Namespace) -> None:
    """Refuse an output that is one of the inputs, or the same file as another output.

    Raises:
        InvalidInput: naming both flags and the file.
    """
    outputs = [(key, getattr(args, key)) for key in OUTPUT_FLAGS if _is_path(args, key)]
    inputs = [(key, INPUT_FLAGS[key], getattr(args, key)) for key in INPUT_FLAGS
              if _is_path(args, key)]  # fmt: skip
    inputs += _sidecar_parts(args)
    for i, (key, path) in enumerate(outputs):
        for other, name, source in inputs:
            if (key, other) not in MAY_BE_THE_SAME and same_file(path, source):
                raise InvalidInput(
                    OUTPUT_FLAGS[key],
                    f"{path} is the {name} input; writing it would destroy it, choose another name",
                )
        for other, second in outputs[i + 1 :]:
            if same_file(path, second):
                raise InvalidInput(
                    OUTPUT_FLAGS[other], f"{second} is also the {OUTPUT_FLAGS[key]} output"
                )


def _sidecar_parts(args: argparse.Namespace) -> list[tuple[str, str, str]]:
    """The URDF and xacro files a ``--model`` sidecar names: inputs too."""
    if not _is_path(args, "model") or Path(args.model).suffix not in SUFFIXES:
        return []
    if not any(_is_path(args, key) for key in OUTPUT_FLAGS) or not Path(args.model).is_file():
        return []
    parts = read_sidecar(args.model).parts  # a bad sidecar is refused here as it would be later
    return [("model", f"--model sidecar's urdf[{i}]", str(p.path)) for i, p in enumerate(parts)]


def _is_path(args: argparse.Namespace, key: str) -> bool:
    value = getattr(args, key, None)
    return isinstance(value, str) and bool(value.strip())
