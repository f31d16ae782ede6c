"""The world's poses cross /tracking/poses with exact positions and headings within ulps."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.contract.payloads import MessageError
from maple_sim.poses import RobotPoses
from maple_sim.ros.conversions import msg_to_poses, poses_to_msg

positions = st.floats(-5.0, 5.0, allow_nan=False)


@given(st.lists(st.tuples(positions, positions, st.floats(-math.pi, math.pi)), min_size=1,
                max_size=20))
def test_poses_round_trip_positions_exactly_and_headings_closely(poses):
    value = RobotPoses(position_m=np.array([[p[:2] for p in poses]]),
                       yaw_rad=np.array([[p[2] for p in poses]]))
    back = msg_to_poses(poses_to_msg(value, 0, 3))
    assert back.position_m.tobytes() == value.position_m.tobytes()
    difference = np.angle(np.exp(1j * (back.yaw_rad - value.yaw_rad)))
    assert np.abs(difference).max() < 1e-12




def test_poses_outside_the_arena_frame_are_rejected():
    msg = poses_to_msg(RobotPoses(position_m=np.zeros((1, 2, 2)), yaw_rad=np.zeros((1, 2))), 0, 1)
    msg.header.frame_id = 'map'
    with pytest.raises(MessageError, match="frame 'map' is not 'arena'"):
        msg_to_poses(msg)
