"""EvoStick's single-layer network as a value: 24 inputs, 2 outputs, 50 weights.

The output k (0 left wheel, 1 right wheel) is sigmoid(sum_i w[k, i] * x_i + b_k), mapped
linearly to [-0.12, 0.12] m/s. `weights` holds the 48 input weights row by row (output 0's
24, then output 1's 24) followed by the two biases b_0, b_1.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from maple_controller.software.parameters import LocatedError
from maple_controller.user_input import excerpt

INPUT_NAMES: tuple[str, ...] = (
    *(f'proximity_{k}' for k in range(8)), *(f'light_{k}' for k in range(8)),
    *(f'ground_{k}' for k in range(3)), 'rab_count',
    *(f'rab_projection_{k}' for k in range(4)))
"""The 24 inputs, in order: 8 proximity, 8 light, 3 ground, n and V_d on four unit vectors."""
FIRST_PROXIMITY_INPUT = INPUT_NAMES.index('proximity_0')
FIRST_LIGHT_INPUT = INPUT_NAMES.index('light_0')
FIRST_GROUND_INPUT = INPUT_NAMES.index('ground_0')
NEIGHBOUR_COUNT_INPUT = INPUT_NAMES.index('rab_count')
FIRST_PROJECTION_INPUT = INPUT_NAMES.index('rab_projection_0')
"""Where each group of `INPUT_NAMES` starts: the forward passes index inputs by these names."""
OUTPUT_NAMES: tuple[str, ...] = ('left_wheel', 'right_wheel')
NUM_INPUTS = len(INPUT_NAMES)
NUM_OUTPUTS = len(OUTPUT_NAMES)
NUM_WEIGHTS = NUM_INPUTS * NUM_OUTPUTS + NUM_OUTPUTS
WEIGHT_BOUND = 5.0
"""Every weight and bias lies in [-5, 5]."""


class NetworkError(LocatedError):
    """A malformed network. Names the weight at fault."""


@dataclass(frozen=True)
class NeuralNetwork:
    """An EvoStick network.

    Attributes:
        weights: 50 finite reals in [-5, 5]: (2, 24) input weights row-major, then 2 biases.

    Raises:
        NetworkError: naming the count or the first weight at fault, e.g.
            'weights[7]: expected a real in [-5, 5], got 6.5'.
    """

    weights: tuple[float, ...]

    def __post_init__(self) -> None:
        """Check the count and range of the weights; store them as floats."""
        if not isinstance(self.weights, tuple) or len(self.weights) != NUM_WEIGHTS:
            count = len(self.weights) if isinstance(self.weights, tuple) else self.weights
            raise NetworkError(
                'weights', f'expected a tuple of {NUM_WEIGHTS} weights, got {excerpt(count)}')
        for index, weight in enumerate(self.weights):
            problem = weight_problem(weight)
            if problem:
                raise NetworkError(f'weights[{index}]', problem)
        object.__setattr__(self, 'weights', tuple(float(weight) for weight in self.weights))

    @property
    def input_weights(self) -> tuple[tuple[float, ...], ...]:
        """The (2, 24) input weights: one row per output."""
        return tuple(self.weights[k * NUM_INPUTS:(k + 1) * NUM_INPUTS] for k in range(NUM_OUTPUTS))

    @property
    def biases(self) -> tuple[float, ...]:
        """The two biases, left wheel first."""
        return self.weights[NUM_INPUTS * NUM_OUTPUTS:]


def weight_problem(weight: object) -> str | None:
    """Return what is wrong with a weight, or None when it is a real in [-5, 5]."""
    expected = f'expected a real in [-{WEIGHT_BOUND:g}, {WEIGHT_BOUND:g}], got {excerpt(weight)}'
    if isinstance(weight, bool) or not isinstance(weight, (int, float)):
        return expected
    if not math.isfinite(weight) or not -WEIGHT_BOUND <= weight <= WEIGHT_BOUND:
        return expected
    return None
