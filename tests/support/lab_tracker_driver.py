"""Plays a lab's tracking system and its robots around a real `lab_tracker` and `tracker`.

    python lab_tracker_driver.py --mission short.yaml --tracking vrpn --out result.json
        [--marker-map markers.yaml] [--lose 3 --lose-at 8]

The robots stand still at `POSITIONS` / `YAWS`. This process publishes their poses as the
tracking system would (`vrpn`: one PoseStamped per robot at /vrpn_mocap/<name>/pose;
`markers`: one PoseArray of `NUM_MARKERS` markers, the robots' at the map's indices), best
effort every 20 ms. It stands in for every robot's bridge and controller (a proximity
publisher and a cmd_vel publisher per robot namespace, which the lab tracker waits for) and
records every robot's range-and-bearing and ground readings by step, decoded as a controller
decodes them. With `--lose R --lose-at S`, robot R's pose is no longer given (vrpn: not sent;
markers: NaN, a marker not found) from the /clock of step S on.

Writes JSON: the robots' positions and the yaws the sent quaternions carry, the readings by
robot and step, the tracker's scores, and both processes' output and exit statuses.
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path
import subprocess
import sys
import time

from geometry_msgs.msg import Pose, PoseArray, PoseStamped
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor

from maple_controller.contract import payloads
from maple_controller.contract.payloads import RobotSensorPayloads
from maple_controller.reference_model import SensorReadings
from maple_controller.ros import conversions, topics
from maple_tracking.ros.lab_tracking_node import MARKERS_TOPIC, TRACKER_QOS
from maple_tracking.tracked_poses import vrpn_topic, yaw_of_quaternion

ROS2 = str(Path(__file__).resolve().parents[2] / 'ros2_ws' / 'bin' / 'ros2')
NAMES = [f'epuck_{k:02d}' for k in range(1, 7)]
POSITIONS = [(0.50, 0.00), (0.62, 0.10), (0.40, -0.12), (0.30, 0.25), (0.75, -0.20),
             (-0.20, 0.05)]
YAWS = [0.0, 1.0, -2.0, 3.0, -0.5, 2.2]
NUM_MARKERS = 8
POSE_PERIOD_S = 0.02


def marker_of(robot: int) -> int:
    """The marker index robot `robot` wears (a permutation, leaving markers unmapped)."""
    return (3 * robot + 2) % NUM_MARKERS


def pose_of(robot: int) -> Pose:
    pose = Pose()
    pose.position.x, pose.position.y = POSITIONS[robot]
    pose.orientation.z, pose.orientation.w = math.sin(YAWS[robot] / 2), math.cos(YAWS[robot] / 2)
    return pose


def lost_pose() -> Pose:
    pose = Pose()
    pose.position.x = pose.position.y = math.nan
    pose.orientation.w = 1.0
    return pose


def sent_yaw(robot: int) -> float:
    q = pose_of(robot).orientation
    return yaw_of_quaternion(q.x, q.y, q.z, q.w)


def zero_payloads() -> RobotSensorPayloads:
    """Readings of nothing, to fill the payloads this driver does not receive."""
    zeros = SensorReadings(
        proximity=np.zeros((1, 1, 8)), light=np.zeros((1, 1, 8)), ground=np.zeros((1, 1, 3)),
        rab_received=np.zeros((1, 1, 1), dtype=bool), rab_range_cm=np.zeros((1, 1, 1)),
        rab_bearing_rad=np.zeros((1, 1, 1)))
    return payloads.readings_to_payloads(zeros, 0, 0, 0)


def decode(rab: dict, ground: dict | None) -> dict:
    """A robot's readings of one step, as a controller reads them."""
    zero = zero_payloads()
    read = payloads.payloads_to_readings(
        [RobotSensorPayloads(zero.proximity, zero.light,
                             ground if ground is not None else zero.ground, rab)], len(NAMES))
    return {'received': read.rab_received[0, 0].tolist(),
            'range_cm': read.rab_range_cm[0, 0].tolist(),
            'bearing_rad': read.rab_bearing_rad[0, 0].tolist(),
            'ground': read.ground[0, 0].tolist() if ground is not None else None}


