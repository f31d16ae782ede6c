"""Draws from stream keys, finished as the sensors' noise kernels finish them, for tests."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from maple_controller.randomness import draw_round, step_round, unit_interval


def bits_from_keys(keys: NDArray[np.uint64], step: ArrayLike, draw: ArrayLike = 0
                   ) -> NDArray[np.uint64]:
    """`randomness.random_bits` from `stream_keys` output: its last two rounds finished."""
    steps, draws = np.asarray(step, dtype=np.uint64), np.asarray(draw, dtype=np.uint64)
    with np.errstate(over='ignore'):
        return draw_round(step_round(np.asarray(keys, dtype=np.uint64), steps), draws)


def uniform_from_keys(keys: NDArray[np.uint64], step: ArrayLike, draw: ArrayLike = 0
                      ) -> NDArray[np.float64]:
    """Float64 numbers in [0, 1), equal bit for bit to `randomness.uniform` for these keys."""
    return unit_interval(bits_from_keys(keys, step, draw))
