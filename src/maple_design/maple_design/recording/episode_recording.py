"""Records an episode's contract topics to MCAP from core values, and reads them back.

The batch path has no DDS, but its recordings must be the graph's: every value goes through
the same payloads the nodes publish (`maple_controller.contract.payloads`) and is encoded to
CDR by the contract's schemas (`cdr`), so a recording holds the fields a node would have sent,
without rclpy. Messages are logged at their simulated time (step x 0.1 s).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Mapping, Sequence

import numpy as np

from maple_controller.contract import payloads, topics, world_payloads
from maple_controller.contract.markers import ArenaMarker
from maple_controller.contract.payloads import Payload
from maple_controller.contract.schemas import message_definition, qos_to_yaml, TYPE_HASHES
from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.render import EpisodeTrace
from maple_design.episodes.spec import EpisodeSpec
from maple_design.recording import cdr
from maple_design.recording.mcap_file import ChannelSpec, RecordingWriter
from maple_design.recording.mcap_reading import read_recording, Recording
from maple_design.recording.render import recorded_trace
from maple_sim.arena.markers import arena_markers
from maple_sim.poses import RobotPoses


def contract_channels(num_robots: int) -> list[ChannelSpec]:
    """Return the channel of every recorded topic for a swarm of `num_robots` (/tf last)."""
    return [
        ChannelSpec(topic=name, type_name=topic.type_name,
                    definition=message_definition(topic.type_name),
                    qos_yaml=qos_to_yaml(topic.qos), type_hash=TYPE_HASHES[topic.type_name])
        for name, topic in topics.recorded_topics(num_robots)
    ]


class EpisodeRecorder:
    """Writes one episode of one batch to an MCAP file, step by step.

    Per step, in this order: /clock, every robot's four sensor messages, every robot's
    cmd_vel, /tracking/poses, /tf (from the same poses), /tracking/score; /arena/markers once,
    at the start.
    """

    def __init__(self, path: Path, num_robots: int, markers: Sequence[ArenaMarker],
                 metadata: Mapping[str, str] | None = None) -> None:
        """Create the file and record the arena markers at time 0."""
        self._num_robots = num_robots
        channels = contract_channels(num_robots)
        self._writer = RecordingWriter(path, channels, metadata)
        encoders = {channel.type_name: cdr.encoder(channel.type_name) for channel in channels}
        self._encoders = {channel.topic: encoders[channel.type_name] for channel in channels}
        self._write(topics.ARENA_MARKERS.name, world_payloads.markers_to_payload(markers), 0)

    @property
    def path(self) -> Path:
        """The final name of the file."""
        return self._writer.path

    def _write(self, topic: str, payload: Payload, step: int) -> None:
        time_ns = payloads.step_to_time_ns(step)
        self._writer.write(topic, self._encoders[topic](payload), time_ns, time_ns)

    def record_sensing(self, step: int, readings: SensorReadings, episode: int) -> None:
        """Record /clock and what every robot of `episode` senses at `step`."""
        self._write(topics.CLOCK.name, payloads.step_to_clock(step), step)
        for robot in range(self._num_robots):
            namespace = topics.robot_namespace(robot)
            sensed = payloads.readings_to_payloads(readings, episode, robot, step)
            for topic in topics.ROBOT_SENSOR_TOPICS:
                self._write(topic.in_namespace(namespace), getattr(sensed, topic.name), step)

    def record_commands(self, step: int, command: WheelCommand, episode: int) -> None:
        """Record every robot's wheel command answering the readings of `step`."""
        commands = payloads.wheel_command_to_payloads(command, episode, step)
        for robot, payload in enumerate(commands):
            self._write(topics.CMD_VEL.in_namespace(topics.robot_namespace(robot)), payload, step)

    def record_tracking(self, step: int, poses: RobotPoses, episode: int, score: float) -> None:
        """Record the overhead camera's poses, their transforms and the score so far at `step`."""
        tracked = world_payloads.poses_to_payload(
            poses.position_m[episode], poses.yaw_rad[episode], step)
        self._write(topics.TRACKING_POSES.name, tracked, step)
        self._write(topics.TF.name, world_payloads.poses_payload_to_transforms_payload(tracked),
                    step)
        self._write(topics.TRACKING_SCORE.name, world_payloads.score_to_payload(score), step)

    def close(self) -> None:
        """Finish the file (summary, index) and give it its final name."""
        self._writer.close()

    def abandon(self) -> None:
        """Stop without finishing; the file keeps its `.partial` name."""
        self._writer.abandon()


def transforms_from_poses(poses_cdr: bytes) -> bytes:
    """Return the /tf message (CDR) of a /tracking/poses message (CDR), as batches record it.

    For recorders of a live graph, where no node publishes /tf (see `topics.TF`).
    """
    poses = cdr.decoder(topics.TRACKING_POSES.type_name)(poses_cdr)
    return cdr.encoder(topics.TF.type_name)(
        world_payloads.poses_payload_to_transforms_payload(poses))


