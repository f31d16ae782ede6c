"""Vectorised EvoStick forward pass over (B, N) robots.

The network is described in docs/reference-model.md, "Architectures". The 24 inputs, in
`software.neural_network.INPUT_NAMES` order (the reference leaves the scaling open; this is
the choice, taken from the demiurge e-puck NEAT controllers that EvoStick's
Francesca et al. 2014 description matches):

- 0-7: the 8 raw proximity readings of this step, in [0, 1], at the label angles;
- 8-15: the 8 raw light readings of this step, in [0, 1];
- 16-18: the 3 raw ground readings of this step, in [0, 1];
- 19: the neighbour count n of RM1.2 (distinct senders this step) squashed as
  1 - 2 / (1 + exp(n)), in [0, 1) (0 with no neighbour, 0.76 with 2, 0.99 with 5);
- 20-23: the projections max(0, V_d . u_k) of V_d, the attraction vector to the buffered
  neighbours for alpha = 1 (RM1.2's `GetAttractionVectorToNeighbors(1)`), on the unit
  vectors u_k at angles pi (2k + 1) / 4, i.e. 45, 135, 225 and 315 degrees.

Output k is sigmoid(b_k + sum_i w[k, i] x_i), added up in input order 0..23 by elementwise
operations (no BLAS, so the result of one robot is bitwise independent of the batch),
mapped linearly from [0, 1] to [-0.12, 0.12] m/s: v = 0.24 s - 0.12. Left wheel first.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import ClassVar

import numpy as np

from maple_controller.execution.executor import CompiledExecutor, ExecutorError, StepPlan
from maple_controller.execution.networks.compile import CompiledNetworks
from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.catalogue import ModuleProfile
from maple_controller.randomness import StepDraws, Stream
from maple_controller.reference_model import MAX_WHEEL_SPEED_M_S, SensorReadings
from maple_controller.software.neural_network import (
    FIRST_GROUND_INPUT,
    FIRST_LIGHT_INPUT,
    FIRST_PROJECTION_INPUT,
    FIRST_PROXIMITY_INPUT,
    NEIGHBOUR_COUNT_INPUT,
    NUM_INPUTS,
)
from maple_controller.validation import FloatArray

PROJECTION_ANGLES_RAD: tuple[float, ...] = tuple(math.pi * (2 * k + 1) / 4 for k in range(4))
"""Directions of the four unit vectors V_d is projected on."""

_PROJECTION_COS = np.array([math.cos(angle) for angle in PROJECTION_ANGLES_RAD])[:, None, None]
_PROJECTION_SIN = np.array([math.sin(angle) for angle in PROJECTION_ANGLES_RAD])[:, None, None]


def squashed_neighbour_count(neighbour_count: FloatArray) -> FloatArray:
    """Return 1 - 2 / (1 + exp(n)), the network's neighbour-count input.

    Args:
        neighbour_count: (...) neighbour counts n >= 0.

    Returns:
        (...) float64 in [0, 1).
    """
    return 1.0 - 2.0 / (1.0 + np.exp(np.asarray(neighbour_count, dtype=np.float64)))


def network_inputs(readings: SensorReadings, inputs: ModuleInputs) -> FloatArray:
    """Return the 24 network inputs of every robot, input-major (see the module docstring).

    Args:
        readings: this step's raw readings of (B, N) robots.
        inputs: this step's (B, N) module inputs (neighbour count and attraction vector).

    Returns:
        (24, B, N) float64: input i of every robot is the (B, N) slice i.
    """
    batch = np.shape(inputs.attraction_x)
    network_input = np.empty((NUM_INPUTS, *batch))
    for start, raw in ((FIRST_PROXIMITY_INPUT, readings.proximity),
                       (FIRST_LIGHT_INPUT, readings.light), (FIRST_GROUND_INPUT, readings.ground)):
        network_input[start:start + raw.shape[-1]] = raw.transpose(2, 0, 1)
    network_input[NEIGHBOUR_COUNT_INPUT] = squashed_neighbour_count(inputs.neighbour_count)
    np.maximum(0.0, inputs.attraction_x * _PROJECTION_COS + inputs.attraction_y * _PROJECTION_SIN,
               out=network_input[FIRST_PROJECTION_INPUT:])
    return network_input


def network_wheel_speeds(networks: CompiledNetworks, network_input: FloatArray) -> FloatArray:
    """Return the wheel speeds the networks output for their inputs.

    Args:
        networks: the compiled batch.
        network_input: (24, B, N) float64 inputs from `network_inputs`.

    Returns:
        (B, N, 2) float64 [left, right] wheel speeds in m/s, in [-0.12, 0.12].
    """
    # (24, 2, B, N): every w[k, i] x_i at once, input-major; then added up in input order,
    # each addition over whole contiguous (2, B, N) slices.
    terms = networks.input_weights.transpose(2, 1, 0)[..., None] * network_input[:, None]
    activation = networks.biases.T[..., None] + terms[0]
    for term in terms[1:]:
        activation = activation + term
    with np.errstate(over='ignore'):
        output = 1.0 / (1.0 + np.exp(-activation))
    return (2.0 * MAX_WHEEL_SPEED_M_S * output - MAX_WHEEL_SPEED_M_S).transpose(1, 2, 0)


def step_networks(networks: CompiledNetworks, readings: SensorReadings,
                  inputs: ModuleInputs) -> FloatArray:
    """Run every robot's network once: `network_wheel_speeds` of `network_inputs`.

    Args:
        networks: the compiled batch.
        readings: this step's raw readings of (B, N) robots.
        inputs: this step's (B, N) module inputs.

    Returns:
        (B, N, 2) float64 [left, right] wheel speeds in m/s.
    """
    return network_wheel_speeds(networks, network_inputs(readings, inputs))


@dataclass(frozen=True, eq=False)
class NetworkExecutor(CompiledExecutor[CompiledNetworks]):
    """The networks' forward pass behind the `Executor` protocol (no state, no draws)."""

    streams: ClassVar[tuple[Stream, ...]] = ()
    reads_sensors: ClassVar[bool] = True

    def initial_state(self, num_robots: int) -> None:
        """Networks remember nothing between steps."""
        return None

    def plan(self, readings: SensorReadings | None, inputs: ModuleInputs, state: None,
             draws: StepDraws | None, profile: ModuleProfile) -> StepPlan:
        """Run the networks (`step_networks`); the plan calls no behaviour."""
        if readings is None:
            raise ExecutorError('networks read the raw sensors: expected readings, got None')
        wheels = step_networks(self.compiled, readings, inputs)
        return StepPlan(None, lambda _: (wheels, None))
