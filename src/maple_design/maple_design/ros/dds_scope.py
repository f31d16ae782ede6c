"""Keep DDS on this host: the environment of every started process, and a check of its sockets.

`ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` limits discovery to this host, but rmw_fastrtps
(Jazzy) then appends a UDPv4 transport of its own with no interface allow-list, whose sockets
are bound to every interface (0.0.0.0 and each network address). The workspace's Fast DDS
profile (`ros2_ws/fastdds-loopback.xml`) binds every socket to 127.0.0.1 instead, and the rmw
applies a profile unchanged only with the range `SYSTEM_DEFAULT`. So a process gets
`SYSTEM_DEFAULT` when the profile file exists, and `LOCALHOST` (discovery on this host, sockets
on every interface) when it does not.
"""

from __future__ import annotations

from collections.abc import Mapping
import ipaddress
import os
from pathlib import Path

PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')
"""Fast DDS 2.x reads the first, Fast DDS 3.x the second; both name the same file."""


def loopback_profile(environment: Mapping[str, str]) -> str | None:
    """Return the Fast DDS profile file `environment` names, if that file exists.

    Args:
        environment: the variables of the process to start.

    Returns:
        The path of the profile, or None when no existing file is named.
    """
    for variable in PROFILE_VARIABLES:
        path = environment.get(variable)
        if path and Path(path).is_file():
            return path
    return None


def host_only_environment(environment: Mapping[str, str]) -> dict[str, str]:
    """Return a copy of `environment` in which DDS stays on this host.

    Args:
        environment: the variables of the process to start (usually `os.environ`).

    Returns:
        The same variables with both profile variables and `ROS_AUTOMATIC_DISCOVERY_RANGE`
        set: `SYSTEM_DEFAULT` with the profile applied, or `LOCALHOST` without one.
    """
    result = dict(environment)
    profile = loopback_profile(environment)
    if profile is None:
        result['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        return result
    result.update(dict.fromkeys(PROFILE_VARIABLES, profile))
    result['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SYSTEM_DEFAULT'
    return result


def udp_sockets(pid: int) -> list[tuple[str, int]]:
    """List the local addresses of the UDP sockets (IPv4 and IPv6) process `pid` holds open.

    Args:
        pid: a process of this machine (in this process's network namespace or its own).

    Returns:
        (address, port) pairs, in /proc/<pid>/net/udp then udp6 order; empty when the process
        has ended or its file descriptors cannot be read.
    """
    try:
        fds = os.listdir(f'/proc/{pid}/fd')
    except OSError:
        return []
    inodes = set()
    for fd in fds:
        try:
            target = os.readlink(f'/proc/{pid}/fd/{fd}')
        except OSError:
            continue  # closed meanwhile (the listing's own descriptor, for one)
        if target.startswith('socket:['):
            inodes.add(target[len('socket:['):-1])
    found = []
    for table in ('udp', 'udp6'):
        try:
            lines = Path(f'/proc/{pid}/net/{table}').read_text().splitlines()[1:]
        except OSError:
            return found
        found += [_local_address(fields[1]) for fields in map(str.split, lines)
                  if fields[9] in inodes]
    return found


def _local_address(hex_address: str) -> tuple[str, int]:
    """Decode /proc/net/udp's `0100007F:1CE8` (host byte order words) to ('127.0.0.1', 7400)."""
    address, port = hex_address.split(':')
    raw = bytes.fromhex(address)
    host_order = b''.join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
    return str(ipaddress.ip_address(host_order)), int(port, 16)


def is_loopback(address: str) -> bool:
    """Return True for 127.0.0.0/8, ::1 and IPv4-mapped loopback addresses."""
    parsed = ipaddress.ip_address(address)
    mapped = getattr(parsed, 'ipv4_mapped', None)
    return (mapped or parsed).is_loopback
