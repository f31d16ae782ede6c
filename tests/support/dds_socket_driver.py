"""Run a contract publisher and subscriber (contract_peer.py), or a graph episode, and record
the UDP sockets of every process.

    python -m support.dds_socket_driver --out sockets.json   (from tests/)
    python -m support.dds_socket_driver --out sockets.json --episode MISSION --software SOFTWARE

Meant to run inside a loopback-only network namespace: it first adds a veth pair with the
address 10.99.0.1 there (when the kernel allows it), so that a socket bound to a network
interface's address shows up as it would on a machine with eth0, without any network.
The sockets of the processes (for an episode: `ros2 run maple_design episode --graph` and
every process below it) are sampled every 0.1 s until they end.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import subprocess
import sys
import time

from maple_design.ros.dds_scope import udp_sockets
from support.process_tree import command_line, descendants

PEER = Path(__file__).parent / 'contract_peer.py'
VETH = 'ip link add maple0 type veth peer name maple1 && ip addr add 10.99.0.1/24 dev maple0 ' \
       '&& ip link set maple0 up && ip link set maple1 up'


def add_network_interface() -> bool:
    """Add a veth interface with a non-loopback address; return True if it was added."""
    return subprocess.run(['sh', '-c', VETH], capture_output=True).returncode == 0


def pair(out: Path, timeout_s: float) -> dict[str, subprocess.Popen]:
    """Start a contract publisher and subscriber."""
    peer = [sys.executable, str(PEER)]
    common = ['--robots', '2', '--timeout', str(timeout_s)]
    return {
        'publisher': subprocess.Popen([*peer, 'publisher', *common]),
        'subscriber': subprocess.Popen([*peer, 'subscriber', *common,
                                        '--out', str(out.with_suffix('.npz'))]),
    }


def episode(mission: str, software: str) -> dict[str, subprocess.Popen]:
    """Start a graph episode through the `ros2` stand-in on PATH."""
    command = ['ros2', 'run', 'maple_design', 'episode', '--mission', mission, '--software',
               software, '--seeds', '1', '--json', '--graph']
    return {'episode': subprocess.Popen(command, stdout=subprocess.DEVNULL)}


def label(pid: int) -> str:
    """Name a process by its executable: 'maple_sim/simulator', 'ros2', 'python'."""
    words = command_line(pid).split()
    found = [w for w in words if '/lib/maple_' in w]
    if found:
        return '/'.join(Path(found[0]).parts[-2:])
    return Path(words[1] if len(words) > 1 and 'python' in words[0] else words[0]).name \
        if words else str(pid)


def sample(processes: dict[str, subprocess.Popen], deadline: float,
           seen: dict[str, set[tuple[str, int]]]) -> None:
    """Record the UDP sockets of the processes and their descendants until all have ended."""
    while any(p.poll() is None for p in processes.values()) and time.monotonic() < deadline:
        for name, process in processes.items():
            for pid in {process.pid} | descendants(process.pid):
                seen.setdefault(f'{name}: {label(pid)}', set()).update(udp_sockets(pid))
        time.sleep(0.1)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--out', required=True)
    parser.add_argument('--timeout', type=float, default=30.0)
    parser.add_argument('--episode', help='a mission: run a graph episode instead of a pair')
    parser.add_argument('--software', help="the episode's control software")
    args = parser.parse_args()
    interface = add_network_interface()
    processes = (pair(Path(args.out), args.timeout) if args.episode is None
                 else episode(args.episode, args.software))
    seen: dict[str, set[tuple[str, int]]] = {}
    sample(processes, time.monotonic() + args.timeout + 10, seen)
    for process in processes.values():
        process.kill()
    Path(args.out).write_text(json.dumps({
        'interface_added': interface,
        'returncodes': {name: p.wait() for name, p in processes.items()},
        'sockets': {name: sorted(found) for name, found in seen.items() if found},
        'processes': sorted(seen),
    }))
    return 0


if __name__ == '__main__':
    sys.exit(main())
