"""Uniform draws from stream keys, as the sensors' noise kernels make them, for tests."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from maple_controller.randomness import bits_from_keys, unit_interval


def uniform_from_keys(keys: NDArray[np.uint64], step: ArrayLike, draw: ArrayLike = 0
                      ) -> NDArray[np.float64]:
    """Float64 numbers in [0, 1), equal bit for bit to `randomness.uniform` for these keys."""
    return unit_interval(bits_from_keys(keys, step, draw))
