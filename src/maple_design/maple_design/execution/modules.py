"""The conditions and behaviours of `maple_controller.modules`, compiled, for one robot at a time.

Each function equals its batched twin (`conditions.condition_probability`,
`behaviours.run_behaviours_by_code`) element for element, bit for bit: the same float64
expressions in the same order. A robot's module inputs are one row of the (B, N, 8) array
`input_processing` writes, indexed by the `*_INPUT` constants (named after `ModuleInputs`'
fields).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from maple_controller.input_processing import MODULE_INPUT_FIELDS
from maple_controller.modules.behaviours import (
    ATTRACTION_OBSTACLE_GAIN,
    EXPLORATION_SPEED_M_S,
    FRONT_HALF_ANGLE_RAD,
    MIN_VECTOR_LENGTH,
    OBSTACLE_GAIN,
)
from maple_controller.modules.catalogue import Behaviour, Condition, ModuleProfile
from maple_controller.modules.conditions import (
    GRAY_FLOOR_ABOVE,
    NO_FLOOR_CONDITION,
    UNSIGNED_WRAP,
    WHITE_FLOOR_FROM,
)
from maple_controller.polar import TWO_PI
from maple_controller.reference_model import MAX_WHEEL_SPEED_M_S
from maple_design.execution.jit import compiled, uniform_from_step_key

FloatArray = NDArray[np.float64]

PROXIMITY_VALUE_INPUT = MODULE_INPUT_FIELDS.index('proximity_value')
PROXIMITY_ANGLE_INPUT = MODULE_INPUT_FIELDS.index('proximity_angle_rad')
LIGHT_VALUE_INPUT = MODULE_INPUT_FIELDS.index('light_value')
LIGHT_ANGLE_INPUT = MODULE_INPUT_FIELDS.index('light_angle_rad')
FLOOR_INPUT = MODULE_INPUT_FIELDS.index('floor')
NEIGHBOUR_COUNT_INPUT = MODULE_INPUT_FIELDS.index('neighbour_count')
ATTRACTION_X_INPUT = MODULE_INPUT_FIELDS.index('attraction_x')
ATTRACTION_Y_INPUT = MODULE_INPUT_FIELDS.index('attraction_y')
NUM_MODULE_INPUTS = len(MODULE_INPUT_FIELDS)
"""A robot's module inputs: one float64 per `ModuleInputs` field, at that field's index (the
neighbour count as float64: exact). The kernels read them by these names, never by number."""

_EXPLORATION, _STOP, _PHOTOTAXIS, _ANTI_PHOTOTAXIS, _ATTRACTION, _REPULSION = (
    int(behaviour) for behaviour in Behaviour)
(_BLACK_FLOOR, _GRAY_FLOOR, _WHITE_FLOOR, _NEIGHBOUR_COUNT, _INVERTED_NEIGHBOUR_COUNT,
 _FIXED_PROBABILITY) = (int(condition) for condition in Condition)
_FIRST_TURN_DRAW = np.uint64(0)


class ProfileValues(NamedTuple):
    """A `ModuleProfile` as the kernels take it (no None: `has_cos_floor` says if there is one).

    Attributes:
        obstacle_threshold: see `ModuleProfile`.
        has_cos_floor: the profile floors cos(theta).
        cos_floor: that floor (0 without one).
        repulsion_scales_with_alpha: see `ModuleProfile`.
        unsigned_neighbour_arithmetic: see `ModuleProfile`.
        black_floor_threshold: see `ModuleProfile`.
    """

    obstacle_threshold: float
    has_cos_floor: bool
    cos_floor: float
    repulsion_scales_with_alpha: bool
    unsigned_neighbour_arithmetic: bool
    black_floor_threshold: float


def profile_values(profile: ModuleProfile) -> ProfileValues:
    """Return a module profile as the kernels take it."""
    return ProfileValues(
        float(profile.obstacle_threshold), profile.cos_floor is not None,
        0.0 if profile.cos_floor is None else float(profile.cos_floor),
        bool(profile.repulsion_scales_with_alpha), bool(profile.unsigned_neighbour_arithmetic),
        float(profile.black_floor_threshold))


@compiled
def numpy_maximum(first: float, second: float) -> float:
    """Return `numpy.maximum(first, second)`: the larger, NaN if either is NaN."""
    if math.isnan(first) or first >= second:
        return first
    return second


@compiled
def floor_condition(floor: float, profile: ProfileValues) -> int:
    """Return `conditions.floor_condition` of one floor value."""
    if floor <= profile.black_floor_threshold:
        return _BLACK_FLOOR
    if floor >= WHITE_FLOOR_FROM:
        return _WHITE_FLOOR
    return _GRAY_FLOOR if floor > GRAY_FLOOR_ABOVE else NO_FLOOR_CONDITION


@compiled
def neighbour_count_probability(inputs: FloatArray, p: float, w: float,
                                profile: ProfileValues) -> float:
    """Return `conditions.neighbour_count_probability` of one robot's inputs."""
    difference = np.trunc(p) - inputs[NEIGHBOUR_COUNT_INPUT]
    if profile.unsigned_neighbour_arithmetic and difference < 0.0:
        difference = difference + UNSIGNED_WRAP
    return 1.0 / (1.0 + math.exp(w * difference))


