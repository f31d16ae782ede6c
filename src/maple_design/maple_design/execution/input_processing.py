"""RM1.2's processing of `maple_controller.input_processing`, compiled, for one robot at a time.

`robot_inputs` equals `process_readings` for one robot, bit for bit: the vector sums and the
message buffer add in `numpy_order_sum`'s order (`jit.ordered_sum`), the counts are exact.
The state it keeps is the same as `InputState`'s, robot-major (`InputHistories`), updated in
place. Robots are read and written by index, never through array views (a view per robot
costs more than its sums).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from maple_controller.input_processing import (
    FLOOR_BLACK,
    FLOOR_GRAY,
    FLOOR_WHITE,
    GROUND_BLACK_BELOW,
    GROUND_HISTORY_STEPS,
    GROUND_MAJORITY_ABOVE,
    GROUND_WHITE_ABOVE,
    LIGHT_THRESHOLD,
    PROXIMITY_MAX_VALUE,
    RAB_BUFFER_STEPS,
)
from maple_controller.polar import unit_vectors
from maple_controller.reference_model import LABEL_ANGLES_RAD, NUM_PROXIMITY, SensorReadings
from maple_design.execution.jit import compiled, inlined, ordered_sum
from maple_design.execution.modules import (
    ATTRACTION_X_INPUT,
    ATTRACTION_Y_INPUT,
    FLOOR_INPUT,
    LIGHT_ANGLE_INPUT,
    LIGHT_VALUE_INPUT,
    NEIGHBOUR_COUNT_INPUT,
    NUM_MODULE_INPUTS,
    PROXIMITY_ANGLE_INPUT,
    PROXIMITY_VALUE_INPUT,
)

FloatArray = NDArray[np.float64]


class ReadingArrays(NamedTuple):
    """One step's `SensorReadings` of a batch, as the kernels take them (numba reads fields).

    Attributes:
        proximity: (B, N, 8) proximity readings.
        light: (B, N, 8) light readings.
        ground: (B, N, 3) ground readings.
        rab_received: (B, N, S) bool, a message from sender j this step.
        rab_range_cm: (B, N, S) its range, cm.
        rab_bearing_rad: (B, N, S) its bearing, rad.
    """

    proximity: FloatArray
    light: FloatArray
    ground: FloatArray
    rab_received: NDArray[np.bool_]
    rab_range_cm: FloatArray
    rab_bearing_rad: FloatArray


class InputHistories(NamedTuple):
    """The buffers input processing keeps per robot, robot-major, updated in place.

    Attributes:
        ground: (B, N, 2, 5) ground counts, black then white, oldest first.
        messages: (B, N, 2, 11) message buffer, forward then leftward attraction, oldest
            first.
    """

    ground: FloatArray
    messages: FloatArray


def label_units() -> FloatArray:
    """Return (8, 2) the [cos, sin] of the label angles, as `input_processing` computes them."""
    return np.ascontiguousarray(unit_vectors(LABEL_ANGLES_RAD))


def reading_arrays(readings: SensorReadings) -> ReadingArrays:
    """Return the arrays of one step's readings, as the kernels take them."""
    return ReadingArrays(readings.proximity, readings.light, readings.ground,
                         readings.rab_received, readings.rab_range_cm, readings.rab_bearing_rad)


def initial_histories(num_episodes: int, num_robots: int) -> InputHistories:
    """Return the (empty) input buffers of new robots: (B, N, 2, 5) and (B, N, 2, 11) zeros."""
    return InputHistories(np.zeros((num_episodes, num_robots, 2, GROUND_HISTORY_STEPS)),
                          np.zeros((num_episodes, num_robots, 2, RAB_BUFFER_STEPS)))


@compiled
def input_scratch(readings: ReadingArrays) -> tuple[FloatArray, FloatArray]:
    """Return the scratch `robot_inputs` writes: (2 max(8, S),) terms and (8,) inputs."""
    return (np.empty(2 * max(NUM_PROXIMITY, readings.rab_received.shape[2])),
            np.empty(NUM_MODULE_INPUTS))


@compiled
def _vector_sum(values: FloatArray, b: int, i: int, units: FloatArray, terms: FloatArray
                ) -> tuple[float, float]:
    """Return `polar.vector_sum` of robot (b, i)'s (B, N, K) readings (`terms`: scratch)."""
    count, second = values.shape[2], terms.size // 2
    for k in range(count):
        terms[k] = values[b, i, k] * units[k, 0]
        terms[second + k] = values[b, i, k] * units[k, 1]
    return ordered_sum(terms, 0, count), ordered_sum(terms, second, count)


