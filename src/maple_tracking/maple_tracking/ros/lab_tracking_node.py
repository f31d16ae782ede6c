"""`ros2 run maple_tracking lab_tracker`: a trial's clock, its tracked poses and virtual sensors.

On the lab computer, beside the tracker that scores: it takes every robot's pose from the
lab's tracking system (`vrpn_mocap` PoseStamped topics, or a PoseArray of markers with a
marker-to-robot map), waits until every robot is seen and its bridge and controller are up,
and (unless told not to) the tracker has sent its first score, then runs the trial's
control steps on a 10 Hz wall timer. At step t it publishes /clock (t x 0.1 s, which the
bridges sample the drivers on), /tracking/poses stamped t (which `tracker` scores live, as
it scores a simulated episode), and each tracked robot's virtual range-and-bearing (and, for
robots without a ground module, ground) readings stamped t. The arena's markers are
published once, latched, as the simulator publishes them. A robot not seen for two control
periods gets no virtual readings, so its controller does not answer and its bridge stops
its wheels; it takes part again once seen.
"""

from __future__ import annotations

import sys
import time

from geometry_msgs.msg import PoseArray, PoseStamped
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from maple_controller.contract import world_payloads
from maple_controller.reference_model import CONTROL_PERIOD_S, SensorReadings
from maple_controller.ros import conversions, topics
from maple_controller.ros.matching import SETTLE_S
from maple_controller.ros.shutdown import shut_down, stopped_by_signals
from maple_sim.arena.markers import arena_markers
from maple_sim.arena.mission import load_mission, MissionError
from maple_tracking.tracked_poses import (
    load_marker_map,
    MarkerMapError,
    PoseBoard,
    vrpn_topic,
    yaw_of_quaternion,
)
from maple_tracking.virtual_sensors import VirtualSensors

TRACKER_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
"""Motion capture publishes best effort at about 100 Hz; only the latest pose matters."""

MARKERS_TOPIC = '/aruco_poses'


