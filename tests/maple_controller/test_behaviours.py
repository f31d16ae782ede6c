from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.behaviours import (
    BehaviourState,
    initial_behaviour_state,
    reset_behaviour_state,
)
from maple_controller.modules.catalogue import AUTOMODE, AUTOMODE_BT_2018, Behaviour
from maple_controller.randomness import Stream, uniform
from oracles.modules import (
    anti_phototaxis,
    attraction,
    behaviour_function,
    exploration,
    phototaxis,
    repulsion,
    stop,
)

V = 0.12
PROFILES = [AUTOMODE, AUTOMODE_BT_2018]
SEED = 7


def make_inputs(shape=(1, 1), prox=(0.0, 0.0), light=(0.0, 0.0), attraction_xy=(0.0, 0.0),
                floor=0.5, neighbours=0):
    def full(value, dtype=float):
        return np.full(shape, value, dtype=dtype)
    return ModuleInputs(
        proximity_value=full(prox[0]), proximity_angle_rad=full(prox[1]),
        light_value=full(light[0]), light_angle_rad=full(light[1]), floor=full(floor),
        neighbour_count=full(neighbours, np.int64),
        attraction_x=full(attraction_xy[0]), attraction_y=full(attraction_xy[1]))


def wheels_of(function, inputs, parameter=1.0, profile=AUTOMODE, state=None, step=0):
    shape = inputs.floor.shape
    state = initial_behaviour_state(shape) if state is None else state
    output = function(inputs, np.full(shape, parameter), state, np.full((shape[0], 1), SEED),
                      np.zeros(shape, dtype=np.int64), step, profile)
    return output.wheel_speeds_m_s[0, 0], output.state


@pytest.mark.parametrize('profile', PROFILES)
def test_stop_sets_both_wheels_to_zero(profile):
    wheels, _ = wheels_of(stop, make_inputs(prox=(1.0, 0.0), light=(1.0, 1.0)), profile=profile)
    np.testing.assert_array_equal(wheels, [0.0, 0.0])


@pytest.mark.parametrize('function', [phototaxis, anti_phototaxis, attraction, repulsion])
@pytest.mark.parametrize('profile', PROFILES)
def test_vector_behaviours_drive_straight_with_nothing_sensed(function, profile):
    wheels, _ = wheels_of(function, make_inputs(), 3.0, profile)
    np.testing.assert_array_equal(wheels, [V, V])


def test_phototaxis_turns_towards_the_light():
    # v = L - 5 P = (1, 90 deg): target on the left, right = 1, left = cos 90 = 0.
    wheels, _ = wheels_of(phototaxis, make_inputs(light=(1.0, math.pi / 2)))
    np.testing.assert_allclose(wheels, [0.0, V], atol=1e-15)


@pytest.mark.parametrize(('profile', 'expected'), [(AUTOMODE, [V, -V]),
                                                    (AUTOMODE_BT_2018, [V, -V / 2])])
def test_phototaxis_backs_away_from_an_obstacle_ahead(profile, expected):
    # v = -5 * (0.5, 0) = (-2.5, 0): theta = pi, left = 1, right = cos pi (floored in 2018).
    wheels, _ = wheels_of(phototaxis, make_inputs(prox=(0.5, 0.0)), profile=profile)
    np.testing.assert_allclose(wheels, expected, atol=1e-15)


def test_a_result_shorter_than_0_1_means_straight_ahead():
    # L = (1, 0), P = (0.19, 0): v = (0.05, 0) is short, so (1, 0): straight.
    wheels, _ = wheels_of(phototaxis, make_inputs(prox=(0.19, 0.0), light=(1.0, math.pi)))
    np.testing.assert_allclose(wheels, [V, -V], atol=1e-15)  # long: (-1.95, ~0) backwards
    wheels, _ = wheels_of(phototaxis, make_inputs(prox=(0.19, 0.0), light=(1.0, 0.0)))
    np.testing.assert_array_equal(wheels, [V, V])


def test_anti_phototaxis_turns_away_from_the_light():
    # v = -L = (1, -90 deg): theta = 270, left = 1, right = cos 270 = 0.
    wheels, _ = wheels_of(anti_phototaxis, make_inputs(light=(1.0, math.pi / 2)))
    np.testing.assert_allclose(wheels, [V, 0.0], atol=1e-15)


