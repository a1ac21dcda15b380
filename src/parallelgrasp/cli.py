"""Command line: ``parallelgrasp <command> ...``; thin wrappers that parse, call the API, print.

Every command module under :mod:`parallelgrasp.commands` registers its own sub-parser with the
shared options of :mod:`parallelgrasp.commands.options`; this module only assembles them and
turns the toolkit's errors into one line on stderr.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from .commands import COMMANDS
from .errors import ParallelGraspError


class UsageError(ParallelGraspError):
    """A command line that argparse rejects."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one clear line instead of usage + message
        raise UsageError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every command."""
    parser = _Parser(prog="parallelgrasp", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module in COMMANDS:
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run a command; bad input prints one line on stderr and returns 2."""
    try:
        args = build_parser().parse_args(argv)
        return int(args.run(args) or 0)
    except ParallelGraspError as e:
        print(f"parallelgrasp: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("parallelgrasp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
