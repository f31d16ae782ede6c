"""Loading a script of `bench/` or `experiments/` as a module, for the tests that check it.

Only the tests of the benches and experiments themselves (`tests/bench/`,
`tests/experiments/`, the sensor loop's) load scripts; the product's tests take their
references from `tests/oracles/`.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
import importlib.util
from pathlib import Path
import sys
from types import ModuleType

from support.repository import ROOT

BENCH = ROOT / 'bench'
EXPERIMENTS = ROOT / 'experiments'
SCRIPT_FOLDERS = (BENCH, EXPERIMENTS)


@contextmanager
def bench_module(name: str, imports_siblings: bool = False) -> Iterator[ModuleType]:
    """Load `bench/<name>.py` as the module `name` for the duration of the block."""
    with script_module(BENCH, name, imports_siblings) as module:
        yield module


@contextmanager
def experiment_module(name: str, imports_siblings: bool = False) -> Iterator[ModuleType]:
    """Load `experiments/<name>.py` as the module `name` for the duration of the block."""
    with script_module(EXPERIMENTS, name, imports_siblings) as module:
        yield module


@contextmanager
def script_module(folder: Path, name: str, imports_siblings: bool) -> Iterator[ModuleType]:
    """Load `<folder>/<name>.py` as the module `name` for the duration of the block.

    The module stays in `sys.modules` while loaded (dataclasses look their module up) and
    is forgotten afterwards. A script that imports other scripts (`imports_siblings`) gets
    its folder on `sys.path`; the scripts it imported are forgotten too, and `sys.path` is
    restored (a script may add `bench/` or `tests/` to it).
    """
    before, path_before = set(sys.modules), list(sys.path)
    if imports_siblings:
        sys.path.insert(0, str(folder))
    try:
        spec = importlib.util.spec_from_file_location(name, folder / f'{name}.py')
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.path[:] = path_before
        for loaded in set(sys.modules) - before:
            if loaded == name or any((scripts / f'{loaded}.py').exists()
                                     for scripts in SCRIPT_FOLDERS):
                del sys.modules[loaded]
