"""Pure cores, thin adapters: only `<pkg>/ros/` touches ROS, and dependencies point one way."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from support.repository import PACKAGES, python_modules, SRC

ROS_MODULES = ('rclpy', 'ament_index_python', 'rosidl_runtime_py', 'builtin_interfaces',
               'rosgraph_msgs')


def imported_modules(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.append(node.module)
    return names


def is_ros(module: str) -> bool:
    top = module.split('.')[0]
    return top in ROS_MODULES or top.endswith('_msgs') or top.endswith('_interfaces')


def in_ros_adapter(path: Path, package: str) -> bool:
    return 'ros' in path.relative_to(SRC / package / package).parts[:-1]


def all_modules():
    return [(package, path) for package in PACKAGES for path in python_modules(package)]


@pytest.mark.parametrize('package, path', all_modules(), ids=lambda v: str(v).split('src/')[-1])
def test_only_ros_adapters_import_ros(package, path):
    if in_ros_adapter(path, package):
        return
    offending = [m for m in imported_modules(path) if is_ros(m)]
    assert not offending, f'{path} is a pure core module but imports {offending}'


@pytest.mark.parametrize('package, path', all_modules(), ids=lambda v: str(v).split('src/')[-1])
def test_imports_follow_controller_sim_tracking_design(package, path):
    allowed = PACKAGES[:PACKAGES.index(package) + 1]
    used = {m.split('.')[0] for m in imported_modules(path)} & set(PACKAGES)
    assert used <= set(allowed), f'{path} imports {sorted(used - set(allowed))}'


MUTABLE = (ast.List, ast.Dict, ast.Set, ast.ListComp, ast.DictComp, ast.SetComp)


@pytest.mark.parametrize('package, path', all_modules(), ids=lambda v: str(v).split('src/')[-1])
def test_no_module_level_mutable_state(package, path):
    tree = ast.parse(path.read_text())
    for node in tree.body:
        value = node.value if isinstance(node, (ast.Assign, ast.AnnAssign)) else None
        if isinstance(value, MUTABLE):
            targets = ast.unparse(node.targets[0] if isinstance(node, ast.Assign) else node.target)
            if targets != '__all__':
                pytest.fail(f'{path}:{node.lineno}: module-level mutable {targets}')
        if isinstance(value, ast.Call) and ast.unparse(value.func) in ('dict', 'list', 'set'):
            pytest.fail(f'{path}:{node.lineno}: module-level mutable container')


def test_the_boundary_check_sees_a_violation(tmp_path):
    module = tmp_path / 'core.py'
    module.write_text('import numpy as np\nfrom rclpy.node import Node\nimport std_msgs.msg\n')
    assert [m for m in imported_modules(module) if is_ros(m)] == ['rclpy.node', 'std_msgs.msg']


@pytest.mark.parametrize('path', python_modules('maple_controller'),
                         ids=lambda v: str(v).split('src/')[-1])
def test_the_controller_does_not_depend_on_numba(path):
    # It runs on a robot's own small computer; maple_sim compiles its hash for the sensors.
    assert 'numba' not in {m.split('.')[0] for m in imported_modules(path)}, path
