"""RM1.1 noise: uniform sensor noise with clamping and wheel noise, keyed by robot and step.

Also covers the vectorised randomness helpers the noise keys are built on
(`stream_keys`, `uniform_from_keys`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from maple_controller.randomness import (
    random_bits,
    SeedError,
    standard_normal,
    Stream,
    stream_keys,
    uniform,
)
from maple_sim.arena.mission import load_mission
from maple_sim.poses import RobotPoses
from maple_sim.sensors.noise import NoiseKeys, seed_array
from maple_sim.sensors.suite import sense
from support.draws import bits_from_keys, uniform_from_keys

SEEDS = np.array([3, 11], dtype=np.uint64)
FIELDS = {Stream.PROXIMITY_NOISE: 'proximity', Stream.LIGHT_NOISE: 'light',
          Stream.GROUND_NOISE: 'ground'}


def sensor_noise(seeds, stream, step, num_robots):
    """The batch's noise of one sensor stream at `step`, (B, N, K)."""
    return getattr(NoiseKeys.for_episodes(seeds, num_robots).step_noise(step), FIELDS[stream])


def noisy_wheel_speeds(speeds, seeds, step):
    return speeds * NoiseKeys.for_episodes(seeds, speeds.shape[1]).wheel_factors(step)


def test_sensor_noise_is_uniform_within_plus_minus_0_05():
    noise = np.stack([sensor_noise(SEEDS, Stream.PROXIMITY_NOISE, step, 20)
                      for step in range(100)])  # 32 000 draws
    assert noise.min() >= -0.05 and noise.max() < 0.05
    assert noise.mean() == pytest.approx(0.0, abs=1e-3)
    assert noise.std() == pytest.approx(0.05 / math.sqrt(3), rel=0.02)
    counts, _ = np.histogram(noise, bins=10, range=(-0.05, 0.05))
    assert (np.abs(counts / noise.size - 0.1) < 0.01).all()


def test_a_noise_draw_is_keyed_by_seed_stream_robot_step_and_sensor():
    noise = sensor_noise(SEEDS, Stream.LIGHT_NOISE, 42, 20)
    assert noise[1, 7, 5] == 0.05 * (2.0 * uniform(11, Stream.LIGHT_NOISE, 7, 42, 5) - 1.0)
    # The same robot in a smaller swarm or a smaller batch draws the same numbers.
    np.testing.assert_array_equal(noise[1:, :4], sensor_noise(SEEDS[1:], Stream.LIGHT_NOISE,
                                                              42, 4))
    # Other purposes and other steps draw other numbers.
    assert not np.array_equal(noise, sensor_noise(SEEDS, Stream.PROXIMITY_NOISE, 42, 20))
    assert not np.array_equal(noise, sensor_noise(SEEDS, Stream.LIGHT_NOISE, 43, 20))


def test_noisy_readings_are_clamped_to_0_1():
    # 10 robots in the white nest (y < -0.6) and 10 on the black source at (0.75, 0), all
    # facing +x, their ground sensors 3 cm ahead.
    x = np.linspace(-0.1, 0.1, 10)
    position = np.stack([np.concatenate([x, x + 0.7]), np.repeat([-0.9, 0.0], 10)], axis=-1)
    robots = RobotPoses(position_m=np.stack([position, position]), yaw_rad=np.zeros((2, 20)))
    noisy = sense(robots, load_mission('foraging'), 0, SEEDS).ground
    assert ((noisy >= 0.0) & (noisy <= 1.0)).all()
    assert (noisy[:, 10:] < 0.05).all() and (noisy[:, :10] > 0.95).all()
    assert (noisy == 0.0).any() and (noisy == 1.0).any()  # the clamp did bite