def test_attraction_truncates_alpha_like_the_reference():
    # attraction for alpha = 1 is (0, 0.05): alpha 1.9 acts as 1 (|R| = 0.05 < 0.1, straight)
    # and alpha 2.0 gives |R| = 0.1 (left: right = 1, left = cos 90 = 0).
    inputs = make_inputs(attraction_xy=(0.0, 0.05))
    wheels, _ = wheels_of(attraction, inputs, 1.9)
    np.testing.assert_array_equal(wheels, [V, V])
    wheels, _ = wheels_of(attraction, inputs, 2.0)
    np.testing.assert_allclose(wheels, [0.0, V], atol=1e-15)


def test_attraction_weighs_obstacles_by_6():
    # R = 3 * (0.2, 0) = (0.6, 0), P = (0.12, 0): v = 0.6 - 6 * 0.12 = -0.12, long: backwards.
    # (With gain 5, v = 0 would be short and the robot would drive straight.)
    inputs = make_inputs(attraction_xy=(0.2, 0.0), prox=(0.12, 0.0))
    wheels, _ = wheels_of(attraction, inputs, 3.0)
    np.testing.assert_allclose(wheels, [V, -V], atol=1e-15)


@pytest.mark.parametrize(('profile', 'expected'), [
    (AUTOMODE, [V, -V]),          # v = -2 * 2 * (0.03, 0) = (-0.12, 0): long, backwards
    (AUTOMODE_BT_2018, [V, V]),   # v = -2 * (0.03, 0) = (-0.06, 0): short, straight
])
def test_repulsion_multiplies_by_alpha_twice_only_in_automode(profile, expected):
    wheels, _ = wheels_of(repulsion, make_inputs(attraction_xy=(0.03, 0.0)), 2.0, profile)
    np.testing.assert_allclose(wheels, expected, atol=1e-15)


def test_behaviour_function_covers_every_behaviour():
    expected = [exploration, stop, phototaxis, anti_phototaxis, attraction, repulsion]
    assert [behaviour_function(b) for b in Behaviour] == expected


def explore(prox_sequence, rwm=1.0, profile=AUTOMODE, start_step=0):
    state = initial_behaviour_state((1, 1))
    wheels = []
    for step, prox in enumerate(prox_sequence, start=start_step):
        speeds, state = wheels_of(exploration, make_inputs(prox=prox), rwm, profile, state, step)
        wheels.append(tuple(float(w) for w in speeds))
    return wheels


FRONT_LEFT, FRONT_RIGHT, NONE = (0.6, 0.3), (0.6, -0.3), (0.0, 0.0)
STRAIGHT, TURN_RIGHT, TURN_LEFT = (V, V), (V, -V), (-V, V)


def test_exploration_tick_table_with_rwm_1():
    # step:   0           1           2          3           4
    # prox:   front-left  front-left  none       front-right front-right
    # wheels: straight    turn right  straight   straight    turn left
    # (k is always 0 for rwm = 1, so each turn lasts max(1, 0) = 1 step; no detection while
    # turning; an obstacle on the left (angle >= 0) turns right.)
    wheels = explore([FRONT_LEFT, FRONT_LEFT, NONE, FRONT_RIGHT, FRONT_RIGHT])
    assert wheels == [STRAIGHT, TURN_RIGHT, STRAIGHT, STRAIGHT, TURN_LEFT]


def test_exploration_redetects_after_a_turn_if_the_obstacle_is_still_there():
    assert explore([FRONT_LEFT] * 4) == [STRAIGHT, TURN_RIGHT, STRAIGHT, TURN_RIGHT]


@pytest.mark.parametrize(('prox', 'detected'), [
    ((0.6, math.pi / 2), True), ((0.6, -math.pi / 2), True),
    ((0.6, math.pi / 2 + 1e-9), False), ((0.6, math.pi), False),
])
def test_obstacle_in_front_means_angle_within_90_degrees(prox, detected):
    assert (explore([prox, NONE])[1] != STRAIGHT) is detected


@pytest.mark.parametrize(('value', 'automode', 'bt_2018'), [
    (0.09, False, False), (0.1, True, False), (0.49, True, False), (0.5, True, True),
])
def test_obstacle_threshold_depends_on_the_profile(value, automode, bt_2018):
    assert (explore([(value, 0.0), NONE], profile=AUTOMODE)[1] != STRAIGHT) is automode
    assert (explore([(value, 0.0), NONE], profile=AUTOMODE_BT_2018)[1] != STRAIGHT) is bt_2018


