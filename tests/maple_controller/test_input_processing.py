from __future__ import annotations

import math

import numpy as np
import pytest

from maple_controller.input_processing import (
    floor_from_counts,
    ground_counts,
    initial_input_state,
    light_input,
    MODULE_INPUT_FIELDS,
    process_readings,
    proximity_input,
    RAB_BUFFER_STEPS,
    step_messages,
)
from maple_controller.reference_model import LABEL_ANGLES_RAD, SensorReadings
from maple_controller.validation import ReadingsError
from support.readings import synthetic_readings

BLACK, GRAY, WHITE = 0.0, 127.0 / 255.0, 1.0


def floor_value(samples):
    """The floor value of (..., 15) ground samples by the majority rule."""
    return floor_from_counts(ground_counts(samples))


def make_readings(batch=(1, 1), senders=2, proximity=None, light=None, ground=GRAY,
                  messages=()):
    """Readings for `batch` robots; messages are (episode, robot, sender, range_cm, bearing)."""
    received = np.zeros((*batch, senders), dtype=bool)
    ranges = np.zeros((*batch, senders))
    bearings = np.zeros((*batch, senders))
    for b, i, j, range_cm, bearing in messages:
        received[b, i, j], ranges[b, i, j], bearings[b, i, j] = True, range_cm, bearing
    return SensorReadings(
        proximity=np.zeros((*batch, 8)) if proximity is None else np.asarray(proximity),
        light=np.zeros((*batch, 8)) if light is None else np.asarray(light),
        ground=np.broadcast_to(np.asarray(ground, dtype=float), (*batch, 3)),
        rab_received=received, rab_range_cm=ranges, rab_bearing_rad=bearings)


def one_hot(index, value):
    readings = np.zeros(8)
    readings[index] = value
    return readings


def test_proximity_input_is_the_vector_sum_at_the_label_angles():
    value, angle = proximity_input(one_hot(2, 0.5))
    assert value == pytest.approx(0.5) and angle == pytest.approx(math.pi / 2)


def test_proximity_value_is_capped_at_one_and_its_angle_signed():
    readings = one_hot(0, 1.0) + one_hot(7, 1.0)  # 17 and 343.1 degrees
    value, angle = proximity_input(readings)
    a, b = LABEL_ANGLES_RAD[0], LABEL_ANGLES_RAD[7]
    assert value == 1.0
    expected = math.atan2(math.sin(a) + math.sin(b), math.cos(a) + math.cos(b))
    assert angle == pytest.approx(expected)
    _, right = proximity_input(one_hot(5, 0.4))  # pi / 0.6667 (~270 degrees) reported as ~-90
    assert right == pytest.approx(LABEL_ANGLES_RAD[5] - 2 * math.pi)


def test_no_proximity_gives_value_and_angle_zero():
    assert proximity_input(np.zeros(8)) == (0.0, 0.0)


def test_light_is_binary_above_0_2_and_points_along_the_sum_of_all_readings():
    assert light_input(np.full(8, 0.2)) == (0.0, 0.0)  # 0.2 is not > 0.2
    value, angle = light_input(one_hot(1, 0.21))
    assert value == 1.0 and angle == pytest.approx(LABEL_ANGLES_RAD[1])
    value, angle = light_input(one_hot(0, 0.3) + one_hot(2, 0.1))  # 0.1 still counts
    x = 0.3 * math.cos(LABEL_ANGLES_RAD[0]) + 0.1 * math.cos(LABEL_ANGLES_RAD[2])
    y = 0.3 * math.sin(LABEL_ANGLES_RAD[0]) + 0.1 * math.sin(LABEL_ANGLES_RAD[2])
    assert value == 1.0 and angle == pytest.approx(math.atan2(y, x))


@pytest.mark.parametrize(('black', 'white', 'expected'), [
    (11, 0, 0.0), (10, 5, 0.5), (0, 11, 1.0), (4, 11, 1.0), (15, 0, 0.0), (10, 0, 0.5),
])
def test_floor_value_needs_more_than_10_of_15_samples(black, white, expected):
    samples = np.array([0.0] * black + [1.0] * white + [0.5] * (15 - black - white))
    assert floor_value(samples) == expected


def test_floor_thresholds_are_strict():
    assert floor_value(np.full(15, 0.03)) == 0.5
    assert floor_value(np.full(15, 0.0299)) == 0.0
    assert floor_value(np.full(15, 0.85)) == 0.5
    assert floor_value(np.full(15, 0.8501)) == 1.0


def run_ground(sequence):
    state = initial_input_state(1, 1)
    floors = []
    for ground in sequence:
        inputs, state = process_readings(make_readings(ground=ground), state, [[0]])
        floors.append(float(inputs.floor[0, 0]))
    return floors


