from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.execution.tables import NO_MODULE
from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.catalogue import AUTOMODE, AUTOMODE_BT_2018, Condition
from maple_controller.modules.conditions import condition_probability, neighbour_count_probability
from maple_controller.randomness import Stream, uniform
from oracles.modules import bernoulli, evaluate_condition, probability_function

PROFILES = [AUTOMODE, AUTOMODE_BT_2018]


def make_inputs(floor=0.5, neighbours=0, shape=(1, 1)):
    def full(value, dtype=float):
        return np.broadcast_to(np.asarray(value, dtype=dtype), shape).copy()
    zeros = np.zeros(shape)
    return ModuleInputs(
        proximity_value=zeros, proximity_angle_rad=zeros, light_value=zeros,
        light_angle_rad=zeros, floor=full(floor), neighbour_count=full(neighbours, np.int64),
        attraction_x=zeros, attraction_y=zeros)


def probability(condition, profile=AUTOMODE, p=0.7, w=0.0, **inputs):
    function = probability_function(condition)
    return float(function(make_inputs(**inputs), np.full((1, 1), p), np.full((1, 1), w),
                          profile)[0, 0])


# (floor value g, black, gray, white) with p = 0.7; the same in both profiles.
FLOOR_CASES = [(0.0, 0.7, 0.0, 0.0), (0.5, 0.0, 0.7, 0.0), (1.0, 0.0, 0.0, 0.7)]


@pytest.mark.parametrize(('floor', 'black', 'gray', 'white'), FLOOR_CASES)
@pytest.mark.parametrize('profile', PROFILES)
def test_floor_conditions_fire_with_p_on_their_floor_only(floor, black, gray, white, profile):
    assert probability(Condition.BLACK_FLOOR, profile, floor=floor) == black
    assert probability(Condition.GRAY_FLOOR, profile, floor=floor) == gray
    assert probability(Condition.WHITE_FLOOR, profile, floor=floor) == white


def test_floor_bounds_are_the_references():
    assert probability(Condition.BLACK_FLOOR, AUTOMODE, floor=0.1) == 0.7
    assert probability(Condition.BLACK_FLOOR, AUTOMODE_BT_2018, floor=0.1) == 0.0
    assert probability(Condition.GRAY_FLOOR, floor=0.1) == 0.0
    assert probability(Condition.GRAY_FLOOR, floor=0.95) == 0.0
    assert probability(Condition.WHITE_FLOOR, floor=0.95) == 0.7


def test_fixed_probability_is_p_everywhere():
    for floor in (0.0, 0.5, 1.0):
        assert probability(Condition.FIXED_PROBABILITY, p=0.26, floor=floor) == 0.26


def logistic(eta, xi, n):
    return 1.0 / (1.0 + math.exp(eta * (xi - n)))


# (xi, eta, n, automode z(n), bt-2018 z(n)); n > xi wraps in 2018 and gives 0.
NEIGHBOUR_CASES = [
    (3, 2.0, 3, 0.5, 0.5),
    (3, 2.0, 1, logistic(2.0, 3, 1), logistic(2.0, 3, 1)),  # 0.01799
    (3, 2.0, 5, logistic(2.0, 3, 5), 0.0),                  # 0.98201 vs the 2018 bug
    (0, 0.5, 20, logistic(0.5, 0, 20), 0.0),
    (10, 20.0, 0, logistic(20.0, 10, 0), logistic(20.0, 10, 0)),
    (2, 0.0, 4, 0.5, 0.5),                                   # eta = 0: 0 * wrapped = 0
]


@pytest.mark.parametrize(('xi', 'eta', 'n', 'automode', 'bt_2018'), NEIGHBOUR_CASES)
def test_neighbour_count_probability_in_both_profiles(xi, eta, n, automode, bt_2018):
    for profile, expected in ((AUTOMODE, automode), (AUTOMODE_BT_2018, bt_2018)):
        actual = probability(Condition.NEIGHBOUR_COUNT, profile, xi, eta, neighbours=n)
        inverted = probability(Condition.INVERTED_NEIGHBOUR_COUNT, profile, xi, eta,
                               neighbours=n)
        assert actual == pytest.approx(expected, abs=1e-15)
        assert inverted == pytest.approx(1.0 - expected, abs=1e-15)


def test_xi_is_truncated_like_the_references_unsigned_byte():
    assert probability(Condition.NEIGHBOUR_COUNT, p=3.7, w=1.0, neighbours=3) == 0.5


def test_neighbour_probability_overflow_is_silent_and_exact():
    # exp(20 * (10 - 50)) underflows to 0 (z = 1); in 2018 exp(20 * (2**32 - 40)) overflows
    # to inf (z = 0).
    inputs = make_inputs(neighbours=50)
    xi, eta = np.full((1, 1), 10.0), np.full((1, 1), 20.0)
    with np.errstate(all='raise'):
        assert neighbour_count_probability(inputs, xi, eta, AUTOMODE)[0, 0] == 1.0
        assert neighbour_count_probability(inputs, xi, eta, AUTOMODE_BT_2018)[0, 0] == 0.0


