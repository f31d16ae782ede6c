"""Sums in numpy's float64 order along any axis, taken by whole-array additions.

Where the input processing adds up a short axis (8 readings, 20 senders, an 11-step buffer)
for every robot, a reduction over many short rows costs numpy more than the additions
themselves. `numpy_order_sum` adds whole slices instead, in the order numpy's `sum` adds
a contiguous axis, so the result is the same bit for bit (and so is a per-robot loop that
adds in that order):

- fewer than 8 entries: one by one, in order;
- 8 to 128 entries: in 8 lanes (lane j holds entries j, j + 8, j + 16, ... added in
  order), the lanes combined as ((0 + 1) + (2 + 3)) + ((4 + 5) + (6 + 7)), then the last
  n mod 8 entries one by one;
- more than 128: the sum of the first n2 and of the other entries, each summed so, where
  n2 is n / 2 rounded down to a multiple of 8;
- and the result added to numpy's starting value, +0.0 (so that negative zeros alone sum
  to +0.0, as numpy gives, and no entries sum to +0.0).

Along a leading axis of a C-contiguous array every addition is over contiguous memory.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from maple_controller.validation import FloatArray

LANES = 8
"""numpy's pairwise summation keeps 8 running partial sums."""

BLOCK_ENTRIES = 128
"""numpy sums up to this many entries in lanes, and splits a longer axis in halves (its
PW_BLOCKSIZE)."""


def numpy_order_sum(values: ArrayLike, axis: int) -> FloatArray:
    """Return `values` summed along `axis`, equal bit for bit to numpy's sum of that axis.

    Args:
        values: float64 array.
        axis: the axis to sum.

    Returns:
        float64 array of the other axes' shape.
    """
    entries = np.asarray(values, dtype=np.float64)
    if axis % entries.ndim:
        entries = np.moveaxis(entries, axis, 0)
    if not entries.shape[0]:
        return np.zeros(entries.shape[1:])
    return _pairwise(entries) + 0.0


def _pairwise(entries: FloatArray) -> FloatArray:
    count = entries.shape[0]
    if count < LANES:
        return _one_by_one(entries[0], entries[1:])
    if count > BLOCK_ENTRIES:
        half = count // 2 - count // 2 % LANES
        return _pairwise(entries[:half]) + _pairwise(entries[half:])
    whole = count - count % LANES
    lanes = entries[:LANES]
    for start in range(LANES, whole, LANES):
        lanes = lanes + entries[start:start + LANES]
    combined = ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) + (
        (lanes[4] + lanes[5]) + (lanes[6] + lanes[7]))
    return _one_by_one(combined, entries[whole:])


def _one_by_one(total: FloatArray, rest: FloatArray) -> FloatArray:
    for entry in rest:
        total = total + entry
    return total
