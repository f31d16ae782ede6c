"""Reading what users hand the suite: bounded text files and YAML, checked before parsing.

Every file a user names (control software, missions, parameter files, cluster
configurations, a run folder's records) is read through here, so that the bounds are the same
everywhere and a bad file is one `InputError` naming the file and the bound it broke, never a
traceback, a hang or a machine's worth of memory: a file too large or not a regular file
(`/dev/zero`), text that is not UTF-8, YAML nested too deep or whose aliases expand too far
(a "billion laughs" document). Messages quote at most a short excerpt of the input.
"""

from __future__ import annotations

from collections.abc import Hashable
import json
from pathlib import Path
import stat

import yaml

MAX_FILE_BYTES = 1 << 20
"""Largest user file read (1 MiB): the largest software, mission or parameter file is a few kB."""

MAX_NESTING_DEPTH = 64
"""Deepest nesting of YAML collections accepted (a tree's depth is a few levels per node)."""

MAX_YAML_NODES = 100_000
"""Most YAML nodes a document may hold once every alias is expanded."""

MAX_NUMBER_LENGTH = 40
"""Longest numeral read from text: a float64 needs at most 24 characters."""

_EXCERPT_LENGTH = 40

_BYTE_ORDER_MARKS = (
    (b'\xff\xfe\x00\x00', 'UTF-32'), (b'\x00\x00\xfe\xff', 'UTF-32'),
    (b'\xff\xfe', 'UTF-16'), (b'\xfe\xff', 'UTF-16'),
)


class InputError(ValueError):
    """A user's file or text that cannot be read: names it, where in it, and what is wrong.

    Attributes:
        source: the file (or other origin) of the input.
        line: the line at fault (1 for the first), or None for the input as a whole.
        problem: what is wrong, without the source and line.
    """

    def __init__(self, source: str, problem: str, line: int | None = None,
                 column: int | None = None) -> None:
        self.source, self.line, self.problem = source, line, problem
        where = '' if line is None else f'line {line}: ' if column is None else \
            f'line {line}, column {column}: '
        super().__init__(f'{source}: {where}{problem}')


