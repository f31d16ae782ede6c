"""`ros2 run maple_design live_view`: watch a running swarm in Foxglove, over its WebSocket.

Listens to the world's topics of the contract, wherever they come from (a graph episode's
simulator and tracker, a by-hand simulator, or a lab trial's lab tracker and tracker):
/arena/markers (the arena, latched), /tracking/poses (every robot's pose, each control step)
and /tracking/score. Serves them as Foxglove scene messages on ws://127.0.0.1:PORT, which
the Foxglove app opens as a live data source. It only listens: the episode or trial runs the
same whether a live view is attached or not.
"""

from __future__ import annotations

import sys

import rclpy
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from maple_controller.contract import world_payloads
from maple_controller.ros import conversions, topics
from maple_controller.ros.shutdown import shut_down, stopped_by_signals
from maple_design.live_view.server import DEFAULT_PORT, HOST, LiveViewError, LiveViewServer

REFRESH_PERIOD_S = 0.25
"""How soon a client that subscribes between two steps (or before the first) gets the arena."""
POSES_DEPTH = 100
"""Poses kept for a live view that falls behind a fast graph episode."""


class LiveViewNode(Node):
    """Serves the live view, fed from /arena/markers, /tracking/poses and /tracking/score.

    Parameters:
        port (int): the WebSocket port on 127.0.0.1 (default 8765; 0 takes a free one).
    """

    def __init__(self) -> None:
        """Start the server and subscribe to the world's topics.

        Raises:
            LiveViewError: on a port outside 0..65535 or one already taken.
        """
        super().__init__('live_view')
        try:
            port = self.declare_parameter('port', DEFAULT_PORT).value
        except InvalidParameterTypeException as error:
            raise LiveViewError(f'parameter port must be an integer: {error}') from error
        if not isinstance(port, int) or not 0 <= port <= 65535:
            raise LiveViewError(f'parameter port must be an integer in 0..65535, got {port!r}')
        self.server = LiveViewServer(port)
        markers, poses, score = topics.ARENA_MARKERS, topics.TRACKING_POSES, topics.TRACKING_SCORE
        self.create_subscription(markers.msg_type, markers.name, self._on_markers, markers.qos)
        self.create_subscription(poses.msg_type, poses.name, self._on_poses,
                                 poses.qos_with_depth_at_least(POSES_DEPTH))
        self.create_subscription(score.msg_type, score.name, self._on_score, score.qos)
        self.create_timer(REFRESH_PERIOD_S, self.server.refresh)

    def _on_markers(self, msg: object) -> None:
        try:
            self.server.show_arena(conversions.msg_to_markers(msg))
        except ValueError as error:  # MessageError, ReadingsError: a marker off the contract
            self.get_logger().error(f'arena not drawn: {error}')

    def _on_poses(self, msg: object) -> None:
        try:
            step = conversions.stamp_to_step(msg.header.stamp, topics.TRACKING_POSES.name)
            position, yaw = world_payloads.payload_to_poses(conversions.msg_to_payload(msg))
        except ValueError as error:  # MessageError: a stamp or frame off the contract
            self.get_logger().error(f'poses not drawn: {error}')
            return
        self.server.show_step(position[0], yaw[0], step)

    def _on_score(self, msg: object) -> None:
        self.server.show_score(conversions.msg_to_score(msg))


def main(args: list[str] | None = None) -> int:
    """Serve the live view until Ctrl-C; a bad port or one taken is one line and exit status 2."""
    rclpy.init(args=args)
    try:
        node = LiveViewNode()
    except LiveViewError as error:
        print(f'live_view: {error}', file=sys.stderr)
        shut_down()
        return 2
    node.get_logger().info(f'serving on ws://{HOST}:{node.server.port} (in Foxglove: Open '
                           'connection, Foxglove WebSocket)')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        with stopped_by_signals():
            executor.spin()
    finally:
        node.server.stop()
        node.destroy_node()
        shut_down()
    return 0


if __name__ == '__main__':
    sys.exit(main())
