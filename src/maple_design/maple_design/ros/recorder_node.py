"""`ros2 run maple_design recorder`: record every topic of the contract to MCAP, as rosbag2 does.

Subscribes to every topic in raw (serialized) form and writes the bytes as they arrived, with
the recording laid out as rosbag2's MCAP storage lays it out (see `recording.mcap_file`).
/tf, which no node of a graph publishes (no PyPI wheel ships tf2_msgs), is derived from each
/tracking/poses message as the batch path records it, at the same log time. Log
and publish times come from the node's clock, so with `use_sim_time` a lockstep episode is
recorded on simulated time, as the batch path records it.
"""

from __future__ import annotations

from pathlib import Path
import signal
import sys
import threading
import time
from typing import Callable

from rcl_interfaces.msg import ParameterDescriptor
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from maple_controller.contract.topics import TF
from maple_controller.ros import topics
from maple_controller.ros.endpoints import quiet_subscription_events
from maple_controller.ros.matching import once
from maple_design.recording.episode_recording import contract_channels, transforms_from_poses
from maple_design.recording.mcap_file import RecordingWriter

DRAIN_QUIET_S = 0.3
DRAIN_LIMIT_S = 5.0
"""After Ctrl-C or SIGTERM the recorder keeps writing what has already reached it, until no
message has come for `DRAIN_QUIET_S` (but for no longer than `DRAIN_LIMIT_S`): a launcher that
stops it as soon as an episode's final score is out loses none of the messages still queued."""
HISTORY_DEPTH = 100
"""Messages kept per topic for a recorder that falls behind (a lockstep simulator awaiting the
recorder keeps it within a step or two)."""


class RecorderNode(Node):
    """Records the contract topics of a swarm to one MCAP file.

    Parameters:
        output (string): the .mcap file to write (required; written as .partial until done).
        robots (int): the swarm size (default 20).
        mission, seed, software, profile (string): the episode, written as the recording's
            'maple_design' metadata as batch recordings write it (optional; none if no mission).

    Subscriptions:
        Every topic of the contract for `robots` robots, raw, each with a history of
        `HISTORY_DEPTH` so that a recorder lagging behind the publishers loses nothing.

    Recorded without a subscription:
        /tf (tf2_msgs/TFMessage), derived from every /tracking/poses message.

    Publishers:
        /recorder/progress (rosgraph_msgs/Clock), offered once every topic has a publisher:
        the stamp of every step whose /tracking/poses is recorded, which a lockstep simulator
        awaiting recorders waits for.
    """

    def __init__(self) -> None:
        """Open the file and subscribe to every topic."""
        super().__init__('recorder')
        output = self.declare_parameter('output', '').value
        robots = self.declare_parameter('robots', 20).value
        if not output:
            raise ValueError('parameter output (the .mcap file to write) is required')
        if not 1 <= robots <= 100:
            raise ValueError(f'parameter robots must be in [1, 100], got {robots}')
        self.writer = RecordingWriter(Path(output), contract_channels(robots),
                                      self._episode_metadata())
        self.count = 0
        self._progress: Publisher | None = None
        self._contract_subscriptions = [
            self.create_subscription(topic.msg_type, name, self._keeper(name),
                                     topic.qos_with_depth_at_least(HISTORY_DEPTH),
                                     raw=True,
                                     event_callbacks=quiet_subscription_events())
            for name, topic in topics.all_topics(robots)]
        once(self, lambda: all(sub.get_publisher_count() for sub in self._contract_subscriptions),
             self._offer_progress)

    def _offer_progress(self) -> None:
        """Offer /recorder/progress, once every topic has a publisher.

        A lockstep simulator awaiting recorders starts only then, so no message is lost.
        """
        self._progress = self.create_publisher(
            topics.RECORDER_PROGRESS.msg_type, topics.RECORDER_PROGRESS.name,
            topics.RECORDER_PROGRESS.qos)

    def _episode_metadata(self) -> dict[str, str]:
        untyped = ParameterDescriptor(dynamic_typing=True)
        values = {name: str(self.declare_parameter(name, '', untyped).value)
                  for name in ('mission', 'seed', 'software', 'profile')}
        return values if values['mission'] else {}

    def _keeper(self, name: str) -> Callable[[bytes], None]:
        def keep(data: bytes) -> None:
            time_ns = self.get_clock().now().nanoseconds
            self.writer.write(name, data, time_ns, time_ns)
            self.count += 1
            if name != topics.TRACKING_POSES.name:
                return
            self.writer.write(TF.name, transforms_from_poses(data), time_ns, time_ns)
            if self._progress is not None:
                poses = deserialize_message(data, topics.TRACKING_POSES.msg_type)
                self._progress.publish(Clock(clock=poses.header.stamp))
        return keep


def stop_requests() -> threading.Event:
    """Return an event that Ctrl-C or SIGTERM sets from now on.

    rclpy's own signal handling would shut the context down at once and drop every message
    still queued, so the signals only raise this flag, which the spin loop looks at.
    """
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())
    return stop


def record_until_stopped(node: RecorderNode, stop: threading.Event) -> None:
    """Spin `node` until `stop` is set, then drain what has already arrived."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    while not stop.is_set():
        executor.spin_once(timeout_sec=0.1)
    deadline = time.monotonic() + DRAIN_LIMIT_S
    while time.monotonic() < deadline:
        before = node.count
        executor.spin_once(timeout_sec=DRAIN_QUIET_S)
        if node.count == before:
            return


def main(args: list[str] | None = None) -> int:
    """Record until shut down (Ctrl-C or SIGTERM), then finish the file."""
    stop = stop_requests()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = RecorderNode()
    except ValueError as error:
        print(f'recorder: {error}', file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        record_until_stopped(node, stop)
    finally:
        node.writer.close()
        print(f'recorder: {node.count} messages in {node.writer.path}', file=sys.stderr)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
