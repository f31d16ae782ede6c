"""Run a contract publisher and subscriber (contract_peer.py) and record their UDP sockets.

    python dds_socket_driver.py --out sockets.json

Meant to run inside a loopback-only network namespace: it first adds a veth pair with the
address 10.99.0.1 there (when the kernel allows it), so that a socket bound to a network
interface's address shows up as it would on a machine with eth0, without any network.
The sockets of both processes are sampled every 0.1 s until they end.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import subprocess
import sys
import time

from maple_design.ros.dds_scope import udp_sockets

PEER = Path(__file__).parent / 'contract_peer.py'
VETH = 'ip link add maple0 type veth peer name maple1 && ip addr add 10.99.0.1/24 dev maple0 ' \
       '&& ip link set maple0 up && ip link set maple1 up'


def add_network_interface() -> bool:
    """Add a veth interface with a non-loopback address; return True if it was added."""
    return subprocess.run(['sh', '-c', VETH], capture_output=True).returncode == 0


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('--out', required=True)
    parser.add_argument('--timeout', type=float, default=30.0)
    args = parser.parse_args()
    interface = add_network_interface()
    peer = [sys.executable, str(PEER)]
    common = ['--robots', '2', '--timeout', str(args.timeout)]
    processes = {
        'publisher': subprocess.Popen([*peer, 'publisher', *common]),
        'subscriber': subprocess.Popen([*peer, 'subscriber', *common,
                                        '--out', str(Path(args.out).with_suffix('.npz'))]),
    }
    seen: dict[str, set[tuple[str, int]]] = {name: set() for name in processes}
    deadline = time.monotonic() + args.timeout + 10
    while any(p.poll() is None for p in processes.values()) and time.monotonic() < deadline:
        for name, process in processes.items():
            seen[name].update(udp_sockets(process.pid))
        time.sleep(0.1)
    for process in processes.values():
        process.kill()
    Path(args.out).write_text(json.dumps({
        'interface_added': interface,
        'returncodes': {name: p.wait() for name, p in processes.items()},
        'sockets': {name: sorted(found) for name, found in seen.items()},
    }))
    return 0


if __name__ == '__main__':
    sys.exit(main())