@compiled
def condition_probability(code: int, inputs: FloatArray, p: float, w: float,
                          profile: ProfileValues) -> float:
    """Return `conditions.condition_probability` of one condition for one robot."""
    if code == _NEIGHBOUR_COUNT:
        return neighbour_count_probability(inputs, p, w, profile)
    if code == _INVERTED_NEIGHBOUR_COUNT:
        return 1.0 - neighbour_count_probability(inputs, p, w, profile)
    if code == _FIXED_PROBABILITY or code == floor_condition(inputs[FLOOR_INPUT], profile):
        return p
    return 0.0


@compiled
def fires(code: int, inputs: FloatArray, p: float, w: float, profile: ProfileValues,
          key: np.uint64, draw: int) -> bool:
    """Return whether a condition fires: its draw `draw` on the step key `key` is below it."""
    probability = condition_probability(code, inputs, p, w, profile)
    return uniform_from_step_key(key, np.uint64(draw)) < probability


@compiled
def explore(inputs: FloatArray, parameter: float, turn_steps_left: int, turn_left: bool,
            turn_key: np.uint64, profile: ProfileValues) -> tuple[float, float, int, bool]:
    """Return `behaviours._explore_pair` of one robot: left, right (m/s) and the new state."""
    turning = turn_steps_left > 0
    angle = inputs[PROXIMITY_ANGLE_INPUT]
    detected = not turning and (inputs[PROXIMITY_VALUE_INPUT] >= profile.obstacle_threshold
                                and abs(angle) <= FRONT_HALF_ANGLE_RAD)
    if turning:
        steps_left, new_turn_left = turn_steps_left - 1, turn_left
        spin = -EXPLORATION_SPEED_M_S if turn_left else EXPLORATION_SPEED_M_S
        return spin, -spin, steps_left, new_turn_left
    if detected:
        tau = np.int64(parameter)
        draw = uniform_from_step_key(turn_key, _FIRST_TURN_DRAW)
        drawn = max(1, min(np.int64(math.floor(draw * np.float64(tau))), tau - 1))
        return EXPLORATION_SPEED_M_S, EXPLORATION_SPEED_M_S, drawn, angle < 0.0
    return EXPLORATION_SPEED_M_S, EXPLORATION_SPEED_M_S, 0, turn_left


@compiled
def wheel_pair_from_vector(x: float, y: float, profile: ProfileValues) -> tuple[float, float]:
    """Return `polar.wheel_pair_from_vector` of one vector: left and right, m/s."""
    length = math.sqrt(x * x + y * y)
    angle = math.atan2(y, x)
    theta = angle + TWO_PI if angle < 0.0 else angle
    cosine = math.cos(theta)
    if profile.has_cos_floor:
        cosine = numpy_maximum(profile.cos_floor, cosine)
    moving = length != 0.0
    on_left = moving and theta > 0.0 and theta < math.pi
    left = cosine if on_left else 1.0
    right = 1.0 if on_left else cosine
    fastest = numpy_maximum(abs(left), abs(right))
    scale = MAX_WHEEL_SPEED_M_S / fastest if moving else 0.0
    return left * scale, right * scale


@compiled
def steer(code: int, inputs: FloatArray, parameter: float,
          profile: ProfileValues) -> tuple[float, float]:
    """Return `behaviours.steering_wheels` of one robot running one vector behaviour (2-5)."""
    if code <= _ANTI_PHOTOTAXIS:
        value, angle = inputs[LIGHT_VALUE_INPUT], inputs[LIGHT_ANGLE_INPUT]
        source_x, source_y = value * math.cos(angle), value * math.sin(angle)
    else:
        alpha = np.trunc(parameter)
        source_x = alpha * inputs[ATTRACTION_X_INPUT]
        source_y = alpha * inputs[ATTRACTION_Y_INPUT]
        if profile.repulsion_scales_with_alpha:
            scale = alpha if code == _REPULSION else 1.0
            source_x, source_y = scale * source_x, scale * source_y
    if code == _REPULSION or code == _ANTI_PHOTOTAXIS:
        source_x, source_y = -source_x, -source_y
    gain = ATTRACTION_OBSTACLE_GAIN if code == _ATTRACTION else OBSTACLE_GAIN
    value, angle = inputs[PROXIMITY_VALUE_INPUT], inputs[PROXIMITY_ANGLE_INPUT]
    x = source_x - gain * (value * math.cos(angle))
    y = source_y - gain * (value * math.sin(angle))
    if math.sqrt(x * x + y * y) < MIN_VECTOR_LENGTH:
        x, y = 1.0, 0.0
    return wheel_pair_from_vector(x, y, profile)


@compiled
def run_behaviour(code: int, inputs: FloatArray, parameter: float, turn_steps_left: int,
                  turn_left: bool, turn_key: np.uint64, profile: ProfileValues
                  ) -> tuple[float, float, int, bool]:
    """Return `behaviours.run_behaviours_by_code` of one robot: left, right and the new state.

    Args:
        code: the `Behaviour` code (`NO_MODULE`, and stop, give 0 wheels).
        inputs: (8,) the robot's module inputs.
        parameter: the behaviour's parameter.
        turn_steps_left: the behaviour state.
        turn_left: the behaviour state.
        turn_key: the robot's step key on `Stream.EXPLORATION_TURN_STEPS`.
        profile: the module profile.
    """
    if code == _EXPLORATION:
        return explore(inputs, parameter, turn_steps_left, turn_left, turn_key, profile)
    if code >= _PHOTOTAXIS:
        left, right = steer(code, inputs, parameter, profile)
        return left, right, turn_steps_left, turn_left
    return 0.0, 0.0, turn_steps_left, turn_left
