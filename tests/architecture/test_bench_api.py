"""Benchmarks and experiments use the product's public API only: no private names of `src/`."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from support.repository import PACKAGES, ROOT

SCRIPTS = sorted([*(ROOT / 'bench').glob('*.py'), *(ROOT / 'experiments').glob('*.py')])


def _is_product(module: str) -> bool:
    return module.split('.')[0] in PACKAGES


def _private_parts(module: str) -> bool:
    return any(part.startswith('_') for part in module.split('.'))


def _imported(tree: ast.Module) -> tuple[list[str], set[str]]:
    found, aliases = [], set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and _is_product(node.module):
            found += [f'{node.module}.{alias.name}' for alias in node.names
                      if alias.name.startswith('_')]
            found += [node.module] if _private_parts(node.module) else []
        elif isinstance(node, ast.Import):
            product = [alias for alias in node.names if _is_product(alias.name)]
            aliases |= {(alias.asname or alias.name).split('.')[0] for alias in product}
            found += [alias.name for alias in product if _private_parts(alias.name)]
    return found, aliases


def _root_name(node: ast.expr) -> str | None:
    while isinstance(node, ast.Attribute):
        node = node.value
    return node.id if isinstance(node, ast.Name) else None


def private_imports(tree: ast.Module) -> list[str]:
    """The `from <product module> import _name` and `<product module>._name` uses of a script."""
    found, aliases = _imported(tree)
    found += [node.attr for node in ast.walk(tree)
              if isinstance(node, ast.Attribute) and node.attr.startswith('_')
              and not node.attr.startswith('__') and _root_name(node.value) in aliases]
    return found


@pytest.mark.parametrize('script', SCRIPTS, ids=lambda path: str(path.relative_to(ROOT)))
def test_scripts_import_no_private_name_of_the_product(script: Path):
    assert private_imports(ast.parse(script.read_text())) == []


@pytest.mark.parametrize('code, found', [
    ('from maple_sim.physics.space import _wall_shape\n', ['maple_sim.physics.space._wall_shape']),
    ('import maple_sim.physics.space as space\nspace._add_robot()\n', ['_add_robot']),
    ('from maple_controller.execution.trees._maple_tick import X\n',
     ['maple_controller.execution.trees._maple_tick']),
    ('from maple_sim.physics.space import wall_shape\nfrom numpy import _x\n', []),
])
def test_the_check_finds_private_names(code: str, found: list[str]):
    assert private_imports(ast.parse(code)) == found