def test_ground_majority_over_the_last_five_steps():
    # step:           0     1     2     3     4     5     6     7     8     9
    # ground:         B     B     B     B     B     W     W     W     B     B
    # black samples:  3     6     9     12    15    12    9     6     6     6 (of the last 5)
    # white samples:  0     0     0     0     0     3     6     9     9     9
    # floor:          .5    .5    .5    0     0     0     .5    .5    .5    .5
    floors = run_ground([BLACK] * 5 + [WHITE] * 3 + [BLACK] * 2)
    assert floors == [0.5, 0.5, 0.5, 0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.5]
    assert run_ground([WHITE] * 4) == [0.5, 0.5, 0.5, 1.0]
    assert run_ground([GRAY] * 6) == [0.5] * 6


def test_noisy_black_sensor_samples_count_individually():
    # Two sensors black, one at 0.04 (not black): 2 black samples per step -> 10 after 5 steps.
    assert run_ground([[0.0, 0.04, 0.0]] * 6)[-1] == 0.5
    assert run_ground([[0.0, 0.02, 0.0]] * 4)[-1] == 0.0


def test_floor_of_every_step_is_the_majority_of_its_last_15_samples():
    rng = np.random.default_rng(5)
    values = np.array([0.0, 0.02, 0.03, 0.5, 0.85, 0.9, 1.0])
    sequence = rng.choice(values, (12, 4, 6, 3), p=[0.3, 0.1, 0.05, 0.1, 0.05, 0.1, 0.3])
    state, samples = initial_input_state(4, 6), np.full((4, 6, 15), 0.5)
    for ground in sequence:
        readings = make_readings(batch=(4, 6), ground=ground)
        inputs, state = process_readings(readings, state, np.arange(6))
        samples = np.concatenate([samples[..., 3:], ground], axis=-1)
        assert inputs.floor.tobytes() == floor_value(samples).tobytes()


def rab_run(steps_messages, robot_ids=((0,),), senders=3):
    state = initial_input_state(1, 1)
    results = []
    for messages in steps_messages:
        readings = make_readings(senders=senders, messages=messages)
        inputs, state = process_readings(readings, state, robot_ids)
        results.append(inputs)
    return results


def test_attraction_weights_each_message_by_one_over_one_plus_range():
    (inputs,) = rab_run([[(0, 0, 1, 9.0, math.pi / 2), (0, 0, 2, 4.0, math.pi)]])
    assert inputs.attraction_x[0, 0] == pytest.approx(-0.2)
    assert inputs.attraction_y[0, 0] == pytest.approx(0.1)
    assert inputs.neighbour_count[0, 0] == 2


def test_own_messages_are_skipped():
    (inputs,) = rab_run([[(0, 0, 0, 9.0, 1.0), (0, 0, 1, 9.0, math.pi / 2)]])
    assert inputs.neighbour_count[0, 0] == 1
    assert inputs.attraction_x[0, 0] == pytest.approx(0.0, abs=1e-16)
    (other,) = rab_run([[(0, 0, 0, 9.0, 1.0)]], robot_ids=((2,),))
    assert other.neighbour_count[0, 0] == 1


def test_a_message_with_bearing_exactly_zero_is_neither_counted_nor_buffered():
    (inputs,) = rab_run([[(0, 0, 1, 9.0, 0.0), (0, 0, 2, 9.0, 1e-300)]])
    assert inputs.neighbour_count[0, 0] == 1
    assert inputs.attraction_x[0, 0] == pytest.approx(0.1)


def test_buffer_keeps_a_message_for_this_step_and_the_ten_before():
    # A message heard at step 0 only: it contributes at steps 0..10 and is gone at step 11.
    heard = [(0, 0, 1, 9.0, math.pi / 2)]
    results = rab_run([heard] + [[]] * 11)
    assert RAB_BUFFER_STEPS == 11
    assert [r.attraction_y[0, 0] for r in results[:11]] == [pytest.approx(0.1)] * 11
    assert results[11].attraction_y[0, 0] == 0.0
    assert [int(r.neighbour_count[0, 0]) for r in results[:2]] == [1, 0]  # this step only


def test_a_neighbour_heard_several_times_contributes_several_times():
    heard = [(0, 0, 1, 9.0, math.pi / 2)]
    results = rab_run([heard, heard, heard, []])
    assert [r.attraction_y[0, 0] for r in results] == [
        pytest.approx(0.1), pytest.approx(0.2), pytest.approx(0.3), pytest.approx(0.3)]
    assert [int(r.neighbour_count[0, 0]) for r in results] == [1, 1, 1, 0]


@pytest.mark.parametrize(('batch', 'senders'), [((1, 1), 0), ((1, 1), 1), ((2, 3), 3),
                                                 ((3, 20), 20), ((1, 4), 150)])
