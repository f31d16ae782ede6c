"""`ros2 run maple_sim simulator`: the arena as a ROS 2 node, in lockstep on simulated time.

Step t: publish /clock (t x 0.1 s), every robot's RM1.1 readings and the tracked poses, all
stamped t; wait for every robot's cmd_vel stamped t; drive the physics one control step; go on
with t + 1. The poses of the last step T close the episode. The episode is the batch path's
(`BatchSimulation` with B = 1), so both give the same readings, poses and score.

With `realtime`, the simulator steps on a 10 Hz wall timer instead, as the world goes on around
real robots: a robot whose command of a step has not arrived in time keeps its last command
(a robot never heard from stands still), which the log says once per robot.
"""

from __future__ import annotations

from collections import Counter
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from maple_controller.reference_model import CONTROL_PERIOD_S
from maple_controller.ros import conversions, topics
from maple_controller.ros.endpoints import quiet_publisher_events, quiet_subscription_events
from maple_controller.ros.matching import SETTLE_S
from maple_controller.ros.shutdown import shut_down, stopped_by_signals
from maple_sim.arena.markers import arena_markers
from maple_sim.arena.mission import load_mission, MissionError
from maple_sim.ros.conversions import poses_to_msg
from maple_sim.simulation import BatchSimulation

RESEND_S = 1.0
"""A step's readings are sent again to robots whose command is this late (a reader matched
after a message was sent never gets it: see SETTLE_S); a normal step takes milliseconds."""


