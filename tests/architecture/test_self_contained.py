"""The repository is self-contained: nothing in src/, tests/, bench/ or experiments/ reaches
outside the repository root, so a clone placed anywhere runs (issue 21).

Two checks: the text of every file names no place outside (the `shared/` folder that once
stood beside the repository, an absolute `/work/` path, a `..` step), and every path that a
Python file builds from its own location (`Path(__file__)`, `.parent`, `.parents[N]`,
`/ 'name'`, `os.path.dirname`, through module names bound to such paths) resolves, statically,
inside the root. Data the tests need lives in `tests/data/`, with its provenance in its README.
"""

from __future__ import annotations

import ast
import os
from pathlib import Path
import re

import pytest

from support.repository import ROOT

SCANNED = ('src', 'tests', 'bench', 'experiments')
SKIPPED_FOLDERS = frozenset({'__pycache__', '.pytest_cache', '.hypothesis', '.mypy_cache',
                             '.ruff_cache', 'node_modules'})
# node_modules/: the npm packages the bootstrap installs from tests/foxglove/package-lock.json.
PROVENANCE = ROOT / 'tests' / 'data' / 'README.md'
"""Names where each data file was copied from, which is the point of it."""
THIS_FILE = Path(__file__).resolve()
"""Holds the patterns below, so it matches them."""

OUTSIDE_TEXT = {
    'the shared/ folder beside the repository': re.compile(
        r'(?<![\w.-])shared/|/shared\b|[\'"]shared[\'"]'),
    'an absolute /work/ path': re.compile(r'/work/'),
    'a step up to a parent folder': re.compile(r'\.\./|[\'"]\.\.[\'"]|\bos\.pardir\b'),
}
PATH_TYPES = frozenset({'Path', 'PurePath', 'PosixPath', 'PurePosixPath'})
"""Constructors that `Path(__file__)` is written with (bare or as `pathlib.X`)."""
RESOLVING_METHODS = frozenset({'resolve', 'absolute', 'expanduser'})
OS_PATH_SAME = frozenset({'abspath', 'realpath', 'normpath'})


def scanned_files() -> list[Path]:
    files = []
    for folder in SCANNED:
        for path in sorted((ROOT / folder).rglob('*')):
            relative = path.relative_to(ROOT)
            if path.is_file() and not SKIPPED_FOLDERS.intersection(relative.parts):
                files.append(path)
    return files


def text_of(path: Path) -> str | None:
    try:
        return path.read_text(encoding='utf-8')
    except UnicodeDecodeError:
        return None  # a binary file (an image, a recording) names no path


def text_escapes(text: str) -> list[str]:
    """Each line of `text` that names a place outside the repository, with the reason."""
    found = []
    for number, line in enumerate(text.splitlines(), start=1):
        for reason, pattern in OUTSIDE_TEXT.items():
            if pattern.search(line):
                found.append(f'line {number}: {reason}: {line.strip()}')
    return found


class PathExpressions:
    """Static values of the path expressions of one module, as normalised absolute strings."""

    def __init__(self, file: Path) -> None:
        self.file = str(file)
        self.names: dict[str, str] = {}

    def value(self, node: ast.AST) -> str | None:
        if isinstance(node, ast.Name):
            return self.file if node.id == '__file__' else self.names.get(node.id)
        if isinstance(node, ast.Call):
            return self.call_value(node)
        if isinstance(node, ast.Attribute) and node.attr == 'parent':
            return self.up(self.value(node.value), 1)
        if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Attribute) \
                and node.value.attr == 'parents' and isinstance(node.slice, ast.Constant) \
                and isinstance(node.slice.value, int):
            return self.up(self.value(node.value.value), node.slice.value + 1)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
            return self.joined(self.value(node.left), [node.right])
        return None

    def call_value(self, node: ast.Call) -> str | None:
        function = node.func
        name = function.attr if isinstance(function, ast.Attribute) else getattr(
            function, 'id', None)
        on_os_path = isinstance(function, ast.Attribute) and \
            ast.unparse(function.value) in ('os.path', 'path', 'posixpath')
        if name in PATH_TYPES and node.args:
            return self.joined(self.value(node.args[0]), node.args[1:])
        if isinstance(function, ast.Attribute) and name in RESOLVING_METHODS:
            return self.value(function.value)
        if isinstance(function, ast.Attribute) and name == 'joinpath':
            return self.joined(self.value(function.value), node.args)
        if on_os_path and node.args and name == 'dirname':
            return self.up(self.value(node.args[0]), 1)
        if on_os_path and node.args and name in OS_PATH_SAME:
            return self.value(node.args[0])
        if on_os_path and node.args and name == 'join':
            return self.joined(self.value(node.args[0]), node.args[1:])
        return None

    @staticmethod
    def up(path: str | None, levels: int) -> str | None:
        return None if path is None else os.path.normpath(
            os.path.join(path, *[os.pardir] * levels))

    @staticmethod
    def joined(path: str | None, parts: list[ast.expr]) -> str | None:
        if path is None or not all(isinstance(part, ast.Constant) and isinstance(part.value, str)
                                   for part in parts):
            return None
        return os.path.normpath(os.path.join(path, *(part.value for part in parts)))


