"""`ros2 run maple_tracking tracker`: the overhead camera's referee, as a ROS 2 node."""

from __future__ import annotations

import sys

import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from maple_controller.ros import conversions, topics
from maple_controller.ros.matching import once, once_heard
from maple_controller.ros.shutdown import shut_down, stopped_by_signals
from maple_sim.arena.mission import load_mission, MissionError
from maple_sim.ros.conversions import msg_to_poses
from maple_tracking.objectives import objective_for, ObjectiveError
from maple_tracking.score_keeper import ScoreKeeper, TrackingError


class TrackingNode(Node):
    """Scores a mission from the tracked poses, as the paper's tracking system does.

    Parameters:
        mission (string): a shipped mission name or a mission file (default 'aggregation').
        exit_when_done (bool): exit once every reader has the final score (default false).
        listeners (int): subscribe to the poses only once /tracking/score has this many
            subscribers (default 0; a graph episode passes its launcher and recorders).

    Subscriptions:
        /tracking/poses (geometry_msgs/PoseArray): every robot's pose, one message per step,
            with a history as long as the episode: a lockstep simulator does not wait for the
            tracker, so a tracker starved of CPU may fall many steps behind and must lose none.

    Publishers:
        /tracking/score (std_msgs/Float64, transient local, `contract.topics.SCORE_QOS` keeping the
            whole episode): first the score before any step (0 poses scored), as soon as this
            node's poses reader has matched a publisher of poses; then the score after every
            step 1..T. The last one is the final score and stays latched.

    The first score is the handshake of a lockstep episode: it tells the simulator that this
    reader has matched its writer, which the writer's own count cannot tell (DDS matches the
    two ends separately, and a reader matched late never gets what was sent before). So the
    simulator sends step 0 only after hearing it, and no episode loses its first poses here.
    """

    def __init__(self) -> None:
        """Load the mission named by the `mission` parameter and start listening."""
        super().__init__('tracker')
        mission = load_mission(self.declare_parameter('mission', 'aggregation').value)
        self.exit_when_done = bool(self.declare_parameter('exit_when_done', False).value)
        listeners = int(self.declare_parameter('listeners', 0).value)
        if listeners < 0:
            raise ValueError(f'parameter listeners must be >= 0, got {listeners}')
        self.keeper = ScoreKeeper(objective_for(mission), mission.num_robots,
                                  mission.duration_steps)
        self._poses_qos = topics.TRACKING_POSES.qos_for_whole_episode(mission.duration_steps)
        self._first_score_out = False
        self.score_publisher = self.create_publisher(
            topics.TRACKING_SCORE.msg_type, topics.TRACKING_SCORE.name,
            topics.TRACKING_SCORE.qos_for_whole_episode(mission.duration_steps))
        once_heard(self, self.score_publisher, listeners, self._listen)

    def _listen(self) -> None:
        """Subscribe to the poses; publish the first score once a publisher of them matches."""
        poses = self.create_subscription(
            topics.TRACKING_POSES.msg_type, topics.TRACKING_POSES.name, self._on_poses,
            self._poses_qos)
        once(self, lambda: poses.get_publisher_count() > 0, self._publish_first_score)

    def _publish_first_score(self) -> None:
        """Publish the score before any step, once (poses arriving first also trigger it)."""
        if not self._first_score_out:
            self._first_score_out = True
            self.score_publisher.publish(conversions.score_to_msg(self.keeper.score))

    def _on_poses(self, msg: object) -> None:
        try:
            step = conversions.stamp_to_step(msg.header.stamp, topics.TRACKING_POSES.name)
            missing = len(self.keeper.missing_steps)
            score = self.keeper.observe(step, msg_to_poses(msg).position_m[0])
        except (ValueError, TrackingError) as error:
            self.get_logger().error(f'poses not scored: {error}')
            return
        self._publish_first_score()
        if step == 0:
            return  # the starting positions: nothing scored, the first score says so
        if len(self.keeper.missing_steps) > missing:
            self.get_logger().warning(f'poses of steps {self.keeper.missing_steps[missing:]} '
                                      'never arrived; they are not scored')
        if self.keeper.finished:  # said before the score goes out, which may end the run
            self.get_logger().info(f'final score {score} ({len(self.keeper.missing_steps)} '
                                   'steps missing)')
        self.score_publisher.publish(conversions.score_to_msg(score))


def serve(node: TrackingNode, ack_timeout_s: float = 5.0) -> None:
    """Spin until shut down, or (exit_when_done) until every reader has the final score.

    Exiting before the readers acknowledge the last scores could lose them; a reader that
    never acknowledges holds the tracker no longer than `ack_timeout_s`.
    """
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    while not (node.exit_when_done and node.keeper.finished):
        executor.spin_once(timeout_sec=0.1)
    node.score_publisher.wait_for_all_acked(Duration(seconds=ack_timeout_s))


def main(args: list[str] | None = None) -> int:
    """Run the tracker until shut down; a bad mission is one line and exit status 2."""
    rclpy.init(args=args)
    try:
        node = TrackingNode()
    except (MissionError, ObjectiveError, ValueError) as error:
        print(f'tracker: {error}', file=sys.stderr)
        shut_down()
        return 2
    try:
        with stopped_by_signals():
            serve(node)
    finally:
        node.destroy_node()
        shut_down()
    return 0


if __name__ == '__main__':
    sys.exit(main())
