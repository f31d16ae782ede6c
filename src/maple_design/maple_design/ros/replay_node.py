"""`ros2 run maple_design replay run.mcap [--rate 2] [--loop] [--info] [--render out.gif]`.

Every recorded topic whose message type is installed is published again with its recorded
type and QoS, on the recorded timing (scaled by --rate), so controller nodes, the tracker, RViz
or Foxglove see the run as it happened; a topic of a type that is not installed (/tf:
tf2_msgs has no PyPI wheel) is named in one line and left out. /clock is republished from
the recording, or derived from the log times when the recording has none, so nodes with
use_sim_time follow the replayed time. An unfinished,
truncated or corrupted recording is named in one line, and what is readable is played.
--info summarises the recording instead; --render draws it (.png, .gif, or .mp4 with ffmpeg).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message

from maple_controller.contract.topics import Qos
from maple_controller.ros import conversions, topics
from maple_controller.ros.matching import SETTLE_S
from maple_controller.ros.shutdown import shut_down, stopped_by_signals
from maple_controller.user_input import InputError
from maple_design.cli.arguments import ArgumentParser
from maple_design.recording.episode_recording import episode_trace, recorded_mission
from maple_design.recording.info import recording_info
from maple_design.recording.mcap_reading import (
    read_recording,
    RecordedChannel,
    Recording,
    RecordingError,
    replay_offsets_s,
)
from maple_design.recording.render import FORMATS, render_recording, RenderError
from maple_sim.arena.mission import load_mission, MissionError

MAX_RATE = 1000.0
"""Fastest replay speed factor."""
MAX_WAIT_S = 3600.0
"""Longest wait for subscribers that may be asked for."""
DELIVERY_TIMEOUT_S = 5.0
"""Longest wait, after the last message, for the readers to acknowledge everything."""


def message_class(type_name: str) -> type:
    """Return the generated class of 'pkg/msg/Type', or raise RecordingError naming it."""
    try:
        return topics.message_class(type_name)
    except (ImportError, AttributeError, ValueError, TypeError) as error:
        raise RecordingError(f'message type {type_name[:80]} is not installed') from error


def playable_channels(recording: Recording) -> tuple[list[RecordedChannel], list[str]]:
    """Return the channels whose type is installed, and a line naming each one left out."""
    playable, left_out = [], []
    for channel in recording.channels:
        try:
            message_class(channel.type_name)
        except RecordingError as error:
            left_out.append(f'{channel.topic} is not republished: {error}')
        else:
            playable.append(channel)
    return playable, left_out


def channel_qos(channel: RecordedChannel) -> QoSProfile:
    """Return the QoS the recorded publisher offered."""
    return topics.qos_profile(Qos(channel.depth, channel.reliable, channel.transient_local))


class ReplayNode(Node):
    """Publishes the messages of one recording on their recorded topics.

    Publishers:
        Every topic of the recording whose type is installed, with its recorded type and QoS;
        /clock as well.
    """

    def __init__(self, recording: Recording) -> None:
        """Create one publisher per playable topic of `recording` (read beforehand)."""
        super().__init__('replay')
        self.recording = recording
        playable, left_out = playable_channels(recording)
        for line in left_out:
            print(f'replay: {line}', file=sys.stderr)
        self._topic_publishers = {
            c.topic: self.create_publisher(message_class(c.type_name), c.topic, channel_qos(c))
            for c in playable}
        self._has_clock = topics.CLOCK.name in self._topic_publishers
        if not self._has_clock:
            self._topic_publishers[topics.CLOCK.name] = self.create_publisher(
                topics.CLOCK.msg_type, topics.CLOCK.name, topics.CLOCK.qos)

    def play_once(self, rate: float) -> int:
        """Publish every message once on its timing; return how many were published."""
        messages = [m for m in self.recording.messages if m.topic in self._topic_publishers]
        offsets = replay_offsets_s([m.log_time_ns for m in messages], rate)
        start, last_clock = time.monotonic(), None
        for message, offset in zip(messages, offsets, strict=True):
            delay = start + offset - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            if not self._has_clock and message.log_time_ns != last_clock:
                self._publish_clock(message.log_time_ns)
                last_clock = message.log_time_ns
            self._topic_publishers[message.topic].publish(message.data)
        return len(messages)

    def wait_for_delivery(self, timeout_s: float) -> None:
        """Wait until every matched reader has acknowledged what was published, or timeout_s.

        Exiting right after the last message could lose the messages still on their way;
        a reader that never acknowledges holds the replay no longer than `timeout_s`.
        """
        deadline = time.monotonic() + timeout_s
        for publisher in self._topic_publishers.values():
            left = max(0.0, deadline - time.monotonic())
            publisher.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))

    def _publish_clock(self, time_ns: int) -> None:
        clock = conversions.step_to_clock(0)
        clock.clock.sec, clock.clock.nanosec = divmod(time_ns, 10**9)
        self._topic_publishers[topics.CLOCK.name].publish(serialize_message(clock))

    def wait_for_subscribers(self, timeout_s: float) -> None:
        """Give late subscribers up to `timeout_s` to match before playing starts.

        Playing starts once every topic has a subscriber (a reader of all of them, such as a
        recorder, then misses nothing), or at the deadline with whatever has matched. After a
        match it waits `SETTLE_S` more, since a reader may match a writer after the writer
        matched it, and would miss what was sent in between.
        """
        deadline = time.monotonic() + timeout_s
        publishers = self._topic_publishers.values()
        while time.monotonic() < deadline and not all(
                p.get_subscription_count() for p in publishers):
            time.sleep(0.05)
        if any(p.get_subscription_count() for p in publishers):
            time.sleep(SETTLE_S)


def parse_arguments(argv: list[str]) -> argparse.Namespace:
    """Parse the command line (ROS arguments removed)."""
    parser = ArgumentParser(prog='ros2 run maple_design replay', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('recording', type=Path, help='an .mcap file')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    parser.add_argument('--loop', action='store_true', help='play again until stopped')
    parser.add_argument('--wait', type=float, default=2.0,
                        help='longest wait for a subscriber on every topic before playing '
                        '(default 2 s)')
    parser.add_argument('--info', action='store_true',
                        help='print topics, message counts, duration and metadata; no playing')
    parser.add_argument('--render', type=Path, metavar='OUT',
                        help=f'draw the episode to OUT ({", ".join(FORMATS)}); no playing')
    parser.add_argument('--mission', help='--render: the arena to draw (default: the mission '
                        'the recording names in its metadata)')
    args = parser.parse_args(argv)
    if not 0 < args.rate <= MAX_RATE:
        parser.error(f'--rate must be in (0, {MAX_RATE:g}], got {args.rate}')
    if not 0 <= args.wait <= MAX_WAIT_S:
        parser.error(f'--wait must be in [0, {MAX_WAIT_S:g}] s, got {args.wait}')
    if args.render is not None and args.render.suffix.lower() not in FORMATS:
        parser.error(f'--render writes {", ".join(FORMATS)}, not {args.render.name}')
    return args


def play(recording: Recording, args: argparse.Namespace, ros_args: list[str]) -> int:
    """Publish the recording (once, or until stopped with --loop); return the exit status."""
    rclpy.init(args=ros_args)
    try:
        with stopped_by_signals():
            node = ReplayNode(recording)
            node.wait_for_subscribers(args.wait)
            count = node.play_once(args.rate)
            while args.loop:
                count += node.play_once(args.rate)
            node.wait_for_delivery(DELIVERY_TIMEOUT_S)
            print(f'replayed {count} messages from {args.recording}')
        return 0
    except RecordingError as error:
        print(f'replay: {error}', file=sys.stderr)
        return 2
    finally:
        shut_down()


def main(argv: list[str] | None = None) -> int:
    """Replay, summarise or draw a recording; a bad file is one line and exit status 2."""
    raw = sys.argv[1:] if argv is None else argv
    args = parse_arguments(rclpy.utilities.remove_ros_args(['replay', *raw])[1:])
    try:
        recording = read_recording(args.recording)
        if args.render is not None:
            check_drawable(recording)
    except RecordingError as error:
        print(f'replay: {error}', file=sys.stderr)
        return 2
    if args.info:
        print(recording_info(recording))
        return 0
    if recording.problem is not None:
        print(f'replay: {recording.problem}; using what is readable', file=sys.stderr)
    if args.render is None:
        return play(recording, args, ['replay', *raw])
    return render(recording, args.render, args.mission)


DRAWN_TOPICS = (topics.TRACKING_POSES, topics.TRACKING_SCORE)
"""What `--render` draws: the overhead camera's poses and the score."""


