"""How the design's kernels are compiled, and the scalar draws and sums they share.

The kernels run the robot's numpy controller robot by robot in machine code, and must give
its wheel commands bit for bit: float64 with no fast-math, the same expressions in the same
order. The draws finish the keyed hash of `maple_controller.randomness` (integer arithmetic,
so the same bits) and the sums add in `maple_controller.summation`'s order. Their sources
are plain Python, compiled here; `maple_controller` itself never imports numba (the robot
runs it), which `tests/architecture/test_boundaries.py` checks.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
import functools
import hashlib
from pathlib import Path
from typing import TypeVar

import numba
from numba.core import caching
import numpy as np
from numpy.typing import NDArray

import maple_controller
from maple_controller.randomness import GOLDEN, KEY_DRAW, KEY_STEP, MIX_1, MIX_2, TWO_TO_MINUS_53
from maple_controller.summation import BLOCK_ENTRIES, LANES

FunctionT = TypeVar('FunctionT', bound=Callable[..., object])


def source_digest(paths: Iterable[Path]) -> bytes:
    """Return the sha256 of the files' names and contents, in sorted order."""
    digest = hashlib.sha256()
    for path in sorted(paths):
        digest.update(str(path).encode() + b'\0' + path.read_bytes())
    return digest.digest()


def compiled_sources() -> list[Path]:
    """Every source a kernel's machine code depends on: this package's and maple_controller's.

    Kernels call helpers of other modules and read maple_controller's constants at compile
    time, while numba keys a cached kernel by its own file only.
    """
    packages = (Path(__file__).parent, Path(maple_controller.__file__).parent)
    return [path for package in packages for path in package.rglob('*.py')]


@functools.lru_cache(maxsize=1)
def _stamp(files: tuple[tuple[Path, int, int], ...]) -> bytes:
    """The digest of the files, recomputed only when one's size or time changes."""
    return source_digest(path for path, _, _ in files)


class _PackageStamp:
    """A numba cache locator whose stamp is `compiled_sources`' digest, not one file's."""

    def get_source_stamp(self) -> bytes:
        files = tuple((path, path.stat().st_mtime_ns, path.stat().st_size)
                      for path in compiled_sources())
        return _stamp(files)


class _PackageCacheImpl(caching.CompileResultCacheImpl):
    _locator_classes = tuple(type(f'Package{locator.__name__}', (_PackageStamp, locator), {})
                        for locator in (caching.UserProvidedCacheLocator,
                                        caching.InTreeCacheLocator,
                                        caching.UserWideCacheLocator))


class _PackageFunctionCache(caching.FunctionCache):
    _impl_class = _PackageCacheImpl


def inlined(function: FunctionT) -> FunctionT:
    """Compile a per-robot helper into each kernel that calls it (numba's IR inlining).

    A call of a compiled function passes its arrays by value and counts their references:
    for a helper called once per robot with a dozen arrays, that costs more than its work.
    """
    return numba.njit(inline='always', nogil=True, error_model='numpy')(function)


def compiled(function: FunctionT) -> FunctionT:
    """Compile a kernel or a helper for the argument types it is called with (cached on disk).

    The cache is numba's, in `__pycache__` (or `NUMBA_CACHE_DIR`), invalidated whenever any
    of `compiled_sources` changes (numba's own would go stale when a helper changes).
    """
    dispatcher = numba.njit(nogil=True, error_model='numpy')(function)
    dispatcher._cache = _PackageFunctionCache(function)  # numba's enable_caching, re-keyed
    return dispatcher


def _splitmix_source(x: np.uint64) -> np.uint64:
    """SplitMix64's finaliser, as `randomness._mix`."""
    x = x ^ (x >> np.uint64(30))
    x = x * MIX_1
    x = x ^ (x >> np.uint64(27))
    x = x * MIX_2
    return x ^ (x >> np.uint64(31))


splitmix = compiled(_splitmix_source)


def _step_key_source(key: np.uint64, step: np.uint64) -> np.uint64:
    """Return `randomness.step_keys(key, step)` for one key of `stream_keys`."""
    return splitmix(key ^ (step * KEY_STEP))