def recording_name(spec: EpisodeSpec) -> str:
    """Return the file name of an episode's recording: '<mission>-seed<seed>.mcap'."""
    return f'{cached_mission(spec.mission).name}-seed{spec.seed}.mcap'


class BatchRecorder:
    """A batch runner observer that records every episode of the batch to its own file."""

    def __init__(self, folder: Path, specs: Sequence[EpisodeSpec]) -> None:
        """Open one recording per episode in `folder`."""
        self._recorders = []
        for spec in specs:
            mission = cached_mission(spec.mission)
            metadata = {'mission': mission.name, 'mission_source': mission.source,
                        'seed': str(spec.seed), 'software': spec.software,
                        'profile': spec.profile}
            self._recorders.append(EpisodeRecorder(
                Path(folder) / recording_name(spec), mission.num_robots,
                arena_markers(mission), metadata))

    def on_sensing(self, step: int, readings: SensorReadings) -> None:
        """Record every episode's readings of `step`."""
        for episode, recorder in enumerate(self._recorders):
            recorder.record_sensing(step, readings, episode)

    def on_commands(self, step: int, command: WheelCommand) -> None:
        """Record every episode's wheel commands of `step`."""
        for episode, recorder in enumerate(self._recorders):
            recorder.record_commands(step, command, episode)

    def on_tracking(self, step: int, poses: RobotPoses, scores: list[float]) -> None:
        """Record every episode's poses and score at `step`."""
        for episode, recorder in enumerate(self._recorders):
            recorder.record_tracking(step, poses, episode, scores[episode])

    def close(self, completed: bool) -> None:
        """Finish every file, or leave them as .partial when the batch failed."""
        for recorder in self._recorders:
            if completed:
                recorder.close()
            else:
                recorder.abandon()


@dataclass(frozen=True)
class RecordedMessage:
    """One message of a recording, decoded into its payload (every field)."""

    topic: str
    log_time_ns: int
    payload: Payload


def read_messages(path: Path | Recording,
                  only: frozenset[str] | None = None) -> Iterator[RecordedMessage]:
    """Yield every readable message of a recording (of the `only` topics) in log-time order."""
    recording = path if isinstance(path, Recording) else read_recording(path)
    types = {channel.topic: channel.type_name for channel in recording.channels
             if only is None or channel.topic in only}
    decoders = {type_name: cdr.decoder(type_name) for type_name in set(types.values())}
    for message in recording.messages:
        if only is not None and message.topic not in only:
            continue
        yield RecordedMessage(message.topic, message.log_time_ns,
                              decoders[types[message.topic]](message.data))


@dataclass(frozen=True, eq=False)
class RecordedTracking:
    """The overhead camera's part of a recording: poses and score at every recorded step.

    Attributes:
        steps: (T,) int64 control steps.
        position_m: (T, N, 2) float64.
        yaw_rad: (T, N) float64.
        scores: (T,) float64.
    """

    steps: np.ndarray
    position_m: np.ndarray
    yaw_rad: np.ndarray
    scores: np.ndarray


def read_tracking(path: Path | Recording) -> RecordedTracking:
    """Return the poses and scores a recording holds, in step order."""
    steps, positions, yaws, scores = [], [], [], []
    wanted = frozenset((topics.TRACKING_POSES.name, topics.TRACKING_SCORE.name))
    for record in read_messages(path, wanted):
        if record.topic == topics.TRACKING_POSES.name:
            position_m, yaw_rad = world_payloads.payload_to_poses(record.payload)
            steps.append(payloads.stamp_to_step(**record.payload['header']['stamp']))
            positions.append(position_m[0])
            yaws.append(yaw_rad[0])
        elif record.topic == topics.TRACKING_SCORE.name:
            scores.append(world_payloads.payload_to_score(record.payload))
    return RecordedTracking(steps=np.array(steps, dtype=np.int64), position_m=np.array(positions),
                            yaw_rad=np.array(yaws), scores=np.array(scores))


def recorded_mission(recording: Recording) -> str | None:
    """Return the mission a recording names in its metadata (its file, else its name)."""
    episode = recording.metadata.get('maple_design', {})
    source = episode.get('mission_source', '')
    if source and Path(source).is_file():
        return source
    return episode.get('mission') or None


def episode_trace(recording: Recording) -> EpisodeTrace:
    """Return the recorded poses and scores, cut to the steps holding both, for drawing.

    Raises:
        RenderError: when no step holds both.
    """
    tracking = read_tracking(recording)
    if not len(tracking.steps):
        return recorded_trace(np.zeros((0, 0, 2)), np.zeros((0, 0)), tracking.scores)
    return recorded_trace(tracking.position_m, tracking.yaw_rad, tracking.scores)
