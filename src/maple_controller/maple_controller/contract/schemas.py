"""The `ros2msg` schema of every message type of the contract, as rosbag2 records it in MCAP.

The `.msg` texts the contract's types use are shipped in `msg/<package>/<Type>.msg` (copies of
the Jazzy common_interfaces texts, checked equal to the installed ones by a test), so that the
recorder and replay encode and decode CDR without ROS installed, and a change of message types
changes them in this one place. A definition is the type's `.msg` text followed by each type
it depends on (depth first, each once), every one after a line of 80 '=' and
`MSG: pkg/msg/Type`.
"""

from __future__ import annotations

import functools
from importlib import resources
import re

from maple_controller.contract.topics import Qos

SEPARATOR = '=' * 80
PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string', 'wstring',
})
_FIELD = re.compile(r'^\s*([A-Za-z][\w/]*)(?:<=\d+)?(?:\[[^\]]*\])?\s+\w+')
_INFINITE = '{sec: 9223372036, nsec: 854775807}'


@functools.lru_cache(maxsize=None)
def message_text(type_name: str) -> str:
    """Return the `.msg` text of 'pkg/msg/Type'.

    Raises:
        KeyError: when the contract ships no such type.
    """
    package, _, name = type_name.split('/')
    path = resources.files('maple_controller.contract').joinpath('msg', package, f'{name}.msg')
    if not path.is_file():
        raise KeyError(f'{type_name} is not a message type of the contract')
    return path.read_text()


def field_types(type_name: str) -> list[str]:
    """Return the complex types 'pkg/msg/Type' the fields of `type_name` use, in order."""
    package = type_name.split('/')[0]
    found = []
    for line in message_text(type_name).splitlines():
        match = _FIELD.match(line.split('#', 1)[0])
        if not match or match.group(1) in PRIMITIVES:  # constants are always primitives
            continue
        base = match.group(1)
        dependency = base.replace('/', '/msg/') if '/' in base else f'{package}/msg/{base}'
        if dependency not in found:
            found.append(dependency)
    return found


@functools.lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """Return the full `ros2msg` definition of `type_name`, dependencies included."""
    seen: set[str] = {type_name}
    parts = [message_text(type_name).rstrip('\n')]

    def visit(name: str) -> None:
        for dependency in field_types(name):
            if dependency not in seen:
                seen.add(dependency)
                parts.append(f'{SEPARATOR}\nMSG: {dependency}\n'
                             f'{message_text(dependency).rstrip(chr(10))}')
                visit(dependency)

    visit(type_name)
    return '\n'.join(parts) + '\n'


def qos_to_yaml(qos: Qos) -> str:
    """Return `qos` as rosbag2 (Jazzy) writes `offered_qos_profiles`: a YAML list of one."""
    return (f'- history: keep_last\n'
            f'  depth: {qos.depth}\n'
            f'  reliability: {"reliable" if qos.reliable else "best_effort"}\n'
            f'  durability: {"transient_local" if qos.transient_local else "volatile"}\n'
            f'  deadline: {_INFINITE}\n'
            f'  lifespan: {_INFINITE}\n'
            '  liveliness: automatic\n'
            f'  liveliness_lease_duration: {_INFINITE}\n'
            '  avoid_ros_namespace_conventions: false\n')
