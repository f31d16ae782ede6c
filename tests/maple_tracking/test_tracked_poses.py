"""Tracked poses: who is tracked, headings of quaternions, and the marker-to-robot map."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st
import pytest

from maple_tracking.tracked_poses import (
    load_marker_map,
    MarkerMapError,
    PoseBoard,
    vrpn_topic,
    yaw_of_quaternion,
)


@given(st.floats(-math.pi + 1e-9, math.pi - 1e-9))
def test_the_heading_of_a_turn_about_the_vertical_comes_back(yaw):
    assert yaw_of_quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)) == pytest.approx(
        yaw, abs=1e-12)


def test_a_tilted_body_keeps_its_heading():
    # 90 degrees of yaw, then 10 degrees of roll about the body's own x axis
    yaw, roll = math.pi / 2, math.radians(10)
    w = math.cos(yaw / 2) * math.cos(roll / 2)
    x = math.cos(yaw / 2) * math.sin(roll / 2)
    y = math.sin(yaw / 2) * math.sin(roll / 2)
    z = math.sin(yaw / 2) * math.cos(roll / 2)
    assert yaw_of_quaternion(x, y, z, w) == pytest.approx(yaw, abs=1e-12)


def test_a_robot_is_tracked_for_two_control_periods_after_it_was_seen():
    board = PoseBoard(2)
    board.update(0, 0.1, 0.2, 0.3, now_s=5.0)
    assert not board.all_seen()
    snapshot = board.snapshot(5.19)
    assert snapshot.tracked == (True, False) and snapshot.position_m[0] == (0.1, 0.2)
    assert board.snapshot(5.21).tracked == (False, False)
    board.update(1, math.nan, 0.0, 0.0, now_s=5.2)  # a marker the camera did not find
    assert not board.all_seen()


def test_vrpn_topics():
    assert vrpn_topic('epuck_01') == '/vrpn_mocap/epuck_01/pose'


def test_a_marker_map_maps_array_positions_to_robots(tmp_path):
    path = tmp_path / 'markers.yaml'
    path.write_text('epuck_01: 4\nepuck_02: 0\n')
    assert load_marker_map(path, ['epuck_01', 'epuck_02']) == {4: 0, 0: 1}


@pytest.mark.parametrize('text, message', [
    ('epuck_01: 4\n', 'robot epuck_02 has no marker'),
    ('epuck_01: 4\nepuck_02: 1\nepuck_09: 2\n', 'robot epuck_09 is not in the trial'),
    ('epuck_01: 4\nepuck_02: 4\n', 'marker 4 is given to two robots'),
    ('epuck_01: -1\nepuck_02: 4\n', 'robot epuck_01: expected a marker index >= 0'),
    ('- 1\n', 'expected a mapping of robot name to marker index'),
    ('epuck_01: [', 'line'),
])
def test_a_bad_marker_map_is_one_line(tmp_path, text, message):
    path = tmp_path / 'markers.yaml'
    path.write_text(text)
    with pytest.raises(MarkerMapError, match=message) as caught:
        load_marker_map(path, ['epuck_01', 'epuck_02'])
    assert '\n' not in str(caught.value) and str(path) in str(caught.value)