def test_messages_equal_a_dense_sum_over_the_sender_axis_bit_for_bit(batch, senders):
    rng = np.random.default_rng(senders)
    received = rng.random((*batch, senders)) < 0.4
    ranges = np.where(received, rng.uniform(-7.0, 63.0, received.shape), 0.0)
    bearings = np.where(received, rng.choice([0.0, -3.0, -1.0, 0.5, 2.0, 3.1], received.shape)
                        + rng.uniform(-0.01, 0.01, received.shape), 0.0)
    bearings[received & (rng.random(received.shape) < 0.1)] = 0.0  # the quirk's case
    readings = SensorReadings(
        proximity=np.zeros((*batch, 8)), light=np.zeros((*batch, 8)), ground=np.zeros((*batch, 3)),
        rab_received=received, rab_range_cm=ranges, rab_bearing_rad=bearings)
    ids = rng.integers(0, max(senders, 1), batch)
    count, attraction = step_messages(readings, ids)
    kept = received & (np.arange(senders) != ids[..., None]) & (bearings != 0.0)
    weight = np.where(kept, 1.0 / (1.0 + ranges), 0.0)
    np.testing.assert_array_equal(count, kept.sum(axis=-1))
    assert count.dtype == np.int64
    for component, function in zip(attraction, (np.cos, np.sin), strict=True):
        assert component.tobytes() == (weight * function(bearings)).sum(axis=-1).tobytes()


def test_robot_ids_that_do_not_fit_the_batch_are_rejected():
    with pytest.raises(ReadingsError, match='robot_ids: shape'):
        process_readings(make_readings(batch=(2, 3)), initial_input_state(2, 3), [0, 1])
    with pytest.raises(ReadingsError, match='expected integers'):
        process_readings(make_readings(), initial_input_state(1, 1), [[0.5]])


def random_readings(rng, episodes, robots):
    received = rng.random((episodes, robots, robots)) < 0.5
    received &= ~np.eye(robots, dtype=bool)
    zero = np.where(rng.random(received.shape) < 0.1, 0.0, 1.0)  # some bearings exactly 0
    return SensorReadings(
        proximity=rng.random((episodes, robots, 8)), light=rng.random((episodes, robots, 8)),
        ground=rng.choice([0.0, 0.02, 0.5, 0.9, 1.0], size=(episodes, robots, 3)),
        rab_received=received,
        rab_range_cm=np.where(received, rng.uniform(0.0, 63.0, received.shape), 0.0),
        rab_bearing_rad=np.where(received, rng.uniform(-3.0, 3.0, received.shape) * zero, 0.0))


def slice_readings(readings, episode, robots):
    return SensorReadings(**{
        name: getattr(readings, name)[episode:episode + 1, robots]
        for name in ('proximity', 'light', 'ground', 'rab_received', 'rab_range_cm',
                     'rab_bearing_rad')})


def assert_inputs_identical(batch, single, episode, robots):
    for name in ('proximity_value', 'proximity_angle_rad', 'light_value', 'light_angle_rad',
                 'floor', 'neighbour_count', 'attraction_x', 'attraction_y'):
        expected = getattr(batch, name)[episode:episode + 1, robots]
        actual = getattr(single, name)
        assert actual.dtype == expected.dtype and actual.tobytes() == expected.tobytes(), name


def test_a_batch_of_episodes_equals_each_episode_and_each_robot_alone_bit_for_bit():
    rng = np.random.default_rng(4)
    episodes, robots, steps = 3, 5, 14
    sequence = [random_readings(rng, episodes, robots) for _ in range(steps)]
    batch_state = initial_input_state(episodes, robots)
    alone = {(b, i): initial_input_state(1, 1) for b in range(episodes) for i in range(robots)}
    for readings in sequence:
        batch_inputs, batch_state = process_readings(readings, batch_state, np.arange(robots))
        for (b, i), state in alone.items():
            single, alone[(b, i)] = process_readings(
                slice_readings(readings, b, slice(i, i + 1)), state, [[i]])
            assert_inputs_identical(batch_inputs, single, b, slice(i, i + 1))


def test_inputs_can_be_gathered_for_a_subset_of_robots():
    inputs, _ = process_readings(
        make_readings(batch=(2, 3)), initial_input_state(2, 3), np.arange(3))
    subset = inputs.take(np.array([[True, False, True], [False, False, True]]))
    assert subset.floor.shape == (3,) and subset.neighbour_count.shape == (3,)


@pytest.mark.parametrize('index', [np.array([3, 0, 0, 2]), np.array([-1]),
                                   np.array([1, 2], dtype=np.uint64), np.array(2),
                                   np.array([[1, 3], [0, 0]])])
def test_an_integer_index_selects_episodes_as_numpy_indexing_does(index):
    readings = synthetic_readings(5, 4, 3, 1)[0]
    inputs, _ = process_readings(readings, initial_input_state(4, 3), np.arange(3))
    taken = inputs.take(index)
    for name in MODULE_INPUT_FIELDS:
        expected, got = getattr(inputs, name)[index], getattr(taken, name)
        assert (got.shape, got.dtype) == (expected.shape, expected.dtype)
        assert got.tobytes() == expected.tobytes()
