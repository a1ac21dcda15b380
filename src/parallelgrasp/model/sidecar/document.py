"""A sidecar file parsed into plain data, with the bounds a hand description never needs to pass.

A sidecar is a few kilobytes of keys. What a parser would otherwise let through is refused
here with the file's name and the reason: bytes that are not UTF-8, a file past
:data:`MAX_BYTES`, nesting deeper than :data:`MAX_DEPTH` (the parsers recurse: 100,000 levels
end in a ``RecursionError``), a document that holds more than :data:`MAX_VALUES` values once
its YAML aliases are expanded (an alias "bomb" of a few lines expands to billions, and every
later walk of it takes minutes), and a YAML key given twice in one table (YAML lets the last
one win silently; TOML refuses it itself).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ...errors import ModelError, UnreadableFile
from ...files import read_text

MAX_BYTES = 1_000_000  # a hand's sidecar is a few kB; bundled ones are under 3 kB
MAX_DEPTH = 32  # tables and lists inside one another; a sidecar uses 4
MAX_VALUES = 100_000  # scalars, lists and tables, aliases expanded; a sidecar has about 200


class _TooDeep(Exception):
    """Raised by the YAML composer past :data:`MAX_DEPTH`, with the line it reached."""

    def __init__(self, line: int) -> None:
        super().__init__(line)
        self.line = line


def parse_document(path: Path) -> Mapping[str, object]:
    """The sidecar's top-level table, from YAML (``.yaml``/``.yml``) or TOML (``.toml``).

    Raises:
        ModelError: a missing or unreadable file, not UTF-8, too large, text that does not
            parse (with the parser's reason), nesting past :data:`MAX_DEPTH`, more than
            :data:`MAX_VALUES` values, a YAML key given twice, or no table at the top.
    """
    source = str(path)
    try:
        text = read_text(path, MAX_BYTES)
    except UnreadableFile as e:
        raise ModelError(source, e.detail) from e
    document = _parse_toml(text, source) if path.suffix == ".toml" else _parse_yaml(text, source)
    if not isinstance(document, Mapping):
        raise ModelError(source, "expected a table of keys at the top level")
    _check_size(document, source)
    return document


def _too_deep(source: str, where: str = "") -> ModelError:
    return ModelError(source, f"nested more than {MAX_DEPTH} levels deep{where}; a sidecar "
                      "needs 4 (a table of fingers, each a table of lists)")  # fmt: skip


def _parse_toml(text: str, source: str) -> object:
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ModelError(source, f"malformed TOML: {e}") from e
    except RecursionError as e:  # tomllib recurses into arrays and inline tables
        raise _too_deep(source) from e


def _parse_yaml(text: str, source: str) -> object:
    import yaml

    try:
        return yaml.load(text, Loader=_loader_class())  # noqa: S506 (a SafeLoader subclass)
    except _TooDeep as e:
        raise _too_deep(source, f" (line {e.line})") from e
    except _DuplicateKey as e:
        raise ModelError(source, str(e)) from e
    except yaml.YAMLError as e:
        reason = " ".join(str(e).split())
        raise ModelError(source, f"malformed YAML: {reason}") from e


class _DuplicateKey(Exception):
    """A YAML key given twice in one table."""


_LOADER = None


def _loader_class():
    """A :class:`yaml.SafeLoader` that bounds the depth and refuses repeated keys (built once)."""
    global _LOADER
    if _LOADER is not None:
        return _LOADER
    import yaml

    class Loader(yaml.SafeLoader):
        depth = 0

        def compose_node(self, parent, index):
            self.depth += 1
            try:
                if self.depth > MAX_DEPTH:
                    raise _TooDeep(self.peek_event().start_mark.line + 1)
                return super().compose_node(parent, index)
            finally:
                self.depth -= 1

        def construct_mapping(self, node, deep=False):
            seen: dict[object, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue  # "<<: *defaults" merges a table; its keys may be overridden
                key = self.construct_object(key_node, deep=True)
                line = key_node.start_mark.line + 1
                if isinstance(key, (str, int, float, bool)) and key in seen:
                    raise _DuplicateKey(
                        f"key {key} given twice (lines {seen[key]} and {line}); give it once"
                    )
                if isinstance(key, (str, int, float, bool)):
                    seen[key] = line
            return super().construct_mapping(node, deep)

    _LOADER = Loader
    return Loader


def _check_size(document: Mapping[str, object], source: str) -> None:
    """Count the values and the depth (a shared table or list once per use), without recursion.

    Raises:
        ModelError: more than :data:`MAX_VALUES` values, deeper than :data:`MAX_DEPTH`, or a
            YAML alias inside itself.
    """
    sizes: dict[int, tuple[int, int]] = {}  # id of a list or table -> (values, depth)
    started: set[int] = set()
    stack: list[tuple[object, bool]] = [(document, False)]
    while stack:
        value, children_done = stack.pop()
        children = [
            c for c in (value.values() if isinstance(value, Mapping) else value)
            if isinstance(c, (Mapping, list))
        ]  # fmt: skip
        if not children_done:
            if id(value) in started:
                continue
            started.add(id(value))
            stack.append((value, True))
            stack.extend((c, False) for c in children if id(c) not in started)
            continue
        if any(id(c) not in sizes for c in children):
            raise ModelError(source, "a YAML alias refers to a table or list holding it")
        count = len(value) + 1 + sum(sizes[id(c)][0] - 1 for c in children)
        depth = 1 + max((sizes[id(c)][1] for c in children), default=0)
        if count > MAX_VALUES:
            raise ModelError(source, f"holds more than {MAX_VALUES:,} values (YAML aliases "
                             "expanded); a sidecar has a few hundred")  # fmt: skip
        if depth > MAX_DEPTH:
            raise _too_deep(source)
        sizes[id(value)] = (count, depth)