@compiled
def _push(history: FloatArray, b: int, i: int, first: float, second: float) -> None:
    """Drop the oldest entry of robot (b, i)'s (B, N, 2, K) buffer and append (first, second)."""
    last = history.shape[3] - 1
    for component in range(2):
        for slot in range(last):
            history[b, i, component, slot] = history[b, i, component, slot + 1]
    history[b, i, 0, last], history[b, i, 1, last] = first, second


@compiled
def _floor(ground: FloatArray, b: int, i: int, history: FloatArray) -> float:
    """Push robot (b, i)'s ground counts into its buffer; return the majority floor."""
    black, white = 0.0, 0.0
    for k in range(ground.shape[2]):
        black += 1.0 if ground[b, i, k] < GROUND_BLACK_BELOW else 0.0
        white += 1.0 if ground[b, i, k] > GROUND_WHITE_ABOVE else 0.0
    _push(history, b, i, black, white)
    black, white = 0.0, 0.0
    for slot in range(history.shape[3]):
        black, white = black + history[b, i, 0, slot], white + history[b, i, 1, slot]
    if black > GROUND_MAJORITY_ABOVE:
        return FLOOR_BLACK
    return FLOOR_WHITE if white > GROUND_MAJORITY_ABOVE else FLOOR_GRAY


@compiled
def _messages(readings: ReadingArrays, b: int, i: int, robot_id: int, history: FloatArray,
              terms: FloatArray) -> float:
    """Push robot (b, i)'s messages into its buffer; return its neighbour count.

    As `input_processing.step_messages`: a message of its own id, or with bearing exactly 0,
    is dropped; the others add (1 / (1 + range_cm), bearing) in sender order.
    """
    received, range_cm, bearing = (readings.rab_received, readings.rab_range_cm,
                                   readings.rab_bearing_rad)
    senders, second = received.shape[2], terms.size // 2
    count = 0.0
    for j in range(senders):
        terms[j], terms[second + j] = 0.0, 0.0
        if received[b, i, j]:
            kept = j != robot_id and bearing[b, i, j] != 0.0
            count += 1.0 if kept else 0.0
            weight = 1.0 / (1.0 + range_cm[b, i, j]) if kept else 0.0
            terms[j] = weight * math.cos(bearing[b, i, j])
            terms[second + j] = weight * math.sin(bearing[b, i, j])
    _push(history, b, i, ordered_sum(terms, 0, senders),
          ordered_sum(terms, second, senders))
    return count


@compiled
def _polar(x: float, y: float) -> tuple[float, float]:
    """Return `polar.to_polar` of one vector: length and angle (rad)."""
    return math.sqrt(x * x + y * y), math.atan2(y, x)


@inlined
def robot_inputs(readings: ReadingArrays, robot_id: int, b: int, i: int,
                 ground_history: FloatArray, rab_history: FloatArray, units: FloatArray,
                 terms: FloatArray, inputs: FloatArray) -> None:
    """Write robot (b, i)'s module inputs of this step and update its buffers in place.

    Args:
        readings: this step's readings (`reading_arrays`).
        robot_id: the robot's id, its index on the sender axis.
        b: the robot's episode in the readings and buffers.
        i: the robot.
        ground_history: (B, N, 2, 5) ground counts (`initial_histories`).
        rab_history: (B, N, 2, 11) message buffer (`initial_histories`), C-contiguous.
        units: (8, 2) `label_units`.
        terms: `input_scratch`'s terms.
        inputs: (8,) out, the robot's module inputs (`modules.*_INPUT`).
    """
    proximity, light, ground = readings.proximity, readings.light, readings.ground
    length, angle = _polar(*_vector_sum(proximity, b, i, units, terms))
    inputs[PROXIMITY_VALUE_INPUT] = PROXIMITY_MAX_VALUE if length > PROXIMITY_MAX_VALUE \
        else length
    inputs[PROXIMITY_ANGLE_INPUT] = angle
    seen = False
    for k in range(light.shape[2]):
        seen = seen or light[b, i, k] > LIGHT_THRESHOLD
    light_x, light_y = _vector_sum(light, b, i, units, terms)
    inputs[LIGHT_VALUE_INPUT] = 1.0 if seen else 0.0
    inputs[LIGHT_ANGLE_INPUT] = math.atan2(light_y, light_x) if seen else 0.0
    inputs[FLOOR_INPUT] = _floor(ground, b, i, ground_history)
    inputs[NEIGHBOUR_COUNT_INPUT] = _messages(readings, b, i, robot_id, rab_history, terms)
    steps = rab_history.shape[3]
    flat = rab_history.reshape(-1)
    start = (b * rab_history.shape[1] + i) * 2 * steps
    inputs[ATTRACTION_X_INPUT] = ordered_sum(flat, start, steps)
    inputs[ATTRACTION_Y_INPUT] = ordered_sum(flat, start + steps, steps)
