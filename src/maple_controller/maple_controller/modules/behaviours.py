"""The six low-level behaviours, batched: module inputs and parameters to wheel speeds.

docs/reference-model.md, "Behaviours". Every behaviour has the signature of `BehaviourFunction`
and works on robots of any leading shape (a batch (B, N), or a gathered subset (K,)), so one
robot's result never depends on the batch. Only exploration has state (its turn); the
others return the state they were given.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from maple_controller.input_processing import IntArray, ModuleInputs
from maple_controller.modules.catalogue import Behaviour, ModuleProfile
from maple_controller.polar import from_polar, wheel_pair_from_vector
from maple_controller.randomness import uniform_from_step_keys
from maple_controller.reference_model import MAX_WHEEL_SPEED_M_S
from maple_controller.validation import BoolArray, FloatArray

OBSTACLE_GAIN = 5.0
"""Weight of the proximity vector P in phototaxis, anti-phototaxis and repulsion."""

ATTRACTION_OBSTACLE_GAIN = 6.0
"""Weight of the proximity vector P in attraction (v = R - 6 P)."""

MIN_VECTOR_LENGTH = 0.1
"""A result vector shorter than this is replaced by straight ahead, (1, 0 rad)."""

EXPLORATION_SPEED_M_S = MAX_WHEEL_SPEED_M_S
"""Wheel speed of exploration, straight or turning in place (12 cm/s in the reference)."""

FRONT_HALF_ANGLE_RAD = math.pi / 2.0
"""An obstacle is in front when the proximity angle is within +-90 degrees."""

_EXPLORATION, _STOP, _PHOTOTAXIS, _ANTI_PHOTOTAXIS, _ATTRACTION, _REPULSION = (
    int(behaviour) for behaviour in Behaviour)  # plain ints: enum members are slow to read


@dataclass(frozen=True, eq=False)
class BehaviourState:
    """What the behaviours remember between steps, for robots of any leading shape (...).

    Only exploration uses it: a robot with `turn_steps_left` > 0 is in OBSTACLE_AVOIDANCE
    and turns in place for that many more steps; 0 means RANDOM_WALK.

    Attributes:
        turn_steps_left: (...) int64 >= 0, steps of turning still to do.
        turn_left: (...) bool, the turn's direction (True: left wheel back, right forward).
    """

    turn_steps_left: IntArray
    turn_left: BoolArray

    def take(self, index: ArrayLike | tuple[ArrayLike, ...]) -> BehaviourState:
        """Return the state of the robots selected by a numpy index."""
        return BehaviourState(self.turn_steps_left[index], self.turn_left[index])


@dataclass(frozen=True, eq=False)
class BehaviourOutput:
    """What a behaviour returns for one step.

    Attributes:
        wheel_speeds_m_s: (..., 2) float64 [left, right] wheel speeds, m/s, in [-0.12, 0.12].
        state: the behaviour state for the next step.
    """

    wheel_speeds_m_s: FloatArray
    state: BehaviourState


def initial_behaviour_state(shape: tuple[int, ...]) -> BehaviourState:
    """Return the state after `Init()`/`Reset()`: RANDOM_WALK with no turn.

    Args:
        shape: the robots' leading shape, e.g. (B, N).

    Returns:
        A `BehaviourState` of that shape.
    """
    return BehaviourState(np.zeros(shape, dtype=np.int64), np.zeros(shape, dtype=np.bool_))


def reset_behaviour_state(state: BehaviourState, reset: BoolArray) -> BehaviourState:
    """Return the state with the robots selected by `reset` put back in RANDOM_WALK.

    Used by the FSM executor when a robot enters a state; trees never reset.

    Args:
        state: the current state, shape (...).
        reset: (...) bool, True where the behaviour is reset.

    Returns:
        The new state.
    """
    return BehaviourState(np.where(reset, 0, state.turn_steps_left),
                          np.where(reset, False, state.turn_left))


def obstacle_in_front(inputs: ModuleInputs, profile: ModuleProfile) -> BoolArray:
    """Return where the proximity input shows an obstacle in front.

    Args:
        inputs: module inputs, shape (...).
        profile: gives the value threshold (0.1 for `automode`, 0.5 for `automode-bt-2018`).

    Returns:
        (...) bool: value >= threshold and angle in [-pi/2, pi/2].
    """
    return ((inputs.proximity_value >= profile.obstacle_threshold)
            & (np.abs(inputs.proximity_angle_rad) <= FRONT_HALF_ANGLE_RAD))


def turn_steps_from_draw(rwm: ArrayLike, draw: FloatArray) -> IntArray:
    """Return exploration's k from its uniform draw: floor(draw * rwm), at most rwm - 1.

    Args:
        rwm: (...) integers >= 1, the parameter tau.
        draw: (...) float64 in [0, 1), the draw on `Stream.EXPLORATION_TURN_STEPS`.

    Returns:
        (...) int64.
    """
    tau = np.asarray(rwm).astype(np.int64)
    return np.minimum(np.floor(draw * tau).astype(np.int64), tau - 1)


def explore(
    inputs: ModuleInputs, parameter: FloatArray, state: BehaviourState, draw: FloatArray,
    profile: ModuleProfile,
) -> BehaviourOutput:
    """Return `exploration` given its draw on `Stream.EXPLORATION_TURN_STEPS` (draw 0).

    Args:
        inputs: module inputs, shape (...).
        parameter: (...) the parameter tau (`rwm`), integers in [1, 100].
        state: the behaviour state, shape (...).
        draw: (...) float64 in [0, 1), each robot's draw of this step.
        profile: the module profile (obstacle threshold).

    Returns:
        Wheel speeds (..., 2) in m/s and the new state.
    """
    left, right, new_state = _explore_pair(inputs, parameter, state, draw, profile)
    return BehaviourOutput(np.stack([left, right], axis=-1), new_state)


def _explore_pair(
    inputs: ModuleInputs, parameter: FloatArray, state: BehaviourState, draw: FloatArray,
    profile: ModuleProfile,
) -> tuple[FloatArray, FloatArray, BehaviourState]:
    """Return `explore`'s left and right wheel speeds, and its new state."""
    turning = state.turn_steps_left > 0
    detected = ~turning & obstacle_in_front(inputs, profile)
    drawn = np.maximum(1, turn_steps_from_draw(parameter, draw))
    steps_left = np.where(turning, state.turn_steps_left - 1, np.where(detected, drawn, 0))
    turn_left = np.where(detected, inputs.proximity_angle_rad < 0.0, state.turn_left)
    spin = np.where(state.turn_left, -EXPLORATION_SPEED_M_S, EXPLORATION_SPEED_M_S)
    left = np.where(turning, spin, EXPLORATION_SPEED_M_S)
    right = np.where(turning, -spin, EXPLORATION_SPEED_M_S)
    return left, right, BehaviourState(steps_left, turn_left)


