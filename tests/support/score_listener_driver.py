"""Plays a tracker that sends `--scores K` scores to a graph launcher's `ScoreListener`.

    python score_listener_driver.py --scores 6 --steps 5

The tracker's part is a plain publisher of /tracking/score in this process; it sends its K
scores at once and 'exits' once they are acknowledged, as the real one does. Prints one JSON
object: the final score the listener returns, or the error it raises.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import rclpy
from rclpy.duration import Duration
from std_msgs.msg import Float64

from maple_controller.ros import topics
from maple_design.ros.graph_runner import GraphError, ScoreListener


class ExitedTracker:
    """A tracker process that has exited with status 0."""

    def poll(self) -> int:
        return 0


class QuietGraph:
    """A graph whose only process is the exited tracker, and nothing failed."""

    processes = {'tracker': ExitedTracker()}

    def failed(self) -> None:
        return None


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--scores', type=int, required=True)
    parser.add_argument('--steps', type=int, required=True)
    args = parser.parse_args()
    domain = int(os.environ['ROS_DOMAIN_ID'])
    listener = ScoreListener(domain, args.steps)
    rclpy.init(domain_id=domain)
    node = rclpy.create_node('tracker')
    publisher = node.create_publisher(  # the tracker's QoS
        Float64, topics.TRACKING_SCORE.name,
        topics.TRACKING_SCORE.qos_for_whole_episode(args.steps))
    graph = QuietGraph()
    try:
        listener.wait_for_tracker(graph, 20.0)
        for score in range(args.scores):
            publisher.publish(Float64(data=float(score)))
        publisher.wait_for_all_acked(Duration(seconds=10))
        print(json.dumps({'score': listener.final_score(graph, 20.0)}))
    except GraphError as error:
        print(json.dumps({'error': str(error)}))
    finally:
        listener.close()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
