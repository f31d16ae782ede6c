"""Telling an interrupted node from a failing one, for every node's `main`."""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
import time

import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException


def interrupted(context: Context | None = None, grace_s: float = 1.0) -> bool:
    """Return True once Ctrl-C or SIGTERM has shut `context` (default: the global one) down.

    A signal that lands while rclpy converts a message is raised as a RuntimeError ("Unable
    to convert call argument") instead of KeyboardInterrupt; the shut-down context tells the
    two apart, so a node stopped by a signal still exits cleanly and finishes its work. The
    shutdown may trail the exception by a moment, so it is awaited for up to `grace_s`.
    """
    deadline = time.monotonic() + grace_s
    while rclpy.ok(context=context):
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


@contextlib.contextmanager
def stopped_by_signals() -> Iterator[None]:
    """Let Ctrl-C or SIGTERM end the block quietly, however rclpy raises it (see `interrupted`).

    Any other error, including a RuntimeError without a shutdown behind it, goes on up.
    """
    try:
        yield
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if not interrupted():
            raise


def shut_down(context: Context | None = None) -> None:
    """Shut `context` (default: the global one) down unless it is already, as `try_shutdown`.

    rclpy's own SIGINT/SIGTERM handler shuts the contexts down from another thread, without
    the lock `try_shutdown` takes: between its check and its shutdown the handler may get
    there first, and `try_shutdown` then raises "rcl_shutdown already called". A context
    that is down after such an error was shut down by the signal, which is what was asked.
    """
    try:
        rclpy.try_shutdown(context=context)
    except RuntimeError:
        if rclpy.ok(context=context):
            raise