@pytest.mark.parametrize('start_step', [0, 5, 17, 123])
def test_exploration_turns_for_max_1_k_steps_with_k_drawn_from_keyed_randomness(start_step):
    rwm = 100
    u = uniform(SEED, Stream.EXPLORATION_TURN_STEPS, 0, start_step)
    expected_turns = max(1, math.floor(float(u) * rwm))
    wheels = explore([FRONT_LEFT] + [NONE] * 101, rwm, start_step=start_step)
    assert wheels[0] == STRAIGHT
    assert wheels[1:expected_turns + 1] == [TURN_RIGHT] * expected_turns
    assert wheels[expected_turns + 1] == STRAIGHT


def test_turn_lengths_vary_with_the_step_and_stay_below_rwm():
    lengths = set()
    for start in range(40):
        wheels = explore([FRONT_RIGHT] + [NONE] * 10, 10.0, start_step=start)
        lengths.add(wheels[1:].count(TURN_LEFT))
    assert len(lengths) > 3 and max(lengths) <= 9 and min(lengths) >= 1


def test_a_reset_puts_exploration_back_in_random_walk():
    state = BehaviourState(np.array([[3, 2]]), np.array([[True, False]]))
    reset = reset_behaviour_state(state, np.array([[True, False]]))
    np.testing.assert_array_equal(reset.turn_steps_left, [[0, 2]])
    np.testing.assert_array_equal(reset.turn_left, [[False, False]])


def random_inputs(rng, shape):
    return ModuleInputs(
        proximity_value=rng.random(shape) * (rng.random(shape) < 0.6),
        proximity_angle_rad=rng.uniform(-math.pi, math.pi, shape),
        light_value=(rng.random(shape) < 0.5).astype(float),
        light_angle_rad=rng.uniform(-math.pi, math.pi, shape),
        floor=rng.choice([0.0, 0.5, 1.0], shape), neighbour_count=rng.integers(0, 5, shape),
        attraction_x=rng.normal(0, 0.1, shape), attraction_y=rng.normal(0, 0.1, shape))


@pytest.mark.parametrize('behaviour', list(Behaviour))
@pytest.mark.parametrize('profile', PROFILES)
def test_a_batch_equals_each_robot_alone_bit_for_bit(behaviour, profile):
    rng = np.random.default_rng(int(behaviour))
    episodes, robots = 4, 5
    function = behaviour_function(behaviour)
    seeds = np.array([[3], [11], [2**40], [0]], dtype=np.uint64)
    ids = np.broadcast_to(np.arange(robots), (episodes, robots))
    parameter = rng.integers(1, 20, (episodes, robots)).astype(float) + 0.5
    batch_state = initial_behaviour_state((episodes, robots))
    alone = {(b, i): initial_behaviour_state((1, 1))
             for b in range(episodes) for i in range(robots)}
    for step in range(12):
        inputs = random_inputs(rng, (episodes, robots))
        batch = function(inputs, parameter, batch_state, seeds, ids, step, profile)
        batch_state = batch.state
        for (b, i), state in alone.items():
            index = (slice(b, b + 1), slice(i, i + 1))
            single = function(inputs.take(index), parameter[index], state, seeds[b:b + 1],
                              ids[index], step, profile)
            alone[(b, i)] = single.state
            assert single.wheel_speeds_m_s.tobytes() == batch.wheel_speeds_m_s[index].tobytes()


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(-math.pi, math.pi), st.floats(0.0, 1.0),
       st.floats(-math.pi, math.pi), st.floats(-2.0, 2.0), st.floats(-2.0, 2.0),
       st.floats(1.0, 5.0), st.sampled_from(PROFILES))
def test_every_behaviour_stays_within_the_wheel_limits(
        prox, prox_angle, light, light_angle, ax, ay, alpha, profile):
    inputs = make_inputs(prox=(prox, prox_angle), light=(float(light > 0.5), light_angle),
                         attraction_xy=(ax, ay))
    for behaviour in Behaviour:
        wheels, _ = wheels_of(behaviour_function(behaviour), inputs, alpha, profile)
        assert np.all(np.abs(wheels) <= V + 1e-15) and np.all(np.isfinite(wheels))
