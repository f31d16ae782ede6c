"""Message <-> batch value conversions of the topic contract round-trip, and reject bad input."""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistStamped
from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.contract.markers import ArenaMarker, MarkerShape
from maple_controller.reference_model import SensorReadings
from maple_controller.ros import conversions, topics
from maple_controller.ros.conversions import MessageError
from maple_controller.validation import ReadingsError
from support.readings import quiet_readings, sensor_readings, wheel_commands


def robot_msgs(readings: SensorReadings, episode: int, step: int):
    return [conversions.readings_to_msgs(readings, episode, robot, step)
            for robot in range(readings.num_robots)]


@given(sensor_readings(), st.integers(0, 10**6))
def test_readings_round_trip_bit_for_bit(readings, step):
    for episode in range(readings.num_episodes):
        back = conversions.msgs_to_readings(robot_msgs(readings, episode, step),
                                            readings.num_senders)
        one = SensorReadings(*(getattr(readings, f)[episode:episode + 1]
                               for f in ('proximity', 'light', 'ground', 'rab_received',
                                         'rab_range_cm', 'rab_bearing_rad')))
        assert back.identical_to(one)


@given(sensor_readings(max_episodes=1), st.integers(0, 10**6))
def test_every_sensor_message_is_stamped_with_its_step(readings, step):
    for msgs in robot_msgs(readings, 0, step):
        for topic in topics.ROBOT_SENSOR_TOPICS:
            assert conversions.stamp_to_step(getattr(msgs, topic.name).header.stamp) == step


@given(wheel_commands())
def test_wheel_commands_round_trip_bit_for_bit(command):
    for episode in range(command.linear_m_s.shape[0]):
        back = conversions.msgs_to_wheel_command(
            conversions.wheel_command_to_msgs(command, episode, 5))
        assert back.linear_m_s.tobytes() == command.linear_m_s[episode:episode + 1].tobytes()
        assert back.angular_rad_s.tobytes() == command.angular_rad_s[episode:episode + 1].tobytes()


@given(st.integers(0, 10**9))
def test_steps_round_trip_through_the_clock(step):
    assert conversions.clock_to_step(conversions.step_to_clock(step)) == step


def test_step_twelve_is_one_point_two_seconds():
    stamp = conversions.step_to_stamp(12)
    assert (stamp.sec, stamp.nanosec) == (1, 200_000_000)


def test_a_stamp_between_control_steps_is_rejected():
    with pytest.raises(MessageError, match='1.050000000 s is not a whole control step'):
        conversions.stamp_to_step(Time(sec=1, nanosec=50_000_000))


@given(st.floats(-1e6, 1e6))
def test_scores_round_trip_exactly(score):
    assert conversions.msg_to_score(conversions.score_to_msg(score)) == score


def test_markers_round_trip():
    markers = [
        ArenaMarker('floor', 0, MarkerShape.CYLINDER, (0.5, 0.0, 0.0), 0.0, (0.6, 0.6, 0.001),
                    (0.0, 0.0, 0.0, 1.0)),
        ArenaMarker('walls', 3, MarkerShape.TRIANGLE_LIST, (0.0, 0.0, 0.0), 0.5, (1.0, 1.0, 1.0),
                    (0.5, 0.25, 0.75, 1.0), ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 0.0))),
    ]
    back = conversions.msg_to_markers(conversions.markers_to_msg(markers))
    assert [(m.namespace, m.marker_id, m.shape, m.points_m) for m in back] == \
        [(m.namespace, m.marker_id, m.shape, m.points_m) for m in markers]
    assert back[1].yaw_rad == pytest.approx(0.5)
    assert back[1].rgba == markers[1].rgba  # exact in float32


def test_a_proximity_cloud_with_a_missing_point_is_rejected_naming_the_topic():
    msgs = robot_msgs(quiet_readings(1, 1), 0, 0)[0]
    msgs.proximity.width = 7
    with pytest.raises(MessageError, match='proximity: data holds 192 bytes, not 7 points'):
        conversions.msgs_to_readings([msgs], 1)


def test_a_cloud_with_other_fields_is_rejected():
    msgs = robot_msgs(quiet_readings(1, 1), 0, 0)[0]
    msgs.light.fields[2].name = 'intensity'
    with pytest.raises(MessageError, match='light: fields .* differ from the contract'):
        conversions.msgs_to_readings([msgs], 1)


def test_an_out_of_range_received_value_is_rejected_naming_the_field():
    msgs = robot_msgs(quiet_readings(1, 1), 0, 0)[0]
    data = np.frombuffer(bytes(msgs.ground.data), dtype=[('x', '<f8'), ('y', '<f8'),
                                                        ('value', '<f8')]).copy()
    data['value'][1] = 1.25
    msgs.ground.data = data.tobytes()
    with pytest.raises(ReadingsError, match=r'ground\[0, 0, 1\] = 1.25 is outside'):
        conversions.msgs_to_readings([msgs], 1)


def test_a_message_from_an_unknown_sender_is_rejected():
    readings = quiet_readings(1, 3)
    received = np.zeros((1, 3, 3), bool)
    received[0, 0, 2] = True
    ranges = np.where(received, 10.0, 0.0)
    readings = SensorReadings(readings.proximity, readings.light, readings.ground, received,
                              ranges, np.zeros((1, 3, 3)))
    msgs = robot_msgs(readings, 0, 0)[:1]
    with pytest.raises(MessageError, match=r'senders \[2\] must be distinct robot indices'):
        conversions.msgs_to_readings(msgs, 2)


def test_a_twist_a_differential_drive_cannot_follow_is_rejected():
    msg = TwistStamped()
    msg.twist.linear.y = 0.01
    with pytest.raises(MessageError, match='only twist.linear.x and twist.angular.z'):
        conversions.msgs_to_wheel_command([msg])


def test_a_too_fast_twist_is_rejected_naming_the_wheel():
    msg = TwistStamped()
    msg.twist.linear.x = 0.2
    with pytest.raises(ReadingsError, match=r'wheel_speeds\[0, 0, 0\] = 0.2'):
        conversions.msgs_to_wheel_command([msg])


def test_topic_names_follow_the_contract():
    names = topics.all_topic_names(20)
    assert names[:5] == ['/epuck_00/proximity', '/epuck_00/light', '/epuck_00/ground',
                         '/epuck_00/range_and_bearing', '/epuck_00/cmd_vel']
    assert '/epuck_19/cmd_vel' in names
    assert names[-4:] == ['/clock', '/tracking/poses', '/tracking/score', '/arena/markers']
    assert len(set(names)) == len(names) == 20 * 5 + 4
