"""Plays every robot of a swarm with a fixed wheel command against a real simulator process.

    python scripted_swarm.py --mission FILE --seed 5 --out poses.npz

Starts `ros2 run maple_sim simulator`, answers each robot's readings of step t with the same
wheel speeds stamped t, and saves every step's tracked poses and robot 0's readings.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import subprocess
import sys
import time

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor

from maple_controller.reference_model import WheelCommand
from maple_controller.ros import conversions, topics
from maple_controller.ros.matching import once
from maple_sim.arena.mission import load_mission
from maple_sim.ros.conversions import msg_to_poses

ROS2 = str(Path(__file__).resolve().parents[2] / 'ros2_ws' / 'bin' / 'ros2')
WHEELS = (0.1, 0.12)
VALUE_POINT = np.dtype([('x', '<f8'), ('y', '<f8'), ('value', '<f8')])


class ScriptedSwarm:
    def __init__(self, num_robots: int) -> None:
        self.node = rclpy.create_node('scripted_swarm')
        self.num_robots = num_robots
        self.sensed: dict[tuple[int, int], dict[str, object]] = {}
        self.poses: dict[int, np.ndarray] = {}
        self.proximity: dict[int, np.ndarray] = {}
        command = WheelCommand.from_wheel_speeds(np.tile(WHEELS, (1, num_robots, 1)))
        self.template = conversions.wheel_command_to_msgs(command, 0, 0)
        self.publishers = []
        for robot in range(num_robots):
            namespace = topics.robot_namespace(robot)
            self.publishers.append(self.node.create_publisher(
                topics.CMD_VEL.msg_type, topics.CMD_VEL.in_namespace(namespace),
                topics.CMD_VEL.qos))
            for topic in topics.ROBOT_SENSOR_TOPICS:
                self.node.create_subscription(
                    topic.msg_type, topic.in_namespace(namespace),
                    self._sensor(robot, topic.name), topic.qos)
        poses = self.node.create_subscription(
            topics.TRACKING_POSES.msg_type, topics.TRACKING_POSES.name, self._on_poses,
            topics.TRACKING_POSES.qos)
        # Stands in for the tracker the simulator awaits: its first score says this reader
        # of the poses has matched the simulator.
        score = self.node.create_publisher(topics.TRACKING_SCORE.msg_type,
                                           topics.TRACKING_SCORE.name, topics.TRACKING_SCORE.qos)
        once(self.node, lambda: poses.get_publisher_count() > 0,
             lambda: score.publish(conversions.score_to_msg(0.0)))

    def _sensor(self, robot: int, name: str):
        def keep(msg: object) -> None:
            step = conversions.stamp_to_step(msg.header.stamp)
            got = self.sensed.setdefault((robot, step), {})
            got[name] = msg
            if robot == 0 and name == 'proximity':
                self.proximity[step] = np.frombuffer(bytes(msg.data), dtype=VALUE_POINT)['value']
            if len(got) == 4:
                reply = self.template[robot]
                reply.header.stamp = conversions.step_to_stamp(step)
                self.publishers[robot].publish(reply)
        return keep

    def _on_poses(self, msg: object) -> None:
        step = conversions.stamp_to_step(msg.header.stamp)
        self.poses[step] = msg_to_poses(msg).position_m[0]


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--mission', required=True)
    parser.add_argument('--seed', default='5')
    parser.add_argument('--out', required=True)
    args = parser.parse_args()
    mission = load_mission(args.mission)
    rclpy.init()
    swarm = ScriptedSwarm(mission.num_robots)
    simulator = subprocess.Popen([ROS2, 'run', 'maple_sim', 'simulator', '--ros-args', '-p',
                                  f'mission:={args.mission}', '-p', f'seed:={args.seed}', '-p',
                                  'exit_when_done:=true', '-p', 'wait_for_tracker:=true'])
    executor = SingleThreadedExecutor()
    executor.add_node(swarm.node)
    deadline = time.monotonic() + 120
    while len(swarm.poses) <= mission.duration_steps and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    code = simulator.wait(timeout=30)
    steps = sorted(swarm.poses)
    np.savez(args.out, steps=np.array(steps), poses=np.array([swarm.poses[s] for s in steps]),
             proximity=np.array([swarm.proximity[s] for s in sorted(swarm.proximity)]))
    rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