class _StrictLoader(yaml.SafeLoader):
    """A safe loader that refuses a key given twice in one mapping, or one it cannot hash."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        """Build the mapping, refusing duplicate keys (PyYAML keeps the last silently)."""
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if not isinstance(key, Hashable):
                raise yaml.constructor.ConstructorError(
                    None, None, 'found unhashable key', key_node.start_mark)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f'duplicate key {excerpt(key)}', key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def excerpt(value: object, limit: int = _EXCERPT_LENGTH) -> str:
    """Return `repr(value)`, cut to about `limit` characters, for error messages."""
    text = repr(value)
    return text if len(text) <= limit else f'{text[:limit]}... ({len(text)} characters)'


def read_text_file(path: str | Path, max_bytes: int = MAX_FILE_BYTES) -> str:
    """Return the text of a user's file: a regular file of at most `max_bytes`, in UTF-8.

    Args:
        path: the file.
        max_bytes: the largest size accepted.

    Raises:
        InputError: naming the file: missing, not a regular file, larger than `max_bytes`
            (the bound named), UTF-16 or UTF-32, not UTF-8, or holding NUL bytes.
    """
    file = Path(path)
    try:
        info = file.stat()
        if not stat.S_ISREG(info.st_mode):
            raise InputError(str(file), 'not a regular file')
        if info.st_size > max_bytes:
            raise InputError(str(file), f'{info.st_size} bytes, more than the {max_bytes} '
                             'bytes a file may hold')
        with file.open('rb') as stream:
            data = stream.read(max_bytes + 1)
    except OSError as error:
        raise InputError(str(file), f'cannot read the file ({error.strerror})') from None
    if len(data) > max_bytes:
        raise InputError(str(file), f'more than the {max_bytes} bytes a file may hold')
    return decode_text(data, str(file))


def decode_text(data: bytes, source: str) -> str:
    """Return `data` decoded as UTF-8 (a UTF-8 byte-order mark is dropped).

    Raises:
        InputError: naming `source` and the encoding found, or the offset of the first byte
            that is not UTF-8, or a NUL byte (binary data).
    """
    for mark, encoding in _BYTE_ORDER_MARKS:
        if data.startswith(mark):
            raise InputError(source, f'the text is {encoding}; save it as UTF-8')
    try:
        text = data.decode('utf-8-sig')
    except UnicodeDecodeError as error:
        raise InputError(source, f'not UTF-8 text (byte {error.start} is '
                         f'0x{data[error.start]:02x}); save it as UTF-8') from None
    if '\x00' in text:
        raise InputError(source, 'holds NUL bytes; expected text')
    return text


def load_yaml(text: str, source: str, max_depth: int = MAX_NESTING_DEPTH,
              max_nodes: int = MAX_YAML_NODES) -> object:
    """Return the YAML document in `text`, as `yaml.safe_load` does, after checking its extent.

    A key given twice in one mapping is an error (PyYAML would keep the last one silently).

    The document's events are scanned first (without building anything): nesting deeper
    than `max_depth`, or more than `max_nodes` nodes once aliases are expanded, is refused
    before the document is built, so neither a deep nor an alias-bomb document can exhaust
    the stack or the memory of what reads it.

    Args:
        text: the document.
        source: the file or field it came from, for messages.
        max_depth: the deepest nesting of collections accepted.
        max_nodes: the most nodes accepted, aliases expanded.

    Raises:
        InputError: naming `source`, the line and the problem or the bound.
    """
    try:
        _check_extent(text, source, max_depth, max_nodes)
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as error:
        mark = getattr(error, 'problem_mark', None)
        problem = getattr(error, 'problem', None) or 'not valid YAML'
        if mark is None:
            raise InputError(source, problem) from None
        raise InputError(source, problem, mark.line + 1, mark.column + 1) from None


def load_json(text: str, source: str, max_depth: int = MAX_NESTING_DEPTH) -> object:
    """Return the JSON document in `text` (a run folder's or study's record, edited or not).

    Nesting is bounded before the document is parsed, so `[[[[...` cannot exhaust the stack.

    Raises:
        InputError: naming `source`, the line and column of a syntax error, or the bound.
    """
    depth, deepest, in_string, escaped = 0, 0, False, False
    for char in text:
        if in_string:
            escaped, in_string = (False, True) if escaped else (char == '\\', char != '"')
        elif char == '"':
            in_string = True
        elif char in '[{':
            depth += 1
            deepest = max(deepest, depth)
        elif char in ']}':
            depth -= 1
    if deepest > max_depth:
        raise InputError(source, f'nested deeper than {max_depth} levels')
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        raise InputError(source, f'not valid JSON ({error.msg})', error.lineno,
                         error.colno) from None
    except (ValueError, RecursionError) as error:  # an integer of more than 4300 digits
        raise InputError(source, f'not valid JSON ({excerpt(str(error))})') from None


def _check_extent(text: str, source: str, max_depth: int, max_nodes: int) -> None:
    anchored: dict[str, int] = {}
    open_collections: list[tuple[str | None, int]] = []
    nodes = 0
    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(event, yaml.AliasEvent):
            nodes += anchored.get(event.anchor, 1)
        elif isinstance(event, yaml.ScalarEvent):
            nodes += 1
            if event.anchor:
                anchored[event.anchor] = 1
        elif isinstance(event, yaml.CollectionStartEvent):
            open_collections.append((event.anchor, nodes))
            nodes += 1
            if len(open_collections) > max_depth:
                raise InputError(source, f'nested deeper than {max_depth} levels',
                                 event.start_mark.line + 1)
        elif isinstance(event, yaml.CollectionEndEvent):
            anchor, start = open_collections.pop()
            if anchor:
                anchored[anchor] = nodes - start
        if nodes > max_nodes:
            raise InputError(source, f'more than {max_nodes} YAML nodes once its aliases '
                             'are expanded')
