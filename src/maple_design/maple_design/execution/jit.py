"""How the design's kernels are compiled, and the scalar draws and sums they share.

The kernels run the robot's numpy controller robot by robot in machine code, and must give
its wheel commands bit for bit: float64 with no fast-math, the same expressions in the same
order. The draws finish the keyed hash of `maple_controller.randomness` with its own rounds,
compiled by `maple_sim.jit` (which also caches every kernel under a stamp of all the sources it
reads), and the sums add in `maple_controller.summation`'s order. `maple_controller` itself never
imports numba (the robot runs it), which `tests/architecture/test_boundaries.py` checks.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import numba
import numpy as np
from numpy.typing import NDArray

from maple_controller.summation import BLOCK_ENTRIES, LANES
from maple_sim.jit import compiled, draw_round, step_round, unit_interval

FunctionT = TypeVar('FunctionT', bound=Callable[..., object])


def inlined(function: FunctionT) -> FunctionT:
    """Compile a per-robot helper into each kernel that calls it (numba's IR inlining).

    A call of a compiled function passes its arrays by value and counts their references:
    for a helper called once per robot with a dozen arrays, that costs more than its work.
    """
    return numba.njit(inline='always', nogil=True, error_model='numpy')(function)


def _step_key_source(key: np.uint64, step: np.uint64) -> np.uint64:
    """Return `randomness.step_keys(key, step)` for one key of `stream_keys`."""
    return step_round(key, step)


step_key = compiled(_step_key_source)


def _uniform_from_step_key_source(key: np.uint64, draw: np.uint64) -> float:
    """Return `randomness.uniform_from_step_keys(key, draw)` for one key of `step_keys`."""
    return unit_interval(draw_round(key, draw))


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
