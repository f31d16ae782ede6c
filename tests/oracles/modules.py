"""Per-module reference versions of the six conditions and six behaviours, for tests only.

Each condition and behaviour written on its own, as the reference writes it (facts a.0-a.2, b),
so that the table-driven passes the product runs (`condition_probability`,
`run_behaviours_by_code`) can be checked against them element for element.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.behaviours import (
    ATTRACTION_OBSTACLE_GAIN,
    attraction_vector,
    BehaviourOutput,
    BehaviourState,
    explore,
    MIN_VECTOR_LENGTH,
    OBSTACLE_GAIN,
)
from maple_controller.modules.catalogue import Behaviour, Condition, ModuleProfile
from maple_controller.modules.conditions import (
    GRAY_FLOOR_ABOVE,
    neighbour_count_probability,
    WHITE_FLOOR_FROM,
)
from maple_controller.polar import from_polar, wheel_pair_from_vector
from maple_controller.randomness import Stream, uniform
from maple_controller.validation import BoolArray, FloatArray


def _proximity_vector(inputs: ModuleInputs) -> tuple[FloatArray, FloatArray]:
    return from_polar(inputs.proximity_value, inputs.proximity_angle_rad)


def _light_vector(inputs: ModuleInputs) -> tuple[FloatArray, FloatArray]:
    return from_polar(inputs.light_value, inputs.light_angle_rad)


def _steer_pair(x: FloatArray, y: FloatArray, profile: ModuleProfile
                ) -> tuple[FloatArray, FloatArray]:
    short = np.sqrt(x * x + y * y) < MIN_VECTOR_LENGTH
    return wheel_pair_from_vector(
        np.where(short, 1.0, x), np.where(short, 0.0, y), profile.cos_floor)


ProbabilityFunction = Callable[[ModuleInputs, FloatArray, FloatArray, ModuleProfile], FloatArray]
"""(inputs, p, w, profile) -> (...) float64 probability that the condition fires."""


def black_floor_probability(
    inputs: ModuleInputs, p: FloatArray, w: FloatArray, profile: ModuleProfile,
) -> FloatArray:
    """Return p where the floor value is at most the profile's black threshold, else 0.

    Args:
        inputs: module inputs, shape (...).
        p: (...) float64 in [0, 1], the parameter beta.
        w: unused (the signature is shared by all conditions).
        profile: the module profile (black threshold 0.1 or 0.01: both mean g = 0).

    Returns:
        (...) float64 probability.
    """
    return np.where(inputs.floor <= profile.black_floor_threshold, p, 0.0)


def gray_floor_probability(
    inputs: ModuleInputs, p: FloatArray, w: FloatArray, profile: ModuleProfile,
) -> FloatArray:
    """Return p where 0.1 < floor value < 0.95 (that is, g = 0.5), else 0. Args as black."""
    gray = (inputs.floor > GRAY_FLOOR_ABOVE) & (inputs.floor < WHITE_FLOOR_FROM)
    return np.where(gray, p, 0.0)


def white_floor_probability(
    inputs: ModuleInputs, p: FloatArray, w: FloatArray, profile: ModuleProfile,
) -> FloatArray:
    """Return p where the floor value is >= 0.95 (g = 1), else 0. Args as black."""
    return np.where(inputs.floor >= WHITE_FLOOR_FROM, p, 0.0)


def inverted_neighbour_count_probability(
    inputs: ModuleInputs, p: FloatArray, w: FloatArray, profile: ModuleProfile,
) -> FloatArray:
    """Return 1 - z(n); see `neighbour_count_probability` for the arguments."""
    return 1.0 - neighbour_count_probability(inputs, p, w, profile)


def fixed_probability(
    inputs: ModuleInputs, p: FloatArray, w: FloatArray, profile: ModuleProfile,
) -> FloatArray:
    """Return p, whatever the inputs. Args as black (only p is used, its shape kept)."""
    values = np.asarray(p, dtype=np.float64)
    return np.broadcast_to(values, np.broadcast_shapes(values.shape, np.shape(inputs.floor)))


def probability_function(condition: Condition) -> ProbabilityFunction:
    """Return the probability function of a condition."""
    functions: tuple[ProbabilityFunction, ...] = (
        black_floor_probability, gray_floor_probability, white_floor_probability,
        neighbour_count_probability, inverted_neighbour_count_probability, fixed_probability)
    return functions[int(Condition(condition))]


def bernoulli(
    probability: FloatArray, seeds: ArrayLike, robot_ids: ArrayLike, step: int, draw: ArrayLike,
) -> BoolArray:
    """Return one keyed Bernoulli draw per robot: u < probability, u uniform in [0, 1).

    So probability 0 never fires and probability 1 always does.

    Args:
        probability: (...) float64 in [0, 1].
        seeds: episode seed of each robot, broadcastable to (...), e.g. (B, 1).
        robot_ids: (...) int robot ids.
        step: the control step.
        draw: int or (...) ints, the evaluation slot (see the module docstring).

    Returns:
        (...) bool.
    """
    return uniform(seeds, Stream.CONDITION_PROBABILITY, robot_ids, step, draw) < probability


def evaluate_condition(
    condition: Condition, inputs: ModuleInputs, p: FloatArray, w: FloatArray,
    seeds: ArrayLike, robot_ids: ArrayLike, step: int, draw: ArrayLike,
    profile: ModuleProfile,
) -> BoolArray:
    """Return whether `condition` fires for each robot this step.

    Args:
        condition: which of the six.
        inputs: module inputs, shape (...), e.g. (B, N).
        p: (...) float64, the parameter `p` (beta, or xi for the neighbour counts).
        w: (...) float64, the parameter `w` (eta; ignored by the other conditions).
        seeds: episode seed of each robot, broadcastable to (...), e.g. (B, 1).
        robot_ids: (...) int robot ids.
        step: the control step.
        draw: int or (...) ints, the evaluation slot (see the module docstring).
        profile: the module profile.

    Returns:
        (...) bool.
    """
    probability = probability_function(condition)(inputs, p, w, profile)
    return bernoulli(probability, seeds, robot_ids, step, draw)


BehaviourFunction = Callable[
    [ModuleInputs, FloatArray, BehaviourState, ArrayLike, ArrayLike, int, ModuleProfile],
    BehaviourOutput,
]
"""(inputs, parameter, state, seeds, robot_ids, step, profile) -> output; see `exploration`."""


def exploration(
    inputs: ModuleInputs, parameter: FloatArray, state: BehaviourState, seeds: ArrayLike,
    robot_ids: ArrayLike, step: int, profile: ModuleProfile,
) -> BehaviourOutput:
    """Random walk: straight ahead, and on an obstacle in front turn in place (facts a.2).

    On the step that sees the obstacle the robot still drives straight; it draws k and
    then turns for max(1, k) steps, to the left (-v, +v) if the obstacle's angle is < 0
    and to the right (+v, -v) otherwise. It does not look for obstacles while turning.

    Args:
        inputs: module inputs, shape (...).
        parameter: (...) the parameter tau (`rwm`), integers in [1, 100].
        state: the behaviour state, shape (...).
        seeds: episode seed of each robot, broadcastable to (...), e.g. (B, 1).
        robot_ids: (...) int robot ids (the key of the random draws).
        step: the control step.
        profile: the module profile (obstacle threshold).

    Returns:
        Wheel speeds (..., 2) in m/s and the new state.
    """
    draw = uniform(seeds, Stream.EXPLORATION_TURN_STEPS, robot_ids, step)
    return explore(inputs, parameter, state, draw, profile)


def stop(
    inputs: ModuleInputs, parameter: FloatArray, state: BehaviourState, seeds: ArrayLike,
    robot_ids: ArrayLike, step: int, profile: ModuleProfile,
) -> BehaviourOutput:
    """Both wheels 0 (facts a.1). Arguments as for `exploration`; only the shape is used."""
    shape = np.shape(inputs.proximity_value)
    return BehaviourOutput(np.zeros((*shape, 2)), state)


def steer(x: FloatArray, y: FloatArray, profile: ModuleProfile) -> FloatArray:
    """Return wheel speeds towards (x, y), straight ahead if it is shorter than 0.1 (facts a.0).

    Args:
        x: (...) float64 forward components.
        y: (...) float64 leftward components.
        profile: the module profile (cos floor).

    Returns:
        (..., 2) float64 [left, right] wheel speeds, m/s.
    """
    return np.stack(_steer_pair(x, y, profile), axis=-1)


def phototaxis(
    inputs: ModuleInputs, parameter: FloatArray, state: BehaviourState, seeds: ArrayLike,
    robot_ids: ArrayLike, step: int, profile: ModuleProfile,
) -> BehaviourOutput:
    """Towards the light and away from obstacles: v = L - 5 P (facts a.1).

    Arguments and result as for `exploration`; the parameter is unused.
    """
    light_x, light_y = _light_vector(inputs)
    prox_x, prox_y = _proximity_vector(inputs)
    wheels = steer(light_x - OBSTACLE_GAIN * prox_x, light_y - OBSTACLE_GAIN * prox_y, profile)
    return BehaviourOutput(wheels, state)


def anti_phototaxis(
    inputs: ModuleInputs, parameter: FloatArray, state: BehaviourState, seeds: ArrayLike,
    robot_ids: ArrayLike, step: int, profile: ModuleProfile,
) -> BehaviourOutput:
    """Away from the light and from obstacles: v = -L - 5 P (facts a.1).

    Arguments and result as for `exploration`; the parameter is unused.
    """
    light_x, light_y = _light_vector(inputs)
    prox_x, prox_y = _proximity_vector(inputs)
    wheels = steer(-light_x - OBSTACLE_GAIN * prox_x, -light_y - OBSTACLE_GAIN * prox_y, profile)
    return BehaviourOutput(wheels, state)


def attraction(
    inputs: ModuleInputs, parameter: FloatArray, state: BehaviourState, seeds: ArrayLike,
    robot_ids: ArrayLike, step: int, profile: ModuleProfile,
) -> BehaviourOutput:
    """Towards the neighbours and away from obstacles: v = R - 6 P (facts a.1).

    Arguments and result as for `exploration`; the parameter is alpha (`att`), in [1, 5].
    """
    rab_x, rab_y = attraction_vector(inputs, parameter)
    prox_x, prox_y = _proximity_vector(inputs)
    wheels = steer(rab_x - ATTRACTION_OBSTACLE_GAIN * prox_x,
                   rab_y - ATTRACTION_OBSTACLE_GAIN * prox_y, profile)
    return BehaviourOutput(wheels, state)


def repulsion(
    inputs: ModuleInputs, parameter: FloatArray, state: BehaviourState, seeds: ArrayLike,
    robot_ids: ArrayLike, step: int, profile: ModuleProfile,
) -> BehaviourOutput:
    """Away from neighbours and obstacles: v = -alpha R - 5 P, or -R - 5 P (facts a.1).

    The `automode` profile multiplies by alpha a second time; `automode-bt-2018` does not.
    Arguments and result as for `exploration`; the parameter is alpha (`rep`), in [1, 5].
    """
    rab_x, rab_y = attraction_vector(inputs, parameter)
    if profile.repulsion_scales_with_alpha:
        alpha = np.trunc(np.asarray(parameter, dtype=np.float64))
        rab_x, rab_y = alpha * rab_x, alpha * rab_y
    prox_x, prox_y = _proximity_vector(inputs)
    wheels = steer(-rab_x - OBSTACLE_GAIN * prox_x, -rab_y - OBSTACLE_GAIN * prox_y, profile)
    return BehaviourOutput(wheels, state)


def behaviour_function(behaviour: Behaviour) -> BehaviourFunction:
    """Return the batched function of a behaviour."""
    functions: tuple[BehaviourFunction, ...] = (
        exploration, stop, phototaxis, anti_phototaxis, attraction, repulsion)
    return functions[int(Behaviour(behaviour))]
