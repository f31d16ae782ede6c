"""Keyed randomness: a pure function of its keys, independent of batch, order and process."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy import stats

from maple_controller import randomness
from maple_controller.randomness import Stream

keys = st.integers(0, 2**32)


@given(seed=st.integers(0, randomness.MAX_SEED), robot=keys, step=keys, draw=keys)
def test_a_draw_is_a_pure_function_of_its_keys(seed, robot, step, draw):
    first = randomness.uniform(seed, Stream.WHEEL_NOISE, robot, step, draw)
    again = randomness.uniform(seed, Stream.WHEEL_NOISE, robot, step, draw)
    assert first.tobytes() == again.tobytes()
    assert 0.0 <= float(first) < 1.0


def test_a_batch_draw_equals_the_draws_made_one_by_one():
    seeds = np.array([[1], [2], [3]])
    robots = np.arange(20)[None, :]
    batch = randomness.standard_normal(seeds, Stream.WHEEL_NOISE, robots, 17, 1)
    single = np.array([[randomness.standard_normal(int(s), Stream.WHEEL_NOISE, r, 17, 1)
                        for r in range(20)] for s in seeds[:, 0]])
    assert batch.tobytes() == single.tobytes()


def test_streams_seeds_robots_and_steps_give_different_numbers():
    base = dict(seed=7, stream=Stream.RAB_LOSS, robot=3, step=11)
    reference = randomness.uniform(**base)
    for key, other in [('seed', 8), ('stream', Stream.GROUND_NOISE), ('robot', 4), ('step', 12)]:
        assert randomness.uniform(**{**base, key: other}) != reference, key


def test_every_stream_has_its_own_value():
    values = [stream.value for stream in Stream]
    assert len(values) == len(set(values))


def test_uniform_numbers_are_uniform():
    sample = randomness.uniform(5, Stream.PLACEMENT_POSITION, np.arange(20000), 0)
    assert stats.kstest(sample, 'uniform').pvalue > 1e-3


def test_normal_numbers_are_standard_normal():
    sample = randomness.standard_normal(5, Stream.WHEEL_NOISE, np.arange(20000), 3)
    assert stats.kstest(sample, 'norm').pvalue > 1e-3


def test_integers_cover_both_ends_of_their_range():
    values = randomness.integers(0, 3, 9, Stream.EXPLORATION_TURN_STEPS, np.arange(2000), 0)
    assert set(values.tolist()) == {0, 1, 2, 3}


@pytest.mark.parametrize('seed', [-1, 2**64, 1.5, True, '3'])
def test_bad_seeds_are_rejected_with_the_allowed_range(seed):
    with pytest.raises(randomness.SeedError, match='seed must be'):
        randomness.check_seed(seed)


def test_negative_keys_are_rejected():
    with pytest.raises(ValueError, match='step must be non-negative'):
        randomness.uniform(1, Stream.WHEEL_NOISE, 0, -1)


@given(st.lists(st.integers(min_value=0, max_value=2**64 - 1), min_size=1, max_size=8),
       st.integers(min_value=0, max_value=2**63 - 1), st.integers(min_value=0, max_value=99))
def test_the_hash_functions_give_a_scalar_the_number_of_its_array_element(keys, step, draw):
    # One source serves numpy arrays here and uint64 scalars in maple_sim's compiled kernels.
    array = np.array(keys, dtype=np.uint64)
    with np.errstate(over='ignore'):
        whole = randomness.unit_interval(randomness.draw_round(
            randomness.step_round(randomness.mix(array), np.uint64(step)), np.uint64(draw)))
        for key, expected in zip(array, whole, strict=True):
            one = randomness.unit_interval(randomness.draw_round(
                randomness.step_round(randomness.mix(key), np.uint64(step)), np.uint64(draw)))
            assert one == expected
