"""Joining an episode only once one's own messages will be heard by every reader.

DDS discovery is not symmetric: a reader may see a writer before the writer sees the reader,
and a volatile writer sends nothing to a reader it has not matched. A recorder that sees every
publisher can still miss a controller's first commands. So a node whose output must reach a
known number of readers (the simulator, the launcher, recorders) subscribes to its input only
once its own publisher reports that many subscriptions. The simulator starts an episode only
when every topic it publishes has its subscribers, so it cannot start before those matches.
"""

from __future__ import annotations

from typing import Callable

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.publisher import Publisher

MATCH_CHECK_S = 0.05
SETTLE_S = 0.5
"""Wait after a writer has seen its readers before sending what they must not miss: DDS matches
the two ends of a connection separately, and a volatile reader that matches the writer only
after a message was sent never gets that message. Half a second on one host covers it when
no handshake can (results never depend on it)."""


def once(node: Node, ready: Callable[[], bool], then: Callable[[], None]) -> None:
    """Call `then` once `ready()` holds (now, if it does), asking on `node`'s steady clock."""
    if ready():
        then()
        return

    def check() -> None:
        if ready():
            node.destroy_timer(timer)
            then()

    timer = node.create_timer(MATCH_CHECK_S, check, clock=Clock(clock_type=ClockType.STEADY_TIME))


def once_heard(node: Node, publisher: Publisher, listeners: int,
               then: Callable[[], None]) -> None:
    """Call `then` once `publisher` has at least `listeners` subscriptions (now, if it has)."""
    once(node, lambda: publisher.get_subscription_count() >= listeners, then)
