"""Compiling with numba for the suite: kernels cached under a stamp of every source they read.

The suite's kernels (the sensors' here, the design's compiled controller in `maple_design`)
compile functions of other modules: the keyed hash's rounds of `maple_controller.randomness`,
geometry's ray casts, the controller's constants. numba keys a cached kernel by its own file
only, so a kernel cached before one of those changed would run the old code. Here the cache
stamp is the digest of every module of `maple_controller`, of this package and of the
kernel's own package: editing any of them recompiles.

`maple_controller` runs on robots and never imports numba; the hash's rounds are plain code
that this module compiles for every kernel (one implementation of the hash).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
import functools
import hashlib
from pathlib import Path
import types
from typing import TypeVar

import numba
from numba.core import caching

import maple_controller
from maple_controller import randomness

FunctionT = TypeVar('FunctionT', bound=Callable[..., object])

_SHARED_PACKAGES = (Path(maple_controller.__file__).parent, Path(__file__).parent)


def source_digest(paths: Iterable[Path]) -> bytes:
    """Return the sha256 of the files' names and contents, in sorted order."""
    digest = hashlib.sha256()
    for path in sorted(set(paths)):
        digest.update(str(path).encode() + b'\0' + path.read_bytes())
    return digest.digest()


def kernel_sources(kernel_file: str | Path) -> list[Path]:
    """Every module a kernel's machine code may depend on.

    That is maple_controller's, maple_sim's and those of the kernel's own package.
    """
    packages = (*_SHARED_PACKAGES, Path(kernel_file).resolve().parent)
    return [path for package in packages for path in package.rglob('*.py')]


@functools.lru_cache(maxsize=8)
def _stamp(files: tuple[tuple[Path, int, int], ...]) -> bytes:
    """The digest of the files, recomputed only when one's size or time changes."""
    return source_digest(path for path, _, _ in files)


class _SourcesStamp:
    """A numba cache locator whose stamp covers `kernel_sources`, not one file."""

    _py_file: str

    def get_source_stamp(self) -> bytes:
        files = tuple((path, path.stat().st_mtime_ns, path.stat().st_size)
                      for path in kernel_sources(self._py_file))
        return _stamp(files)


class _SourcesCacheImpl(caching.CompileResultCacheImpl):
    _locator_classes = tuple(type(f'Sources{locator.__name__}', (_SourcesStamp, locator), {})
                             for locator in (caching.UserProvidedCacheLocator,
                                             caching.InTreeCacheLocator,
                                             caching.UserWideCacheLocator))


class _SourcesFunctionCache(caching.FunctionCache):
    _impl_class = _SourcesCacheImpl


def compiled(function: FunctionT, signature: numba.core.typing.Signature | None = None
             ) -> FunctionT:
    """Compile a kernel or a helper, cached on disk under `kernel_sources`' stamp.

    Args:
        function: plain Python that numba compiles (float64, no fast-math).
        signature: compile once, now, for these argument types; arguments are converted to
            them (a Python int step becomes uint64, as the hash needs) and no other
            compilation is made. By default, for the types it is called with.
    """
    dispatcher = numba.njit(nogil=True, error_model='numpy')(function)
    dispatcher._cache = _SourcesFunctionCache(function)  # numba's enable_caching, re-keyed
    if signature is not None:
        dispatcher.compile(signature)
        dispatcher.disable_compile()  # as numba.njit(signature) does: arguments are converted
    return dispatcher


def compiled_from_controller(function: Callable[..., object],
                             **callees: Callable[..., object]) -> Callable[..., object]:
    """Compile a plain function of maple_controller, with the functions it calls compiled too.

    numba compiles a call only to a compiled function; maple_controller does not depend on
    numba, so `function` is compiled here as a copy in which the names of `callees`
    (name=compiled function) stand for the compiled forms. Not cached on disk, so that no
    numba file lands in maple_controller's folder: the kernels that call it are (with it
    inside, under a stamp that covers maple_controller).
    """
    namespace = {**function.__globals__, **callees}
    copy = types.FunctionType(function.__code__, namespace, function.__name__,
                              function.__defaults__, function.__closure__)
    copy.__qualname__ = function.__qualname__
    return numba.njit(nogil=True, error_model='numpy')(copy)


mix = compiled_from_controller(randomness.mix)
"""`randomness.mix` (SplitMix64's finaliser), compiled."""

step_round = compiled_from_controller(randomness.step_round, mix=mix)
"""`randomness.step_round` of one key of `stream_keys`: the step's round, compiled."""

draw_round = compiled_from_controller(randomness.draw_round, mix=mix)
"""`randomness.draw_round`: the draw's round, compiled."""

unit_interval = compiled_from_controller(randomness.unit_interval)
"""`randomness.unit_interval`: 64 bits to float64 in [0, 1), compiled."""