class LabStandIn:
    """The tracking system and the robots' bridges and controllers, in one node."""

    def __init__(self, tracking: str, lose: int, lose_at: int) -> None:
        self.node = rclpy.create_node('lab_stand_in')
        self.tracking, self.lose, self.lose_at = tracking, lose, lose_at
        self.step = -1
        self.rab: dict[tuple[int, int], dict] = {}
        self.ground: dict[tuple[int, int], dict] = {}
        self.scores: list[float] = []
        node = self.node
        if tracking == 'vrpn':
            self.pose_publishers = [node.create_publisher(PoseStamped, vrpn_topic(name),
                                                          TRACKER_QOS) for name in NAMES]
        else:
            self.markers = node.create_publisher(PoseArray, MARKERS_TOPIC, TRACKER_QOS)
        self.keep = []
        for robot in range(len(NAMES)):
            namespace = topics.robot_namespace(robot)
            self.keep.append(node.create_publisher(
                topics.CMD_VEL.msg_type, topics.CMD_VEL.in_namespace(namespace),
                topics.CMD_VEL.qos))
            self.keep.append(node.create_publisher(
                topics.PROXIMITY.msg_type, topics.PROXIMITY.in_namespace(namespace),
                topics.PROXIMITY.qos))
            for topic, store in ((topics.RANGE_AND_BEARING, self.rab),
                                 (topics.GROUND, self.ground)):
                node.create_subscription(topic.msg_type, topic.in_namespace(namespace),
                                         self._recorder(robot, store), topic.qos)
        node.create_subscription(topics.CLOCK.msg_type, topics.CLOCK.name, self._on_clock,
                                 topics.CLOCK.qos)
        node.create_subscription(topics.TRACKING_SCORE.msg_type, topics.TRACKING_SCORE.name,
                                 lambda msg: self.scores.append(msg.data),
                                 topics.TRACKING_SCORE.qos)
        node.create_timer(POSE_PERIOD_S, self.publish_poses)

    def _recorder(self, robot: int, store: dict):  # noqa: ANN202 - a subscription callback
        def record(msg: object) -> None:
            step = conversions.stamp_to_step(msg.header.stamp)
            store[(robot, step)] = conversions.msg_to_payload(msg)
        return record

    def _on_clock(self, msg: object) -> None:
        self.step = max(self.step, conversions.clock_to_step(msg))

    def _given(self, robot: int) -> bool:
        return not (robot == self.lose and self.step >= self.lose_at)

    def publish_poses(self) -> None:
        if self.tracking == 'vrpn':
            for robot, publisher in enumerate(self.pose_publishers):
                if self._given(robot):
                    publisher.publish(PoseStamped(pose=pose_of(robot)))
            return
        markers = PoseArray()
        markers.poses = [lost_pose() for _ in range(NUM_MARKERS)]
        for robot in range(len(NAMES)):
            if self._given(robot):
                markers.poses[marker_of(robot)] = pose_of(robot)
        self.markers.publish(markers)

    def readings(self) -> dict:
        return {f'{robot} {step}': decode(rab, self.ground.get((robot, step)))
                for (robot, step), rab in sorted(self.rab.items())}


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--mission', required=True)
    parser.add_argument('--tracking', choices=['vrpn', 'markers'], required=True)
    parser.add_argument('--marker-map', default='')
    parser.add_argument('--seed', type=int, default=5)
    parser.add_argument('--lose', type=int, default=-1)
    parser.add_argument('--lose-at', type=int, default=0)
    parser.add_argument('--out', required=True)
    args = parser.parse_args()
    env = {**os.environ, 'RCUTILS_LOGGING_BUFFERED_STREAM': '0'}
    lab = subprocess.Popen(
        [ROS2, 'run', 'maple_tracking', 'lab_tracker', '--ros-args', '-p',
         f'mission:={args.mission}', '-p', f'robots:={",".join(NAMES)}', '-p',
         f'seed:={args.seed}', '-p', f'tracking:={args.tracking}', '-p',
         f'marker_map:={args.marker_map}', '-p', 'virtual_ground:=true', '-p',
         'start_timeout_s:=60.0'],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    tracker = subprocess.Popen(
        [ROS2, 'run', 'maple_tracking', 'tracker', '--ros-args', '-p',
         f'mission:={args.mission}', '-p', 'exit_when_done:=true'],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    rclpy.init()
    stand_in = LabStandIn(args.tracking, args.lose, args.lose_at)
    executor = SingleThreadedExecutor()
    executor.add_node(stand_in.node)
    deadline = time.monotonic() + 100
    while (lab.poll() is None or tracker.poll() is None) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    for process in (lab, tracker):
        if process.poll() is None:
            process.terminate()
    result = {
        'names': NAMES, 'positions': POSITIONS, 'yaws': [sent_yaw(r) for r in range(len(NAMES))],
        'readings': stand_in.readings(), 'scores': stand_in.scores,
        'lab_returncode': lab.wait(10), 'lab_output': lab.stdout.read(),
        'tracker_returncode': tracker.wait(10), 'tracker_output': tracker.stdout.read()}
    Path(args.out).write_text(json.dumps(result))
    stand_in.node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