def test_bernoulli_is_a_keyed_uniform_below_the_probability():
    seeds = np.array([[5], [6]], dtype=np.uint64)
    ids = np.broadcast_to(np.arange(1000), (2, 1000))
    u = uniform(seeds, Stream.CONDITION_PROBABILITY, ids, 9, 2)
    np.testing.assert_array_equal(bernoulli(np.full((2, 1000), 0.3), seeds, ids, 9, 2), u < 0.3)
    assert not bernoulli(np.zeros((2, 1000)), seeds, ids, 9, 2).any()
    assert bernoulli(np.ones((2, 1000)), seeds, ids, 9, 2).all()


def test_bernoulli_frequency_matches_the_probability():
    ids = np.arange(20000)
    fired = bernoulli(np.full(20000, 0.3), 1, ids, 0, 0)
    assert abs(fired.mean() - 0.3) < 0.015


def test_different_draw_indices_are_independent_in_the_same_step():
    ids = np.arange(20000)
    first = bernoulli(np.full(20000, 0.5), 1, ids, 4, 0)
    second = bernoulli(np.full(20000, 0.5), 1, ids, 4, 1)
    again = bernoulli(np.full(20000, 0.5), 1, ids, 4, 0)
    np.testing.assert_array_equal(first, again)
    assert abs((first == second).mean() - 0.5) < 0.02


@pytest.mark.parametrize('condition', list(Condition))
@pytest.mark.parametrize('profile', PROFILES)
def test_a_batch_equals_each_robot_alone_bit_for_bit(condition, profile):
    rng = np.random.default_rng(int(condition))
    shape = (3, 6)
    inputs = make_inputs(floor=rng.choice([0.0, 0.5, 1.0], shape),
                         neighbours=rng.integers(0, 12, shape), shape=shape)
    p = rng.integers(0, 11, shape).astype(float) if condition in (3, 4) else rng.random(shape)
    w = rng.uniform(0.0, 20.0, shape)
    seeds = np.array([[1], [2], [3]], dtype=np.uint64)
    ids = np.broadcast_to(np.arange(6), shape)
    draw = rng.integers(0, 4, shape)
    for step in (0, 1, 99):
        batch = evaluate_condition(condition, inputs, p, w, seeds, ids, step, draw, profile)
        for b in range(3):
            for i in range(6):
                index = (slice(b, b + 1), slice(i, i + 1))
                single = evaluate_condition(condition, inputs.take(index), p[index], w[index],
                                            seeds[b:b + 1], ids[index], step, draw[index],
                                            profile)
                assert single.tobytes() == batch[index].tobytes()


@given(st.integers(0, 10), st.floats(0.0, 20.0), st.integers(0, 19),
       st.sampled_from(PROFILES))
def test_neighbour_probabilities_are_probabilities_and_complementary(xi, eta, n, profile):
    z = probability(Condition.NEIGHBOUR_COUNT, profile, xi, eta, neighbours=n)
    inverted = probability(Condition.INVERTED_NEIGHBOUR_COUNT, profile, xi, eta, neighbours=n)
    assert 0.0 <= z <= 1.0 and z + inverted == pytest.approx(1.0)
    if n <= xi:  # the two profiles agree where the 2018 arithmetic does not wrap
        other = AUTOMODE if profile is AUTOMODE_BT_2018 else AUTOMODE_BT_2018
        assert z == probability(Condition.NEIGHBOUR_COUNT, other, xi, eta, neighbours=n)


# Floor values of the readings (0, 0.5, 1), the bounds, between bounds, and NaN.
FLOOR_VALUES = [0.0, 0.005, 0.01, 0.05, 0.1, 0.3, 0.5, 0.94, 0.95, 1.0, math.nan]


@given(st.integers(0, 2**32 - 1), st.sampled_from(PROFILES))
def test_one_pass_equals_each_entrys_own_condition_bit_for_bit(seed, profile):
    rng = np.random.default_rng(seed)
    shape = (4, 3, 5)
    codes = rng.integers(NO_MODULE, len(Condition), shape)
    inputs = make_inputs(floor=rng.choice(FLOOR_VALUES, shape[1:]),
                         neighbours=rng.integers(0, 12, shape[1:]), shape=shape[1:])
    p = np.where(codes >= Condition.NEIGHBOUR_COUNT, rng.integers(0, 11, shape) + 0.5,
                 rng.random(shape))
    w = rng.uniform(0.0, 20.0, shape)
    got = condition_probability(codes, inputs, p, w, profile)
    for index in np.ndindex(*shape):
        entry = (slice(index[1], index[1] + 1), slice(index[2], index[2] + 1))
        code = int(codes[index])
        expected = 0.0 if code == NO_MODULE else probability_function(Condition(code))(
            inputs.take(entry), p[index], w[index], profile)[0, 0]
        assert np.float64(got[index]).tobytes() == np.float64(expected).tobytes(), (index, code)
