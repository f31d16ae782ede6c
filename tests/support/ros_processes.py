"""Start ROS 2 processes for tests: DDS on this host, a domain of their own, loopback only."""

from __future__ import annotations

import functools
import itertools
import os
import subprocess

from maple_design.ros.dds_scope import host_only_environment

_DOMAIN_IDS = itertools.count(int(os.getpid()) % 50)


@functools.lru_cache(maxsize=1)
def loopback_namespace_available() -> bool:
    """Return True when this process may create a network namespace with only loopback."""
    try:
        return subprocess.run(
            ['unshare', '--net', '--', 'sh', '-c', 'ip link set lo up'],
            capture_output=True, timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def in_loopback_namespace(command: list[str]) -> list[str]:
    """Wrap `command` to run in a new network namespace whose only interface is loopback.

    Every process of one graph must share one namespace, so wrap a single launcher (a shell
    or a Python driver) that starts them all. Where namespaces are not permitted the command
    runs as is, still with DDS discovery limited to localhost by `ros_environment`.
    """
    if not loopback_namespace_available():
        return command
    return ['unshare', '--net', '--', 'sh', '-c', 'ip link set lo up && exec "$@"', 'netns',
            *command]


def ros_environment(domain_id: int | None = None) -> dict[str, str]:
    """Return the environment for a test's ROS processes, on a fresh ROS_DOMAIN_ID."""
    environment = host_only_environment(os.environ)
    environment['ROS_DOMAIN_ID'] = str(next_domain_id() if domain_id is None else domain_id)
    return environment


def next_domain_id() -> int:
    """Return a domain id no other graph of this test session uses (1..100)."""
    return next(_DOMAIN_IDS) % 100 + 1
