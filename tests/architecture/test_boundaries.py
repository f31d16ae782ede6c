"""Pure cores, thin adapters: only `<pkg>/ros/` touches ROS, and dependencies point one way."""

from __future__ import annotations

import ast
from pathlib import Path
import subprocess
import sys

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


ROBOT_FREE_OF = 'numba'
"""The robot runs maple_controller on its own small computer: no compiler there (issue 23)."""

IMPORTS_OF_A_PACKAGE = """
import importlib, pkgutil, sys
package = importlib.import_module(sys.argv[1])
for module in pkgutil.walk_packages(package.__path__, package.__name__ + '.'):
    importlib.import_module(module.name)
print(sorted({name.split('.')[0] for name in sys.modules}))
"""


def modules_loaded_by_importing(package: str) -> list[str]:
    """Every top-level module loaded by importing every module of `package`, in a new process."""
    result = subprocess.run([sys.executable, '-c', IMPORTS_OF_A_PACKAGE, package],
                            capture_output=True, text=True, check=True)
    return ast.literal_eval(result.stdout.strip().splitlines()[-1])


def test_no_module_of_maple_controller_imports_numba_directly():
    offending = [str(path) for path in python_modules('maple_controller')
                 if any(m.split('.')[0] == ROBOT_FREE_OF for m in imported_modules(path))]
    assert not offending, f'the robot runs these, which import {ROBOT_FREE_OF}: {offending}'


def test_importing_all_of_maple_controller_loads_no_numba_even_indirectly():
    assert ROBOT_FREE_OF not in modules_loaded_by_importing('maple_controller')


def test_the_numba_check_sees_a_package_that_loads_it():
    assert ROBOT_FREE_OF in modules_loaded_by_importing('maple_design.execution')
