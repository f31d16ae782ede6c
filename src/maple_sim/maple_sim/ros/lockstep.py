"""The simulator's side channel of a lockstep episode: recorders report how far they recorded.

Not part of the RM1.1 contract (recordings do not hold it). A recorder publishes the stamp of
every step whose /tracking/poses it has recorded; a lockstep simulator awaiting recorders
advances past step t only once each of them has reported t, so a recorder slower than the
robots slows the episode down instead of losing messages.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from maple_controller.ros.topics import Topic

PROGRESS_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Reliable and kept for late readers: DDS matches a connection's two ends separately, so the
simulator may see a recorder's writer before that writer sees the simulator; a volatile
report sent in between (step 0's, on a loaded machine) would be lost and stall the episode."""

RECORDER_PROGRESS = Topic('/recorder/progress', Clock, PROGRESS_QOS)
