"""The world's poses as /tracking/poses messages and back, for the simulator and the tracker.

The payload is the contract's (`maple_controller.contract.world_payloads`); this module only
wraps it in the world's validated value, `RobotPoses`, which the controller package does not
know.
"""

from __future__ import annotations

from geometry_msgs.msg import PoseArray

from maple_controller.contract import world_payloads
from maple_controller.ros.conversions import msg_to_payload, payload_to_msg
from maple_sim.poses import RobotPoses


def poses_to_msg(poses: RobotPoses, episode: int, step: int) -> PoseArray:
    """Return the /tracking/poses message of episode `episode`, in robot order."""
    return payload_to_msg(world_payloads.poses_to_payload(
        poses.position_m[episode], poses.yaw_rad[episode], step), PoseArray)


def msg_to_poses(msg: PoseArray) -> RobotPoses:
    """Return the (1, N) poses of a /tracking/poses message (yaw to within a few ulp).

    Raises:
        MessageError: when the poses are not in the arena frame.
    """
    position_m, yaw_rad = world_payloads.payload_to_poses(msg_to_payload(msg))
    return RobotPoses(position_m=position_m, yaw_rad=yaw_rad)
