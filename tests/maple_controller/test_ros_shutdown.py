"""A node's last shutdown survives rclpy's signal handler shutting the context down first."""

from __future__ import annotations

import pytest
import rclpy
from rclpy.context import Context

from maple_controller.ros import shutdown
from maple_controller.ros.shutdown import shut_down


def test_a_shutdown_the_signal_handler_won_is_quiet(monkeypatch):
    context = Context()
    context.init()

    def raced(context=None):  # the handler's shutdown lands between check and shutdown
        context.shutdown()
        raise RuntimeError('failed to shutdown: rcl_shutdown already called')

    monkeypatch.setattr(shutdown.rclpy, 'try_shutdown', raced)
    shut_down(context)
    assert not rclpy.ok(context=context)


def test_a_failed_shutdown_of_a_live_context_is_raised(monkeypatch):
    context = Context()
    context.init()

    def failing(context=None):
        raise RuntimeError('something else')

    monkeypatch.setattr(shutdown.rclpy, 'try_shutdown', failing)
    with pytest.raises(RuntimeError, match='something else'):
        shut_down(context)
    context.shutdown()


def test_shutting_down_twice_is_fine():
    context = Context()
    context.init()
    shut_down(context)
    shut_down(context)
    assert not rclpy.ok(context=context)