def test_wheel_noise_is_multiplicative_with_relative_standard_deviation_0_05():
    speeds = np.full((2, 20, 2), 0.1)
    factors = np.stack([noisy_wheel_speeds(speeds, SEEDS, step) / 0.1 for step in range(200)])
    assert factors.mean() == pytest.approx(1.0, abs=2e-3)
    assert factors.std() == pytest.approx(0.05, rel=0.03)
    np.testing.assert_array_equal(noisy_wheel_speeds(np.zeros((2, 20, 2)), SEEDS, 0), 0.0)
    assert (np.abs(noisy_wheel_speeds(np.full((2, 20, 2), 0.12), SEEDS, 0)) > 0.12).any()


def test_wheel_noise_is_keyed_by_seed_robot_step_and_wheel():
    speeds = np.linspace(-0.12, 0.12, 2 * 5 * 2).reshape(2, 5, 2)
    noisy = noisy_wheel_speeds(speeds, SEEDS, 9)
    right_of_robot_3 = speeds[1, 3, 1] * (
        1.0 + 0.05 * standard_normal(11, Stream.WHEEL_NOISE, 3, 9, 1))
    assert noisy[1, 3, 1] == right_of_robot_3
    np.testing.assert_array_equal(noisy[:1, :2], noisy_wheel_speeds(speeds[:1, :2], SEEDS[:1], 9))


def test_seeds_are_checked():
    assert seed_array([0, 2**64 - 1]).dtype == np.uint64
    with pytest.raises(SeedError, match=r'seeds\[1\]'):
        seed_array([1, -1])


def test_noise_keys_draw_uniform_and_standard_normal_of_the_full_keys_bit_for_bit():
    keys = NoiseKeys.for_episodes(SEEDS, 20)
    noise = keys.step_noise(17)
    seed, robot = SEEDS[:, None, None], np.arange(20)[None, :, None]
    for stream, field in FIELDS.items():
        count = getattr(noise, field).shape[-1]
        draw = np.arange(count)[None, None, :]
        expected = 0.05 * (2.0 * uniform(seed, stream, robot, 17, draw) - 1.0)
        assert getattr(noise, field).tobytes() == expected.tobytes(), field
    speeds = np.linspace(-0.12, 0.12, 2 * 20 * 2).reshape(2, 20, 2)
    wheel = np.arange(2)[None, None, :]
    expected = speeds * (1.0 + 0.05 * standard_normal(seed, Stream.WHEEL_NOISE, robot, 9, wheel))
    assert (speeds * keys.wheel_factors(9)).tobytes() == expected.tobytes()
    loss = uniform(SEEDS[:, None, None], Stream.RAB_LOSS, np.arange(20)[None, :, None], 17,
                   np.arange(20)[None, None, :])
    assert uniform_from_keys(noise.rab_keys[..., None], 17,
                             np.arange(20)).tobytes() == loss.tobytes()
    np.testing.assert_array_equal(keys.take(np.array([1])).sensor, keys.sensor[1:])


def test_the_vectorised_randomness_helpers_equal_uniform_bit_for_bit():
    streams = np.array([Stream.PROXIMITY_NOISE, Stream.RAB_LOSS, Stream.EVOLUTION])
    seeds, robots = np.array([[0], [2**64 - 1]], dtype=np.uint64), np.arange(5)
    fused = uniform_from_keys(stream_keys(seeds[..., None], streams, robots[:, None]), 123, 4)
    for k, stream in enumerate(streams):
        assert fused[..., k].tobytes() == uniform(seeds, stream, robots, 123, 4).tobytes()
    keys = stream_keys(seeds, Stream.WHEEL_NOISE, robots)
    assert bits_from_keys(keys, 7, 3).tobytes() == random_bits(
        seeds, Stream.WHEEL_NOISE, robots, 7, 3).tobytes()
    with pytest.raises(ValueError, match='Stream'):
        stream_keys(1, np.array([999]), 0)
    with pytest.raises(ValueError, match='non-negative'):
        stream_keys(1, Stream.WHEEL_NOISE, -1)