def check_drawable(recording: Recording) -> None:
    """Raise unless `recording` holds the topics `--render` draws, of their types.

    Raises:
        RecordingError: naming the file and the topic missing (or of another type).
    """
    recorded = {channel.topic: channel.type_name for channel in recording.channels}
    for topic in DRAWN_TOPICS:
        type_name = recorded.get(topic.name)
        if type_name is None:
            raise RecordingError(f'{recording.path}: no {topic.name} topic, nothing to draw '
                                 f'(--render draws {" and ".join(t.name for t in DRAWN_TOPICS)}'
                                 '; --info lists what the recording holds)')
        if type_name != topic.spec.type_name:
            raise RecordingError(f'{recording.path}: {topic.name} is of type {type_name[:80]}, '
                                 f'not {topic.spec.type_name}')


def render(recording: Recording, out: Path, mission: str | None) -> int:
    """Draw the recorded episode to `out`; a problem is one line and exit status 2."""
    mission = mission or recorded_mission(recording)
    try:
        if mission is None:
            raise RecordingError(f'{recording.path}: names no mission in its metadata; '
                                 'give the arena with --mission')
        episode = recording.metadata.get('maple_design', {})
        title = f'{recording.path.name}: {episode.get("software", "")}'.strip(': ')
        render_recording(out, load_mission(mission), episode_trace(recording), title)
    except (RenderError, RecordingError, MissionError, InputError, OSError) as error:
        print(f'replay: {error}', file=sys.stderr)
        return 2
    print(f'drew {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