def _steer_pair(x: FloatArray, y: FloatArray, profile: ModuleProfile
                ) -> tuple[FloatArray, FloatArray]:
    short = np.sqrt(x * x + y * y) < MIN_VECTOR_LENGTH  # the length of `to_polar`
    return wheel_pair_from_vector(
        np.where(short, 1.0, x), np.where(short, 0.0, y), profile.cos_floor)


def _proximity_vector(inputs: ModuleInputs) -> tuple[FloatArray, FloatArray]:
    return from_polar(inputs.proximity_value, inputs.proximity_angle_rad)


def _light_vector(inputs: ModuleInputs) -> tuple[FloatArray, FloatArray]:
    return from_polar(inputs.light_value, inputs.light_angle_rad)


def attraction_vector(
    inputs: ModuleInputs, parameter: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """Return R, the attraction vector to the buffered neighbours for alpha.

    The reference stores alpha as an unsigned integer, so it acts truncated (3.25 acts as 3).

    Args:
        inputs: module inputs, shape (...).
        parameter: (...) alpha (`att` or `rep`), in [1, 5].

    Returns:
        (x, y): two (...) float64 arrays.
    """
    alpha = np.trunc(np.asarray(parameter, dtype=np.float64))
    return alpha * inputs.attraction_x, alpha * inputs.attraction_y


def steering_wheels(
    codes: ArrayLike, inputs: ModuleInputs, parameter: FloatArray, profile: ModuleProfile,
) -> tuple[FloatArray, FloatArray]:
    """Return the wheel speeds of the four vector behaviours, each entry by its own code.

    Equal element for element to `phototaxis`, `anti_phototaxis`, `attraction` or
    `repulsion` (codes 2 to 5): every one steers along s V - g P, where V is the light
    vector or the (alpha-scaled) attraction vector, s = +-1 and g the obstacle gain; a
    multiplication by 1 or -1 is exact, so the shared formula rounds as each one does.

    Args:
        codes: (...) int64 `Behaviour` codes (entries with other codes get meaningless speeds).
        inputs: module inputs, shape (...).
        parameter: (...) the behaviour parameter (alpha of attraction and repulsion).
        profile: the module profile.

    Returns:
        (left, right): two (...) float64 arrays, wheel speeds in m/s.
    """
    light_x, light_y = _light_vector(inputs)
    rab_x, rab_y = attraction_vector(inputs, parameter)
    repels = codes == _REPULSION
    if profile.repulsion_scales_with_alpha:
        alpha = np.where(repels, np.trunc(np.asarray(parameter, dtype=np.float64)), 1.0)
        rab_x, rab_y = alpha * rab_x, alpha * rab_y
    lit = codes <= _ANTI_PHOTOTAXIS
    away = repels | (codes == _ANTI_PHOTOTAXIS)
    source_x, source_y = np.where(lit, light_x, rab_x), np.where(lit, light_y, rab_y)
    signed_x = np.where(away, -source_x, source_x)
    signed_y = np.where(away, -source_y, source_y)
    gain = np.where(codes == _ATTRACTION, ATTRACTION_OBSTACLE_GAIN, OBSTACLE_GAIN)
    prox_x, prox_y = _proximity_vector(inputs)
    return _steer_pair(signed_x - gain * prox_x, signed_y - gain * prox_y, profile)


def run_behaviours_by_code(
    codes: ArrayLike, inputs: ModuleInputs, parameter: FloatArray, state: BehaviourState,
    turn_keys: NDArray[np.uint64], profile: ModuleProfile,
) -> BehaviourOutput:
    """Run each entry's own behaviour, all codes in one pass over all entries.

    Element for element `behaviour_function(codes[i])` of that entry: stop gives 0,
    exploration its speeds and new state, the vector behaviours `steering_wheels`; the state
    of an entry that does not explore is returned as given.

    Args:
        codes: (...) int64 `Behaviour` codes, broadcasting with the inputs.
        inputs: module inputs, shape (...).
        parameter: (...) each entry's behaviour parameter.
        state: the behaviour state, shape (...).
        turn_keys: (...) uint64 `step_keys` of each entry's robot on
            `Stream.EXPLORATION_TURN_STEPS` (finished only if an entry explores).
        profile: the module profile.

    Returns:
        Wheel speeds (..., 2) in m/s and the new state.
    """
    shape = np.broadcast_shapes(np.shape(codes), np.shape(inputs.proximity_value))
    left = right = np.zeros(shape)
    steers = codes >= _PHOTOTAXIS
    if steers.any():
        steer_left, steer_right = steering_wheels(codes, inputs, parameter, profile)
        left, right = np.where(steers, steer_left, 0.0), np.where(steers, steer_right, 0.0)
    explores = codes == _EXPLORATION
    if not explores.any():
        return BehaviourOutput(np.stack([left, right], axis=-1), state)
    explore_left, explore_right, explored = _explore_pair(
        inputs, parameter, state, uniform_from_step_keys(turn_keys), profile)
    left, right = np.where(explores, explore_left, left), np.where(explores, explore_right, right)
    return BehaviourOutput(
        np.stack([left, right], axis=-1),
        BehaviourState(np.where(explores, explored.turn_steps_left, state.turn_steps_left),
                       np.where(explores, explored.turn_left, state.turn_left)))


@dataclass(frozen=True, eq=False)
class BehaviourCall:
    """One behaviour to run per robot: what `run_behaviours_by_code` takes besides the inputs.

    Calls of several batches concatenate along their first axis (`concatenate_calls`), so
    that one pass runs them all.

    Attributes:
        codes: (K, N) int64 `Behaviour` codes (`NO_MODULE` gives 0 wheels).
        parameter: (K, N) float64 behaviour parameters.
        state: (K, N) behaviour states.
        turn_keys: (K, N) uint64 step keys of the robots on `Stream.EXPLORATION_TURN_STEPS`.
    """

    codes: IntArray
    parameter: FloatArray
    state: BehaviourState
    turn_keys: NDArray[np.uint64]


def run_behaviour_call(call: BehaviourCall, inputs: ModuleInputs,
                       profile: ModuleProfile) -> BehaviourOutput:
    """Return `run_behaviours_by_code` of a call on the (K, N) inputs of its robots."""
    return run_behaviours_by_code(call.codes, inputs, call.parameter, call.state,
                                  call.turn_keys, profile)


def concatenate_calls(calls: list[BehaviourCall]) -> BehaviourCall:
    """Return one call running every call's robots, in order, along the first axis."""
    return BehaviourCall(
        np.concatenate([call.codes for call in calls]),
        np.concatenate([call.parameter for call in calls]),
        BehaviourState(np.concatenate([call.state.turn_steps_left for call in calls]),
                       np.concatenate([call.state.turn_left for call in calls])),
        np.concatenate([call.turn_keys for call in calls]))


def split_output(output: BehaviourOutput, sizes: list[int]) -> list[BehaviourOutput]:
    """Return the output of each concatenated call, given their first-axis sizes."""
    bounds = np.cumsum([0, *sizes]).tolist()
    return [BehaviourOutput(output.wheel_speeds_m_s[start:stop],
                            output.state.take(slice(start, stop)))
            for start, stop in zip(bounds[:-1], bounds[1:], strict=True)]
