"""The product holds what the product runs: no public definition in `src/` serves tests alone.

A public top-level function, class or constant of a package module must be referred to by some
product code: another module of `src/`, another definition of its own module, or an entry
point. Reference versions that exist to check the product (scalar interpreters, per-robot
loops, per-module functions) live in `tests/oracles/`; seed-keyed conveniences for tests in
`tests/support/`.
"""

from __future__ import annotations

import ast
from collections import Counter
from pathlib import Path

import pytest

from support.repository import PACKAGES, python_modules, SRC

PACKAGE_API: dict[str, str] = {
    'configuration_from_command_line': "reads irace's printed configurations back into a "
                                       'parameter vector (the inverse of `command_line`), for '
                                       'users comparing with irace (experiments/irace_comparison)',
}
"""Public definitions kept for users although no product code calls them: name -> why."""


def _defined_names(tree: ast.Module) -> list[tuple[str, ast.stmt]]:
    names = []
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.append((node.name, node))
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names += [(target.id, node) for target in targets if isinstance(target, ast.Name)]
    return [(name, node) for name, node in names
            if not name.startswith('_') and name != 'main']


def referred_names(node: ast.AST) -> list[str]:
    """Every name a piece of code refers to: names, attributes and imported names."""
    names = []
    for child in ast.walk(node):
        if isinstance(child, ast.Name):
            names.append(child.id)
        elif isinstance(child, ast.Attribute):
            names.append(child.attr)
        elif isinstance(child, ast.ImportFrom):
            names += [alias.name for alias in child.names]
        elif isinstance(child, ast.Constant) and isinstance(child.value, str):
            names += child.value.replace(':', ' ').replace('.', ' ').split()
    return names


def product_modules() -> list[Path]:
    return [path for package in PACKAGES for path in python_modules(package)]


def product_references() -> Counter[str]:
    """How often product code refers to each name, outside the definition of that name.

    Imports in a package's `__init__.py` do not count: re-exporting is not using.
    """
    counts: Counter[str] = Counter()
    for path in product_modules():
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in tree.body:
            if path.name == '__init__.py' and isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            own = {name for name, defined in _defined_names(tree) if defined is node}
            counts.update(name for name in referred_names(node) if name not in own)
    for setup in SRC.glob('*/setup.py'):
        counts.update(referred_names(ast.parse(setup.read_text())))
    return counts


def test_every_public_definition_is_used_by_the_product():
    counts = product_references()
    unused = []
    for path in product_modules():
        for name, _ in _defined_names(ast.parse(path.read_text(), filename=str(path))):
            if counts[name] == 0 and name not in PACKAGE_API:
                unused.append(f'{path.relative_to(SRC)}: {name}')
    assert not unused, ('public definitions no product code uses (move them to tests/oracles '
                        'or tests/support, make them private, or delete them):\n'
                        + '\n'.join(unused))


@pytest.mark.parametrize('code, unused', [
    ('def used():\n    pass\n\ndef caller():\n    used()\n', ['caller']),
    ('X = 1\nY = X + 1\n', ['Y']),
    ('def recursive():\n    recursive()\n', ['recursive']),
    ('def _private():\n    pass\n', []),
])
def test_the_check_finds_definitions_only_their_own_body_uses(code, unused):
    tree = ast.parse(code)
    counts: Counter[str] = Counter()
    for node in tree.body:
        own = {name for name, defined in _defined_names(tree) if defined is node}
        counts.update(name for name in referred_names(node) if name not in own)
    assert [name for name, _ in _defined_names(tree) if counts[name] == 0] == unused