def path_escapes(source: str, file: Path, root: Path) -> list[str]:
    """Each path expression of `source` (the module at `file`) that resolves outside `root`."""
    tree = ast.parse(source, filename=str(file))
    paths = PathExpressions(file)
    nodes = sorted((node for node in ast.walk(tree) if hasattr(node, 'lineno')),
                   key=lambda node: (node.lineno, node.col_offset))
    for node in nodes:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 \
                and isinstance(node.targets[0], ast.Name):
            value = paths.value(node.value)
            if value is not None:
                paths.names[node.targets[0].id] = value
    inside = (str(root), str(root) + os.sep)
    found = {}
    for node in (node for node in nodes if not isinstance(node, ast.Name)):  # uses of a name:
        value = paths.value(node)  # its assignment is reported
        if value is not None and value != inside[0] and not value.startswith(inside[1]):
            found.setdefault(node.lineno, f'line {node.lineno}: {ast.unparse(node)} is {value}')
    return list(found.values())


def relative(path: Path) -> str:
    return str(path.relative_to(ROOT))


def test_no_file_names_a_place_outside_the_repository():
    offences = []
    for path in scanned_files():
        text = text_of(path)
        if text is not None and path.resolve() not in (PROVENANCE, THIS_FILE):
            offences += [f'{relative(path)}: {line}' for line in text_escapes(text)]
    assert not offences, 'outside the repository:\n' + '\n'.join(offences)


def test_no_python_path_climbs_above_the_repository_root():
    offences = []
    for path in scanned_files():
        if path.suffix == '.py':
            offences += [f'{relative(path)}: {line}'
                         for line in path_escapes(path.read_text(), path.resolve(), ROOT)]
    assert not offences, 'above the repository root:\n' + '\n'.join(offences)


def test_the_scan_covers_the_benches_experiments_and_test_data():
    scanned = {relative(path).split(os.sep)[0] for path in scanned_files()}
    assert scanned == set(SCANNED)
    assert (ROOT / 'tests' / 'data' / 'argos-fidelity-public.json') in scanned_files()


@pytest.mark.parametrize('line', [
    "REFERENCE = ROOT.parent / 'shared' / 'reference' / 'argos-fidelity-public.json'",
    'See `../shared/reference/irace-golden/README.md`.',
    "DATA = '/work/shared/reference'",
    "UP = Path('data') / '..' / '..'",
])
def test_a_planted_reference_to_the_outside_is_found_in_the_text(line):
    found = text_escapes(f'"""A module."""\n{line}\n')
    assert found and all(entry.startswith('line 2: ') for entry in found)


@pytest.mark.parametrize('source', [
    'GOLDEN = Path(__file__).resolve().parents[2].parent / "data"',
    'ROOT = Path(__file__).resolve().parents[1]\nOUTSIDE = ROOT.parent / "data"',
    'import pathlib\nUP = pathlib.Path(__file__).parent.parent.parent',
    'import os\nUP = os.path.join(os.path.dirname(os.path.dirname(__file__)), "..")',
    'TOP = Path(__file__).parents[5]',
])
def test_a_planted_path_above_the_root_is_found(tmp_path, source):
    # the module sits at <root>/bench/planted.py: one level up is the root, two are outside
    file = tmp_path / 'bench' / 'planted.py'
    assert path_escapes(source, file, tmp_path)


def test_paths_that_stay_inside_the_root_are_not_flagged(tmp_path):
    source = ('ROOT = Path(__file__).resolve().parents[1]\n'
              'DATA = ROOT / "tests" / "data"\n'
              'SIBLING = Path(__file__).parent / "x.py"\n'
              'ROS2 = str(ROOT / "ros2_ws" / "bin" / "ros2")\n')
    assert path_escapes(source, tmp_path / 'bench' / 'planted.py', tmp_path) == []
