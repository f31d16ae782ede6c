"""Publishes a latched score and runs `ros2 run maple_design echo` on it; prints its output.

    python echo_driver.py [ECHO ARGUMENTS...]   (default: /tracking/score --once)

Prints one JSON object: the echo's return code, standard output and standard error.
"""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64

from maple_controller.ros import topics

ROS2 = str(Path(__file__).resolve().parents[2] / 'ros2_ws' / 'bin' / 'ros2')


def main() -> int:
    arguments = sys.argv[1:] or ['/tracking/score', '--once']
    rclpy.init()
    node = rclpy.create_node('score_publisher')
    score = topics.TRACKING_SCORE
    node.create_publisher(score.msg_type, score.name, score.qos).publish(Float64(data=0.25))
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    echo = subprocess.Popen([ROS2, 'run', 'maple_design', 'echo', *arguments],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    while echo.poll() is None:
        executor.spin_once(timeout_sec=0.05)
    print(json.dumps({'returncode': echo.returncode, 'stdout': echo.stdout.read(),
                      'stderr': echo.stderr.read()}))
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