class LabTrackingNode(Node):
    """The trial's control steps, driven by a lab's tracking system.

    Parameters:
        mission (string): the mission (its size is the number of robots named).
        seed (int): the trial's seed, which keys the virtual sensors' draws (default 1).
        robots (string): the lab names of the robots, comma-separated, in contract order.
        tracking (string): 'vrpn' (default) or 'markers'.
        markers_topic (string): the PoseArray of markers (default '/aruco_poses').
        marker_map (string): YAML {robot name: marker index in the PoseArray}, for markers.
        virtual_ground (bool): publish every robot's ground reading (robots without the
            ground module; default false).
        wait_for_tracker (bool): start only once the tracker's first score is heard, so that
            it scores every step (default true).
        start_timeout_s (double): longest wait for every robot to be seen and connected.
    """

    def __init__(self) -> None:
        """Read the parameters and subscribe to the lab's tracking system."""
        super().__init__('lab_tracker')
        declare = self.declare_parameter
        self.mission = load_mission(declare('mission', 'aggregation').value)
        self.names = [n.strip() for n in declare('robots', '').value.split(',') if n.strip()]
        if len(self.names) != self.mission.num_robots or len(set(self.names)) != len(self.names):
            raise ValueError(f'parameter robots must name {self.mission.num_robots} distinct '
                             f"robots (the mission's swarm), got {len(self.names)}")
        self.sensors = VirtualSensors(self.mission, int(declare('seed', 1).value))
        self.virtual_ground = bool(declare('virtual_ground', False).value)
        self.wait_for_tracker = bool(declare('wait_for_tracker', True).value)
        self.start_timeout_s = float(declare('start_timeout_s', 120.0).value)
        self._tracker_heard = False
        self.board = PoseBoard(len(self.names))
        self.step = -1
        self._lost: set[int] = set()
        tracking = declare('tracking', 'vrpn').value
        if tracking == 'vrpn':
            for robot, name in enumerate(self.names):
                self.create_subscription(PoseStamped, vrpn_topic(name),
                                         self._vrpn_keeper(robot), TRACKER_QOS)
        elif tracking == 'markers':
            self.markers = load_marker_map(declare('marker_map', '').value, self.names)
            self.create_subscription(PoseArray, declare('markers_topic', MARKERS_TOPIC).value,
                                     self._on_markers, TRACKER_QOS)
        else:
            raise ValueError(f"parameter tracking must be 'vrpn' or 'markers', got '{tracking}'")
        self._create_publishers()

    def _create_publishers(self) -> None:
        self._clock_publisher = self.create_publisher(topics.CLOCK.msg_type, topics.CLOCK.name,
                                            topics.CLOCK.qos)
        self._poses = self.create_publisher(topics.TRACKING_POSES.msg_type,
                                            topics.TRACKING_POSES.name, topics.TRACKING_POSES.qos)
        self._markers = self.create_publisher(topics.ARENA_MARKERS.msg_type,
                                              topics.ARENA_MARKERS.name, topics.ARENA_MARKERS.qos)
        sensors = (topics.RANGE_AND_BEARING,) + ((topics.GROUND,) if self.virtual_ground else ())
        self._sensors = [{t.name: self.create_publisher(
            t.msg_type, t.in_namespace(topics.robot_namespace(r)), t.qos) for t in sensors}
            for r in range(len(self.names))]
        self._commands = [self.create_subscription(
            topics.CMD_VEL.msg_type, topics.CMD_VEL.in_namespace(topics.robot_namespace(r)),
            lambda _: None, topics.CMD_VEL.qos) for r in range(len(self.names))]
        self._bridges = [self.create_subscription(
            topics.PROXIMITY.msg_type, topics.PROXIMITY.in_namespace(topics.robot_namespace(r)),
            lambda _: None, topics.PROXIMITY.qos) for r in range(len(self.names))]
        self._score = self.create_subscription(
            topics.TRACKING_SCORE.msg_type, topics.TRACKING_SCORE.name, self._on_score,
            topics.TRACKING_SCORE.qos)
        self._markers.publish(conversions.markers_to_msg(arena_markers(self.mission)))

    def _on_score(self, _: object) -> None:
        self._tracker_heard = True

    def _vrpn_keeper(self, robot: int):  # noqa: ANN202 - returns a subscription callback
        def keep(msg: PoseStamped) -> None:
            self._keep(robot, msg.pose)
        return keep

    def _on_markers(self, msg: PoseArray) -> None:
        for index, pose in enumerate(msg.poses):
            if index in self.markers:
                self._keep(self.markers[index], pose)

    def _keep(self, robot: int, pose: object) -> None:
        q = pose.orientation
        self.board.update(robot, pose.position.x, pose.position.y,
                          yaw_of_quaternion(q.x, q.y, q.z, q.w), time.monotonic())

    def waiting_for(self) -> str | None:
        """Say what the trial still waits for before step 0, or None once ready."""
        tracked = self.board.snapshot(time.monotonic()).tracked
        unseen = [n for n, seen in zip(self.names, tracked, strict=True) if not seen]
        if unseen:
            return f'the tracking system does not see {", ".join(unseen)}'
        down = [n for r, n in enumerate(self.names)
                if self._commands[r].get_publisher_count() == 0
                or self._bridges[r].get_publisher_count() == 0
                or any(p.get_subscription_count() == 0 for p in self._sensors[r].values())]
        if down:
            return f'no controller or bridge for {", ".join(down)}'
        if self.wait_for_tracker and not self._tracker_heard:
            return 'no score from the tracker (ros2 run maple_tracking tracker)'
        return None

    def publish_step(self) -> None:
        """Publish the next control step: clock, poses, virtual readings of tracked robots."""
        self.step += 1
        step, snapshot = self.step, self.board.snapshot(time.monotonic())
        self._say_lost(snapshot.tracked)
        self._clock_publisher.publish(conversions.step_to_clock(step))
        virtual = self.sensors.readings(snapshot.position_m, snapshot.yaw_rad,
                                        snapshot.tracked, step)
        position, yaw = np.array(snapshot.position_m), np.array(snapshot.yaw_rad)
        self._poses.publish(conversions.payload_to_msg(
            world_payloads.poses_to_payload(position, yaw, step), PoseArray))
        for robot, publishers in enumerate(self._sensors):
            if not snapshot.tracked[robot]:
                continue
            readings = SensorReadings(
                proximity=np.zeros((1, 1, 8)), light=np.zeros((1, 1, 8)),
                ground=virtual.ground[robot].reshape(1, 1, 3),
                rab_received=virtual.rab_received[robot].reshape(1, 1, -1),
                rab_range_cm=virtual.rab_range_cm[robot].reshape(1, 1, -1),
                rab_bearing_rad=virtual.rab_bearing_rad[robot].reshape(1, 1, -1))
            sensed = conversions.readings_to_msgs(readings, 0, 0, step,
                                                  topics.robot_frame(robot))
            for name, publisher in publishers.items():
                publisher.publish(getattr(sensed, name))

    def _say_lost(self, tracked: tuple[bool, ...]) -> None:
        lost = {r for r, seen in enumerate(tracked) if not seen}
        for robot in lost - self._lost:
            self.get_logger().warning(f'step {self.step}: {self.names[robot]} is lost; its '
                                      'wheels stop until it is seen again')
        for robot in self._lost - lost:
            self.get_logger().info(f'step {self.step}: {self.names[robot]} is tracked again')
        self._lost = lost

    def run(self, executor: SingleThreadedExecutor) -> int:
        """Wait for every robot, then run the mission's control steps; 0, or 1 on a time-out."""
        deadline = time.monotonic() + self.start_timeout_s
        while (reason := self.waiting_for()) is not None:
            if time.monotonic() > deadline:
                self.get_logger().error(f'trial never started: {reason}')
                return 1
            executor.spin_once(timeout_sec=0.05)
        settle = time.monotonic() + SETTLE_S
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.05)
        self.get_logger().info('every robot is seen and connected: step 0')
        self.publish_step()
        timer = self.create_timer(CONTROL_PERIOD_S, self.publish_step)
        while self.step < self.mission.duration_steps:
            executor.spin_once(timeout_sec=0.05)
        self.destroy_timer(timer)
        self.get_logger().info(f'trial finished after {self.step} steps')
        return 0


def main(args: list[str] | None = None) -> int:
    """Run one trial's steps; a bad parameter or file is one line and exit status 2."""
    rclpy.init(args=args)
    try:
        node = LabTrackingNode()
    except (MissionError, MarkerMapError, ValueError) as error:
        print(f'lab_tracker: {error}', file=sys.stderr)
        shut_down()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    code = 0
    try:
        with stopped_by_signals():
            code = node.run(executor)
    finally:
        node.destroy_node()
        shut_down()
    return code


if __name__ == '__main__':
    sys.exit(main())
