"""EvoStick networks run robot by robot in a compiled loop, input processing included.

As `maple_controller.execution.networks.step`, bit for bit: the 24 inputs (raw readings, the
squashed neighbour count, the projections of the attraction vector), each output the
sigmoid of the bias plus the weighted inputs added in input order, mapped to m/s.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from maple_controller.execution.networks.step import PROJECTION_ANGLES_RAD
from maple_controller.reference_model import MAX_WHEEL_SPEED_M_S
from maple_controller.software import neural_network
from maple_controller.software.neural_network import NUM_INPUTS
from maple_design.execution.input_processing import (
    FloatArray,
    input_scratch,
    InputHistories,
    ReadingArrays,
    robot_inputs,
)
from maple_design.execution.jit import compiled
from maple_design.execution.modules import (
    ATTRACTION_X_INPUT,
    ATTRACTION_Y_INPUT,
    NEIGHBOUR_COUNT_INPUT,
    numpy_maximum,
    ProfileValues,
)

IntArray = NDArray[np.int64]
_FIRST_PROXIMITY, _FIRST_LIGHT, _FIRST_GROUND = (neural_network.FIRST_PROXIMITY_INPUT,
                                                 neural_network.FIRST_LIGHT_INPUT,
                                                 neural_network.FIRST_GROUND_INPUT)
_SQUASHED_COUNT = neural_network.NEIGHBOUR_COUNT_INPUT
_FIRST_PROJECTION = neural_network.FIRST_PROJECTION_INPUT
"""Where the network inputs go (`INPUT_NAMES`); `NEIGHBOUR_COUNT_INPUT` is a module input's."""


class NetworkTables(NamedTuple):
    """What the kernel reads of `CompiledNetworks`, K episodes, and the projection directions.

    Attributes:
        input_weights: (K, 2, 24) each output's input weights.
        biases: (K, 2) each output's bias.
        projections: (4, 2) `projection_units`.
    """

    input_weights: FloatArray
    biases: FloatArray
    projections: FloatArray


def projection_units() -> FloatArray:
    """Return (4, 2) the [cos, sin] of the projection angles, as `networks.step` computes them."""
    return np.array([[math.cos(angle), math.sin(angle)] for angle in PROJECTION_ANGLES_RAD])


@compiled
def _network_input(readings: ReadingArrays, b: int, i: int, inputs: FloatArray,
                   projections: FloatArray, network_input: FloatArray) -> None:
    """Write robot (b, i)'s 24 network inputs (`networks.step.network_inputs`)."""
    for k in range(readings.proximity.shape[2]):
        network_input[_FIRST_PROXIMITY + k] = readings.proximity[b, i, k]
    for k in range(readings.light.shape[2]):
        network_input[_FIRST_LIGHT + k] = readings.light[b, i, k]
    for k in range(readings.ground.shape[2]):
        network_input[_FIRST_GROUND + k] = readings.ground[b, i, k]
    network_input[_SQUASHED_COUNT] = 1.0 - 2.0 / (1.0 + math.exp(inputs[NEIGHBOUR_COUNT_INPUT]))
    for k in range(projections.shape[0]):
        projection = (inputs[ATTRACTION_X_INPUT] * projections[k, 0]
                      + inputs[ATTRACTION_Y_INPUT] * projections[k, 1])
        network_input[_FIRST_PROJECTION + k] = numpy_maximum(0.0, projection)


@compiled
def _wheel_speed(weights: FloatArray, bias: float, network_input: FloatArray) -> float:
    """Return one output's wheel speed in m/s (`networks.step.network_wheel_speeds`)."""
    activation = bias + weights[0] * network_input[0]
    for k in range(1, network_input.size):
        activation = activation + weights[k] * network_input[k]
    output = 1.0 / (1.0 + math.exp(-activation))
    return 2.0 * MAX_WHEEL_SPEED_M_S * output - MAX_WHEEL_SPEED_M_S


@compiled
def step_networks(readings: ReadingArrays, robot_ids: IntArray, episodes: IntArray,
                  histories: InputHistories, units: FloatArray,
                  profile: ProfileValues, keys: NDArray[np.uint64], step: np.uint64,
                  tables: NetworkTables, state: tuple, wheels: FloatArray) -> None:
    """Run one step of the K episodes of a batch that run networks.

    The arguments are those of `trees.step_maple_trees`; networks draw nothing, read no
    profile and remember nothing, so `profile`, `keys`, `step` and `state` go unused.

    Args:
        readings: as `trees.step_maple_trees`.
        robot_ids: as `trees.step_maple_trees`.
        episodes: as `trees.step_maple_trees`.
        histories: as `trees.step_maple_trees`.
        units: as `trees.step_maple_trees`.
        profile: unused.
        keys: unused ((0, K, N): no streams).
        step: unused.
        tables: the `NetworkTables` of these episodes.
        state: unused (empty).
        wheels: (B, N, 2) out, the wheel speeds of these episodes' robots, m/s.
    """
    input_weights, biases, projections = tables.input_weights, tables.biases, tables.projections
    terms, inputs = input_scratch(readings)
    network_input = np.empty(NUM_INPUTS)
    for k in range(episodes.size):
        b = episodes[k]
        for i in range(robot_ids.shape[1]):
            robot_inputs(readings, robot_ids[b, i], b, i, histories.ground, histories.messages,
                         units, terms, inputs)
            _network_input(readings, b, i, inputs, projections, network_input)
            for wheel in range(2):
                wheels[b, i, wheel] = _wheel_speed(input_weights[k, wheel], biases[k, wheel],
                                                   network_input)
