"""Every command's --help ends with an example that parses and the page that documents it."""

import argparse
import re
import shlex
from pathlib import Path

import pytest

from parallelgrasp.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
EPILOG = re.compile(r"example: (parallelgrasp .+?) \((docs/[\w-]+\.md)\b[^)]*\)$")


def subparsers():
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sorted(action.choices.items())


@pytest.mark.parametrize("name, parser", subparsers(), ids=[n for n, _ in subparsers()])
def test_the_help_ends_with_an_example_and_its_page(name, parser, monkeypatch):
    monkeypatch.setenv("COLUMNS", "1000")  # argparse wraps the epilog, at hyphens too
    text = " ".join(parser.format_help().split())
    found = EPILOG.search(text)
    assert found is not None, f"{name} --help does not end with 'example: ... (docs/PAGE.md)'"
    example, page = found.groups()
    assert (ROOT / page).is_file()
    words = shlex.split(example)
    assert words[:2] == ["parallelgrasp", name]
    arguments = build_parser().parse_args(words[1:])  # the example is a valid command line
    assert arguments.command == name


def test_the_top_level_help_ends_with_an_example_too():
    text = " ".join(build_parser().format_help().split())
    assert re.search(r"example: parallelgrasp workspace orientation \(docs/commands\.md", text)
