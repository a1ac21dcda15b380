"""Command line: ``parallelgrasp <command> ...``; thin wrappers that parse, call the API, print.

Every command module under :mod:`parallelgrasp.commands` registers its own sub-parser with the
shared options of :mod:`parallelgrasp.commands.options`; this module only assembles them and
turns the toolkit's errors into one line on stderr.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import warnings
from collections.abc import Sequence

import numpy as np

from .commands import COMMANDS
from .commands.options import check_outputs, finite_float, integer
from .errors import ParallelGraspError

DESCRIPTION = (
    "A hand holding an object in a fingertip grasp, studied as a parallel robot (Borras & "
    "Dollar 2013): screws, statics, workspaces and the design of underactuated hands."
)
EPILOG = "example: parallelgrasp workspace orientation (docs/commands.md; parallelgrasp COMMAND -h)"
# argparse takes only plain decimals (-1, -0.5) for negative numbers: a value such as -1e-3
# or -inf would be read as an unknown option. Every number float() reads is a value here.
NEGATIVE_NUMBER = re.compile(
    r"^-(?:\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|inf|infinity|nan)$", re.IGNORECASE
)


class UsageError(ParallelGraspError):
    """A command line that argparse rejects."""


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # one clear line instead of usage + message
        command = self.prog.partition(" ")[2]  # "parallelgrasp statics" -> "statics"
        raise UsageError(f"{command}: {message}" if command else message)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("parallelgrasp")
    except PackageNotFoundError:  # a source tree on PYTHONPATH, not installed
        return "unknown (not installed)"


def _non_empty(text: str) -> str:
    """An argparse ``type`` for text values: an empty one (``--save ""``) means nothing."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty value; give a name")
    return text


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every command."""
    parser = _Parser(prog="parallelgrasp", description=DESCRIPTION, epilog=EPILOG)
    parser.add_argument("--version", action="version", version=f"parallelgrasp {_version()}")
    sub = parser.add_subparsers(
        dest="command", metavar="COMMAND", required=True, parser_class=_Parser
    )
    for module in COMMANDS:
        module.register(sub)
    for command in sub.choices.values():
        for action in command._actions:
            if action.option_strings and action.type is None and action.nargs is None:
                if isinstance(action, (argparse._StoreAction, argparse._AppendAction)):
                    action.type = _non_empty  # no text option takes "" (it would be ignored)
            # numbers are decimal everywhere: int() and float() also take "1_0" for 10
            if action.type is int:
                action.type = integer(-math.inf, math.inf)  # their own checks say the range
            elif action.type is float:
                action.type = finite_float
    return parser


def _one_line(message: str) -> str:
    """A message over several lines (xacro, urdfdom) joined into one."""
    return "; ".join(part.strip() for part in str(message).splitlines() if part.strip())


def main(argv: Sequence[str] | None = None) -> int:
    """Run a command; bad input prints one line on stderr and returns 2."""
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            # Overflow and 0/0 are checked where they can arise (values are refused up front,
            # singular grasps named); numpy's own warnings would only repeat it over lines.
            warnings.simplefilter("ignore", RuntimeWarning)
            args = build_parser().parse_args(argv)
            check_outputs(args)  # before any work: no command writes over what it reads
            return int(args.run(args) or 0)
    except ParallelGraspError as e:
        print(f"parallelgrasp: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except MemoryError:
        print(
            "parallelgrasp: error: out of memory; ask for less work (a coarser --resolution, "
            "fewer --steps)",
            file=sys.stderr,
        )
        return 2
    except KeyboardInterrupt:
        print("parallelgrasp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
