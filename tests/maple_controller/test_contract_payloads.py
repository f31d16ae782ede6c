"""The contract's payloads carry core values out and back exactly, without rclpy."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.contract import payloads, topics, world_payloads
from maple_controller.contract.markers import ArenaMarker, MarkerShape
from maple_controller.contract.payloads import MessageError
from maple_controller.reference_model import SensorReadings, WheelCommand
from support.readings import sensor_readings, wheel_commands


@given(sensor_readings(), st.integers(0, 10**6))
def test_reading_payloads_round_trip_bit_for_bit(readings, step):
    for episode in range(readings.num_episodes):
        sent = [payloads.readings_to_payloads(readings, episode, robot, step)
                for robot in range(readings.num_robots)]
        back = payloads.payloads_to_readings(sent, readings.num_senders)
        one = SensorReadings(*(getattr(readings, f)[episode:episode + 1]
                               for f in ('proximity', 'light', 'ground', 'rab_received',
                                         'rab_range_cm', 'rab_bearing_rad')))
        assert back.identical_to(one)
        assert sent[0].ground['header']['frame_id'] == 'epuck_00/base_link'


@given(wheel_commands())
def test_wheel_command_payloads_round_trip_bit_for_bit(command):
    back = payloads.payloads_to_wheel_command(
        payloads.wheel_command_to_payloads(command, 0, 5, first_robot=3))
    assert back.linear_m_s.tobytes() == command.linear_m_s[:1].tobytes()
    assert back.angular_rad_s.tobytes() == command.angular_rad_s[:1].tobytes()


def test_a_command_is_stamped_with_its_step_in_its_robots_frame():
    still = WheelCommand.from_wheel_speeds(np.zeros((1, 2, 2)))
    header = payloads.wheel_command_to_payloads(still, 0, 12, first_robot=4)[1]['header']
    assert header == {'stamp': {'sec': 1, 'nanosec': 200_000_000},
                      'frame_id': 'epuck_05/base_link'}


def test_a_stamp_between_control_steps_is_rejected():
    with pytest.raises(MessageError, match='/clock: stamp 1.050000000 s is not a whole'):
        payloads.stamp_to_step(1, 50_000_000, '/clock')


@given(st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi)),
                min_size=1, max_size=20))
def test_pose_payloads_keep_positions_exactly_and_headings_closely(poses):
    position, yaw = np.array([p[:2] for p in poses]), np.array([p[2] for p in poses])
    back_position, back_yaw = world_payloads.payload_to_poses(
        world_payloads.poses_to_payload(position, yaw, 3))
    assert back_position[0].tobytes() == position.tobytes()
    assert np.abs(np.angle(np.exp(1j * (back_yaw[0] - yaw)))).max() < 1e-12


def test_markers_round_trip_and_a_foreign_shape_is_named():
    markers = [ArenaMarker('lights', 0, MarkerShape.SPHERE, (0.1, 0.2, 0.3), 0.0,
                           (0.05, 0.05, 0.05), (1.0, 0.9, 0.1, 1.0))]
    payload = world_payloads.markers_to_payload(markers)
    assert world_payloads.payload_to_markers(payload) == markers
    payload['markers'][0]['type'] = 7
    with pytest.raises(MessageError, match='marker lights/0 has type 7'):
        world_payloads.payload_to_markers(payload)


def test_a_reader_nobody_waits_for_keeps_a_whole_episode():
    assert topics.STREAM_QOS.for_whole_episode(1200) == topics.Qos(depth=1201)
    assert topics.SCORE_QOS.with_depth_at_least(10) == topics.SCORE_QOS


def test_every_robot_has_a_transform_from_the_arena_with_its_pose_and_stamp():
    position_m = np.array([[0.5, -0.25], [1.0, 2.0]])
    tracked = world_payloads.poses_to_payload(position_m, np.array([0.3, -1.2]), 7)
    transforms = world_payloads.poses_payload_to_transforms_payload(tracked)['transforms']
    assert [t['child_frame_id'] for t in transforms] == [topics.robot_frame(0),
                                                         topics.robot_frame(1)]
    for transform, pose in zip(transforms, tracked['poses'], strict=True):
        assert transform['header'] == {'stamp': payloads.step_to_stamp(7),
                                       'frame_id': topics.ARENA_FRAME}
        assert transform['transform'] == {'translation': pose['position'],
                                          'rotation': pose['orientation']}