class SimulatorNode(Node):
    """Simulates one episode of a mission and serves it on the RM1.1 topics.

    Parameters:
        mission (string): a shipped mission name or a mission file (default 'aggregation').
        seed (int): the episode seed (default 1).
        substeps (int): physics sub-steps per control step (default 10).
        wait_for_tracker (bool): do not start before /tracking/poses has a subscriber and the
            tracker's first score is heard (which it sends once its reader has matched this
            node's poses: the handshake that no time-out can replace).
        recorders (int): do not start before this many more subscribers (recorders) listen
            to every topic, and in lockstep advance past a step only once every recorder has
            reported it on /recorder/progress (default 0).
        step_timeout_s (float): longest wait for the robots' commands of one step (default 10).
        startup_timeout_s (float): longest wait for every robot to connect (default 60).
        exit_when_done (bool): exit after the last step instead of serving on (default false).
        realtime (bool): step on a 10 Hz wall timer, not waiting for commands (default false).

    Publishers:
        /clock (rosgraph_msgs/Clock); <ns>/proximity, <ns>/light, <ns>/ground,
        <ns>/range_and_bearing (sensor_msgs/PointCloud2) for every robot; /tracking/poses
        (geometry_msgs/PoseArray); /arena/markers (visualization_msgs/MarkerArray, latched).

    Subscriptions:
        <ns>/cmd_vel (geometry_msgs/TwistStamped) of every robot; /recorder/progress
        (rosgraph_msgs/Clock) when awaiting recorders; /tracking/score (std_msgs/Float64)
        when awaiting the tracker.
    """

    def __init__(self) -> None:
        """Load the mission, place the swarm and create every endpoint."""
        super().__init__('simulator')
        declare = self.declare_parameter
        self.mission = load_mission(declare('mission', 'aggregation').value)
        self.seed = int(declare('seed', 1).value)
        self._wait_for_tracker = bool(declare('wait_for_tracker', False).value)
        self._recorders = int(declare('recorders', 0).value)
        self._step_timeout_s = float(declare('step_timeout_s', 10.0).value)
        self._startup_timeout_s = float(declare('startup_timeout_s', 60.0).value)
        self.exit_when_done = bool(declare('exit_when_done', False).value)
        self.realtime = bool(declare('realtime', False).value)
        self.simulation = BatchSimulation(substeps=int(declare('substeps', 10).value))
        self._readings = self.simulation.reset(self.mission, [self.seed])
        self.failure: str | None = None
        self.finished = False
        self._commands: dict[int, object] = {}
        self._latest: dict[int, tuple[int, object]] = {}
        self._late_said: set[int] = set()
        self._recorded: Counter[int] = Counter()
        self._tracker_heard = False
        self._create_endpoints()

    def _create_endpoints(self) -> None:
        def publisher(topic: topics.Topic, name: str) -> object:
            return self.create_publisher(topic.msg_type, name, topic.qos,
                                         event_callbacks=quiet_publisher_events())

        robots = range(self.mission.num_robots)
        self._sensors = [{t.name: publisher(t, t.in_namespace(topics.robot_namespace(r)))
                          for t in topics.ROBOT_SENSOR_TOPICS} for r in robots]
        self._clock_publisher = publisher(topics.CLOCK, topics.CLOCK.name)
        self._poses = publisher(topics.TRACKING_POSES, topics.TRACKING_POSES.name)
        self._markers = publisher(topics.ARENA_MARKERS, topics.ARENA_MARKERS.name)
        self._command_subscriptions = [
            self.create_subscription(
                topics.CMD_VEL.msg_type, topics.CMD_VEL.in_namespace(topics.robot_namespace(r)),
                self._command_callback(r), topics.CMD_VEL.qos,
                event_callbacks=quiet_subscription_events()) for r in robots]
        self._progress = self.create_subscription(
            topics.RECORDER_PROGRESS.msg_type, topics.RECORDER_PROGRESS.name, self._on_progress,
            topics.RECORDER_PROGRESS.qos, event_callbacks=quiet_subscription_events())
        if self._wait_for_tracker:
            self._tracker_score = self.create_subscription(
                topics.TRACKING_SCORE.msg_type, topics.TRACKING_SCORE.name,
                self._on_tracker_score, topics.TRACKING_SCORE.qos,
                event_callbacks=quiet_subscription_events())
        self._markers.publish(conversions.markers_to_msg(arena_markers(self.mission)))

    def _on_tracker_score(self, msg: object) -> None:
        self._tracker_heard = True

    def _command_callback(self, robot: int):  # noqa: ANN202 - returns a subscription callback
        def store(msg: object) -> None:
            self._on_command(robot, msg)
        return store

    def missing_robots(self) -> list[int]:
        """Return the robots that are not connected yet (no controller on their topics)."""
        listeners = 1 + self._recorders
        return [robot for robot, subscription in enumerate(self._command_subscriptions)
                if subscription.get_publisher_count() == 0
                or any(p.get_subscription_count() < listeners
                       for p in self._sensors[robot].values())]

    def listeners_ready(self) -> bool:
        """Return True once the tracker and the recorders (if awaited) listen."""
        poses = int(self._wait_for_tracker) + self._recorders
        return ((self._tracker_heard or not self._wait_for_tracker)
                and self._poses.get_subscription_count() >= poses
                and self._clock_publisher.get_subscription_count() >= self._recorders
                and self._markers.get_subscription_count() >= self._recorders)

    def ready(self) -> bool:
        """Return True once every robot, the tracker and recorders (if awaited) listen."""
        reporting = self._progress.get_publisher_count() >= self._recorders
        return self.listeners_ready() and reporting and not self.missing_robots()

    def _on_progress(self, msg: object) -> None:
        self._recorded[conversions.clock_to_step(msg)] += 1
        self._advance_when_complete()

    def _advance_when_complete(self) -> None:
        step = self.simulation.step_index
        if (len(self._commands) == self.mission.num_robots and not self.finished
                and self._recorded[step] >= self._recorders):
            self._recorded.pop(step, None)
            self._advance()

    def publish_step(self) -> None:
        """Publish /clock, the readings and the poses of the current step."""
        step = self.simulation.step_index
        self._clock_publisher.publish(conversions.step_to_clock(step))
        for robot, publishers in enumerate(self._sensors):
            sensed = conversions.readings_to_msgs(self._readings, 0, robot, step)
            for topic in topics.ROBOT_SENSOR_TOPICS:
                publishers[topic.name].publish(getattr(sensed, topic.name))
        self._poses.publish(poses_to_msg(self.simulation.poses(), 0, step))
        self.finished = step >= self.mission.duration_steps

    def _on_command(self, robot: int, msg: object) -> None:
        step = self.simulation.step_index
        try:
            stamped = conversions.stamp_to_step(msg.header.stamp, f'robot {robot} cmd_vel')
        except conversions.MessageError as error:
            self.failure = str(error)
            return
        if self.realtime:
            if stamped <= step and stamped >= self._latest.get(robot, (-1, None))[0]:
                self._latest[robot] = (stamped, msg)
            return
        if stamped != step or self.finished:
            self.get_logger().warning(f'robot {robot}: ignored a command stamped {stamped} '
                                      f'while at step {step}')
            return
        self._commands[robot] = msg
        self._advance_when_complete()

    def _advance(self) -> None:
        msgs = [self._commands[robot] for robot in range(self.mission.num_robots)]
        self._commands.clear()
        try:
            command = conversions.msgs_to_wheel_command(msgs)
        except ValueError as error:
            self.failure = f'step {self.simulation.step_index}: {error}'
            return
        self._readings = self.simulation.step(command)
        self.publish_step()

    def step_in_realtime(self) -> None:
        """Drive one step with every robot's latest command (timer callback of `realtime`)."""
        if self.finished or self.failure is not None:
            return
        step = self.simulation.step_index
        late = [r for r in range(self.mission.num_robots)
                if self._latest.get(r, (-1, None))[0] != step and r not in self._late_said]
        if late:
            self._late_said.update(late)
            self.get_logger().warning(
                f'step {step}: no command in time from robots {late}; each keeps its last '
                'command (a robot never heard from stands still); said once per robot')
        idle = topics.CMD_VEL.msg_type()
        self._commands = {r: self._latest.get(r, (-1, idle))[1]
                          for r in range(self.mission.num_robots)}
        self._advance()

    def awaited(self) -> str:
        """Say what the current step waits for: robots' commands, recorders' progress."""
        missing = self._recorders - self._recorded[self.simulation.step_index]
        robots = self.awaited_robots()
        return ' and '.join(([f'no command from robots {robots}'] if robots else [])
                            + ([f'no progress from {missing} recorder(s)'] if missing > 0
                               else [])) or 'nothing awaited'

    def awaited_robots(self) -> list[int]:
        """Return the robots whose command of the current step has not arrived."""
        return [r for r in range(self.mission.num_robots) if r not in self._commands]

    def run(self, executor: SingleThreadedExecutor) -> int:
        """Serve the episode to its end; return 0, or 1 after a timeout or a bad command."""
        ready = self.listeners_ready if self.realtime else self.ready
        deadline = time.monotonic() + self._startup_timeout_s
        while not ready():
            if time.monotonic() > deadline:
                self.get_logger().error(f'robots {self.missing_robots()} never connected'
                                        if self.listeners_ready() else
                                        'the tracker or the recorders never connected')
                return 1
            executor.spin_once(timeout_sec=0.05)
        settle = time.monotonic() + SETTLE_S
        while time.monotonic() < settle:  # subscribers see us once we see them (see SETTLE_S)
            executor.spin_once(timeout_sec=0.05)
        self.publish_step()
        if self.realtime:
            return self._run_realtime(executor)
        return self._run_lockstep(executor)

    def _run_realtime(self, executor: SingleThreadedExecutor) -> int:
        timer = self.create_timer(CONTROL_PERIOD_S, self.step_in_realtime)
        while not self.finished and self.failure is None:
            executor.spin_once(timeout_sec=0.05)
        self.destroy_timer(timer)
        return self._outcome(self.simulation.step_index)

    def resend_readings(self, robots: list[int]) -> None:
        """Publish the current step's readings of `robots` again (their commands are late)."""
        step = self.simulation.step_index
        for robot in robots:
            sensed = conversions.readings_to_msgs(self._readings, 0, robot, step)
            for topic in topics.ROBOT_SENSOR_TOPICS:
                self._sensors[robot][topic.name].publish(getattr(sensed, topic.name))
        self.get_logger().warning(f'step {step}: no command from robots {robots} after '
                                  f'{RESEND_S} s; sent their readings again')

    def _run_lockstep(self, executor: SingleThreadedExecutor) -> int:
        step = 0
        started = resent = time.monotonic()
        while not self.finished and self.failure is None:
            executor.spin_once(timeout_sec=0.05)
            now = time.monotonic()
            if self.simulation.step_index != step:
                step, started, resent = self.simulation.step_index, now, now
            elif now > started + self._step_timeout_s:
                self.failure = f'step {step}: {self.awaited()} within {self._step_timeout_s} s'
            elif now > resent + RESEND_S and self.awaited_robots():
                self.resend_readings(self.awaited_robots())
                resent = now
        return self._outcome(step)

    def _outcome(self, step: int) -> int:
        if self.failure is not None:
            self.get_logger().error(self.failure)
            return 1
        self.get_logger().info(f'episode finished after {step} steps')
        return 0


def main(args: list[str] | None = None) -> int:
    """Simulate one episode, then serve the latched markers until shut down (or exit)."""
    rclpy.init(args=args)
    try:
        node = SimulatorNode()
    except (MissionError, ValueError) as error:
        print(f'simulator: {error}', file=sys.stderr)
        shut_down()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    code = 0
    try:
        with stopped_by_signals():
            code = node.run(executor)
            if code == 0 and not node.exit_when_done:
                executor.spin()  # keep the latched markers available until shut down
    finally:
        node.destroy_node()
        shut_down()
    return code


if __name__ == '__main__':
    sys.exit(main())
