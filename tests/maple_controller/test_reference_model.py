"""RM1.1 as data: layout constants, and readings / commands that reject what RM1.1 cannot be."""

from __future__ import annotations

import dataclasses
import math

from hypothesis import given
import numpy as np
import pytest

from maple_controller.reference_model import (
    AXLE_LENGTH_M,
    LABEL_ANGLES_RAD,
    MAX_WHEEL_SPEED_M_S,
    WheelCommand,
)
from maple_controller.validation import ReadingsError
from support.readings import quiet_readings, sensor_readings, wheel_commands


def test_label_angles_are_the_reference_controllers_in_degrees():
    degrees = [math.degrees(a) for a in LABEL_ANGLES_RAD]
    assert degrees == pytest.approx([17.0, 50.0, 90.0, 150.0, 210.0, 270.0, 310.0, 343.1],
                                    abs=0.05)


def test_readings_report_their_batch_sizes():
    readings = quiet_readings(3, 5)
    assert (readings.num_episodes, readings.num_robots, readings.num_senders) == (3, 5, 5)


def test_readings_are_frozen_copies():
    proximity = np.zeros((1, 2, 8))
    readings = dataclasses.replace(quiet_readings(1, 2), proximity=proximity)
    proximity[0, 0, 0] = 0.5
    assert readings.proximity[0, 0, 0] == 0.0
    with pytest.raises(ValueError):
        readings.proximity[0, 0, 0] = 1.0


@pytest.mark.parametrize('field, index, value, message', [
    ('proximity', (0, 1, 7), 1.5, r'proximity\[0, 1, 7\] = 1.5 is outside \[0.0, 1.0\]'),
    ('light', (0, 0, 2), -0.01, r'light\[0, 0, 2\]'),
    ('ground', (0, 1, 0), float('nan'), r'ground\[0, 1, 0\] = nan'),
])
def test_out_of_range_values_are_rejected_naming_field_and_index(field, index, value, message):
    array = np.array(getattr(quiet_readings(1, 2), field))
    array[index] = value
    with pytest.raises(ReadingsError, match=message):
        dataclasses.replace(quiet_readings(1, 2), **{field: array})


def test_a_range_beyond_the_communication_range_is_rejected():
    base = quiet_readings(1, 2)
    received = np.array(base.rab_received)
    received[0, 0, 1] = True
    ranges = np.zeros((1, 2, 2))
    ranges[0, 0, 1] = 63.5
    with pytest.raises(ReadingsError, match=r'rab_range_cm\[0, 0, 1\] = 63.5'):
        dataclasses.replace(base, rab_received=received, rab_range_cm=ranges)


def test_a_bearing_without_a_message_is_rejected():
    bearings = np.zeros((1, 2, 2))
    bearings[0, 1, 0] = 0.3
    with pytest.raises(ReadingsError, match=r'rab_bearing_rad\[0, 1, 0\] is set but no message'):
        dataclasses.replace(quiet_readings(1, 2), rab_bearing_rad=bearings)


def test_a_wrong_shape_is_rejected_naming_the_field():
    with pytest.raises(ReadingsError, match=r'light: expected shape \(1, 2, 8\), got \(1, 2, 7\)'):
        dataclasses.replace(quiet_readings(1, 2), light=np.zeros((1, 2, 7)))


def test_received_flags_must_be_booleans():
    with pytest.raises(ReadingsError, match='rab_received: expected booleans'):
        dataclasses.replace(quiet_readings(1, 2), rab_received=np.zeros((1, 2, 2)))


@given(sensor_readings())
def test_valid_readings_are_identical_to_a_copy_of_themselves(readings):
    assert readings.identical_to(dataclasses.replace(readings))


def test_wheel_speeds_come_back_from_body_velocities():
    speeds = np.array([[[0.12, 0.12], [-0.12, 0.12], [0.05, -0.02]]])
    command = WheelCommand.from_wheel_speeds(speeds)
    assert command.linear_m_s[0].tolist() == pytest.approx([0.12, 0.0, 0.015])
    assert command.angular_rad_s[0, 1] == pytest.approx(0.24 / AXLE_LENGTH_M)
    np.testing.assert_allclose(command.wheel_speeds(), speeds, rtol=0, atol=1e-15)


@given(wheel_commands())
def test_any_command_built_from_valid_wheel_speeds_is_valid(command):
    assert np.abs(command.wheel_speeds()).max() <= MAX_WHEEL_SPEED_M_S + 1e-12


def test_a_wheel_speed_beyond_the_limit_is_rejected():
    with pytest.raises(ReadingsError, match=r'wheel_speeds\[0, 0, 1\] = 0.13'):
        WheelCommand.from_wheel_speeds(np.array([[[0.1, 0.13]]]))


@given(sensor_readings(max_episodes=4))
def test_the_readings_of_some_episodes_are_those_episodes_frozen(readings):
    episodes = np.arange(readings.num_episodes)[::-1]
    subset = readings.of_episodes(episodes)
    for field in ('proximity', 'light', 'ground', 'rab_received', 'rab_range_cm',
                  'rab_bearing_rad'):
        whole = getattr(readings, field)
        assert getattr(subset, field).tobytes() == whole[episodes].tobytes()
        assert not getattr(subset, field).flags.writeable
    assert (subset.num_episodes, subset.num_robots) == (readings.num_episodes,
                                                        readings.num_robots)