step_key = compiled(_step_key_source)


def _uniform_from_step_key_source(key: np.uint64, draw: np.uint64) -> float:
    """Return `randomness.uniform_from_step_keys(key, draw)` for one key of `step_keys`."""
    bits = splitmix(key ^ (draw * KEY_DRAW + GOLDEN))
    return np.float64(bits >> np.uint64(11)) * TWO_TO_MINUS_53


uniform_from_step_key = compiled(_uniform_from_step_key_source)


def _block_sum_source(values: NDArray[np.float64], start: int, count: int) -> float:
    """Return values[start:start + count] added as `summation._pairwise` adds at most 128."""
    if count < LANES:
        total = values[start]
        for k in range(start + 1, start + count):
            total = total + values[k]
        return total
    # The 8 lanes as locals (LANES): an array would be allocated on every sum.
    l0, l1, l2, l3 = values[start], values[start + 1], values[start + 2], values[start + 3]
    l4, l5, l6, l7 = values[start + 4], values[start + 5], values[start + 6], values[start + 7]
    whole = count - count % LANES
    for offset in range(start + LANES, start + whole, LANES):
        l0, l1, l2, l3 = (l0 + values[offset], l1 + values[offset + 1],
                          l2 + values[offset + 2], l3 + values[offset + 3])
        l4, l5, l6, l7 = (l4 + values[offset + 4], l5 + values[offset + 5],
                          l6 + values[offset + 6], l7 + values[offset + 7])
    total = ((l0 + l1) + (l2 + l3)) + ((l4 + l5) + (l6 + l7))
    for k in range(start + whole, start + count):
        total = total + values[k]
    return total


block_sum = compiled(_block_sum_source)

_MAX_SPLITS = 64  # deeper than the halvings of any int64 count


def _first_half_source(count: int) -> int:
    """Return how many entries the first half of a sum longer than 128 takes (`summation`)."""
    return count // 2 - count // 2 % LANES


first_half = compiled(_first_half_source)


def _pairwise_sum_source(values: NDArray[np.float64], start: int, count: int) -> float:
    """Return values[start:start + count] added as `summation._pairwise` adds them (count >= 1).

    Longer than 128 entries, numpy adds the sums of two halves, first + second; the halving
    is walked with an explicit stack (a cached numba function may not call itself).
    """
    if count <= BLOCK_ENTRIES:
        return block_sum(values, start, count)
    starts = np.empty(_MAX_SPLITS, dtype=np.int64)
    counts = np.empty(_MAX_SPLITS, dtype=np.int64)
    firsts = np.empty(_MAX_SPLITS)  # a frame's first half's sum, once `waiting` is False
    waiting = np.ones(_MAX_SPLITS, dtype=np.bool_)
    top, starts[0], counts[0] = 0, start, count
    while True:
        if counts[top] > BLOCK_ENTRIES:  # open the first half
            starts[top + 1], counts[top + 1] = starts[top], first_half(counts[top])
            waiting[top + 1] = True
            top += 1
            continue
        value = block_sum(values, starts[top], counts[top])
        top -= 1
        while top >= 0 and not waiting[top]:  # second halves done: add them to their firsts
            value, top = firsts[top] + value, top - 1
        if top < 0:
            return value
        firsts[top], waiting[top] = value, False  # first half done: open the second
        half = first_half(counts[top])
        starts[top + 1], counts[top + 1] = starts[top] + half, counts[top] - half
        waiting[top + 1] = True
        top += 1


pairwise_sum = compiled(_pairwise_sum_source)


def _ordered_sum_source(values: NDArray[np.float64], start: int, count: int) -> float:
    """Return values[start:start + count] added as `summation.numpy_order_sum` adds an axis.

    By offsets into a 1-D array rather than a view of it: a view per robot costs more than
    the sum.
    """
    return pairwise_sum(values, start, count) + 0.0 if count else 0.0


ordered_sum = compiled(_ordered_sum_source)
