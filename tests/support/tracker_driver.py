"""Drives a real tracker process: publishes a scripted foraging episode, collects the scores.

    python tracker_driver.py --out result.json [--skip 7] [--stall 30]

Robot 0 makes two trips from a source to the nest; the others stay still. Every step is sent
in lockstep (the next poses only after the score of the last ones came back), starting once
the tracker's first score (sent when its reader has matched this publisher) is heard. With
`--stall N` the tracker is stopped (SIGSTOP) while the first N steps are sent at once, as a
tracker starved of CPU on a loaded machine falls behind a simulator that does not wait for it.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor

from maple_controller.ros import topics
from maple_sim.poses import RobotPoses
from maple_sim.ros.conversions import poses_to_msg

ROS2 = str(Path(__file__).resolve().parents[2] / 'ros2_ws' / 'bin' / 'ros2')
ROBOTS, STEPS = 20, 1200


def scripted_position(step: int) -> np.ndarray:
    position = np.tile([0.0, 0.6], (ROBOTS, 1))
    phase = step % 400
    position[0] = (-0.75, 0.0) if phase < 200 else (0.0, -0.9)
    return position


def executable_of(stand_in: subprocess.Popen) -> int:
    """The pid of the tracker itself: `ros2 run` (the stand-in, as ros2cli) is its parent, and
    SIGSTOP, which no process can pass on, must reach the tracker."""
    children = Path(f'/proc/{stand_in.pid}/task/{stand_in.pid}/children').read_text().split()
    return int(children[0])


def run(skip: int, stall: int) -> dict:
    tracker = subprocess.Popen(
        [ROS2, 'run', 'maple_tracking', 'tracker', '--ros-args', '-p', 'mission:=foraging'],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        env={**os.environ, 'RCUTILS_LOGGING_BUFFERED_STREAM': '0'})
    node = rclpy.create_node('tracker_driver')
    scores: list[float] = []
    node.create_subscription(topics.TRACKING_SCORE.msg_type, topics.TRACKING_SCORE.name,
                             lambda msg: scores.append(msg.data), topics.TRACKING_SCORE.qos)
    publisher = node.create_publisher(topics.TRACKING_POSES.msg_type, topics.TRACKING_POSES.name,
                                      topics.TRACKING_POSES.qos)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + 30
    while (publisher.get_subscription_count() == 0 or not scores) and \
            time.monotonic() < deadline:  # matched both ways: the tracker's first score is out
        executor.spin_once(timeout_sec=0.1)
    stalled = executable_of(tracker) if stall > 0 else None
    if stalled is not None:
        os.kill(stalled, signal.SIGSTOP)
    expected = len(scores)
    for step in range(STEPS + 1):
        if step == skip:
            continue
        poses = RobotPoses(position_m=scripted_position(step)[None], yaw_rad=np.zeros((1, ROBOTS)))
        expected += step > 0  # the starting positions are not scored
        publisher.publish(poses_to_msg(poses, 0, step))
        if step == stall and stalled is not None:
            time.sleep(0.5)  # every stalled step has reached the stopped tracker's host
            os.kill(stalled, signal.SIGCONT)
        if step < stall:
            continue
        while len(scores) < expected and time.monotonic() < deadline + 60:
            executor.spin_once(timeout_sec=0.05)
    tracker.send_signal(signal.SIGINT)
    output, _ = tracker.communicate(timeout=20)
    return {'scores': scores, 'output': output, 'returncode': tracker.returncode}


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--out', required=True)
    parser.add_argument('--skip', type=int, default=-1)
    parser.add_argument('--stall', type=int, default=0)
    args = parser.parse_args()
    rclpy.init()
    try:
        Path(args.out).write_text(json.dumps(run(args.skip, args.stall)))
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    sys.exit(main())
