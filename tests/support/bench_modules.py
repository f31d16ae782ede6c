"""Loading a benchmark script of `bench/` as a module, for the tests that check it."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
import importlib.util
import sys
from types import ModuleType

from support.repository import ROOT

BENCH = ROOT / 'bench'


@contextmanager
def bench_module(name: str, imports_siblings: bool = False) -> Iterator[ModuleType]:
    """Load `bench/<name>.py` as the module `name` for the duration of the block.

    The module stays in `sys.modules` while loaded (dataclasses look their module up) and
    is forgotten afterwards. A bench that imports other benches (`imports_siblings`) gets
    `bench/` on `sys.path`, and the benches it imported are forgotten too.
    """
    before = set(sys.modules)
    if imports_siblings:
        sys.path.insert(0, str(BENCH))
    try:
        spec = importlib.util.spec_from_file_location(name, BENCH / f'{name}.py')
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
        yield module
    finally:
        if imports_siblings:
            sys.path.remove(str(BENCH))
        for loaded in set(sys.modules) - before:
            if loaded == name or (BENCH / f'{loaded}.py').exists():
                del sys.modules[loaded]
