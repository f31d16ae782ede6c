"""The `ros2msg` schema and type hash of every recorded message type, as rosbag2 records them.

The `.msg` texts the contract's types use are shipped in `msg/<package>/<Type>.msg` (copies of
the Jazzy texts, checked equal to the installed ones by a test; tf2_msgs, which no PyPI wheel
ships, is copied from ros2/geometry2 jazzy), so that the recorder and replay encode and decode
CDR without ROS installed, and a change of message types changes them in this one place.

A definition is laid out as rosbag2 (Jazzy, `LocalMessageDefinitionSource`) lays it out, which
is what Foxglove's parser expects: the type's `.msg` text, then each type it depends on,
depth first, each once, in sorted order, after a blank line, a line of 80 '=' and
`MSG: <the type as the field spells it>` ('MSG: std_msgs/Header', not 'std_msgs/msg/Header').
"""
from __future__ import annotations

import functools
from importlib import resources
import re
from types import MappingProxyType

from maple_controller.contract.topics import Qos

SEPARATOR = '=' * 80
PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string', 'wstring',
})
_ROSBAG2_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
"""rosbag2's own pattern of a field's type (rosbag2_cpp `MSG_FIELD_TYPE_REGEX`)."""
_INFINITE_S, _INFINITE_NS = 9223372036, 854775807  # RMW_DURATION_INFINITE

TYPE_HASHES = MappingProxyType({
    'geometry_msgs/msg/PoseArray':
        'RIHS01_af0cc36d190e104d546d168d6b39df04fa4b4ccecf59cb4c9ed328d3d5004aa0',
    'geometry_msgs/msg/TwistStamped':
        'RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64',
    'rosgraph_msgs/msg/Clock':
        'RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564',
    'sensor_msgs/msg/PointCloud2':
        'RIHS01_9198cabf7da3796ae6fe19c4cb3bdd3525492988c70522628af5daa124bae2b5',
    'std_msgs/msg/Float64':
        'RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a',
    'tf2_msgs/msg/TFMessage':
        'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087',
    'visualization_msgs/msg/MarkerArray':
        'RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf',
})
"""The RIHS01 type hash (REP 2011) of every recorded type, as rosidl computes it and rosbag2
writes it in a channel's `topic_type_hash` (checked against the installed type descriptions,
and for tf2_msgs against rosidl's hash of the shipped text, by a test)."""


def _full_name(spelled: str) -> str:
    package, *_, name = spelled.split('/')
    return f'{package}/msg/{name}'


@functools.lru_cache(maxsize=None)
def message_text(type_name: str) -> str:
    """Return the `.msg` text of 'pkg/msg/Type' (or 'pkg/Type').

    Raises:
        KeyError: when the contract ships no such type.
    """
    package, _, name = _full_name(type_name).split('/')
    path = resources.files('maple_controller.contract').joinpath('msg', package, f'{name}.msg')
    if not path.is_file():
        raise KeyError(f'{type_name} is not a message type of the contract')
    return path.read_text()


def spelled_dependencies(type_name: str) -> list[str]:
    """Return the types the fields of `type_name` use as rosbag2 names them, sorted.

    As spelled in the field ('std_msgs/Header'), or prefixed by the type's own package when
    the field names the type alone ('Header' in std_msgs: 'std_msgs/Header').
    """
    package = type_name.split('/')[0]
    found = set()
    for match in _ROSBAG2_FIELD_TYPE.finditer(message_text(type_name)):
        spelled = match.group(1)
        if spelled not in PRIMITIVES:
            found.add(spelled if '/' in spelled else f'{package}/{spelled}')
    return sorted(found)


@functools.lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """Return the full `ros2msg` definition of `type_name`, dependencies included."""
    seen: set[str] = set()

    def text_with_dependencies(name: str) -> str:
        text = message_text(name)
        for dependency in spelled_dependencies(name):
            if dependency not in seen:
                seen.add(dependency)
                text += (f'\n{SEPARATOR}\nMSG: {dependency}\n'
                         + text_with_dependencies(dependency))
        return text

    return text_with_dependencies(type_name)


def qos_to_yaml(qos: Qos) -> str:
    """Return a publisher's `qos` as rosbag2 (Jazzy) writes `offered_qos_profiles`.

    rosbag2 records what discovery reports of each publisher, and DDS discovery carries no
    history: Fast DDS reports history 'unknown' and depth 0 (as rclpy's
    `get_publishers_info_by_topic` does here). The text is yaml-cpp's block layout of a list
    of one profile, without a final newline, as `YAML::Dump` writes it.
    """
    infinite = f'\n    sec: {_INFINITE_S}\n    nsec: {_INFINITE_NS}'
    return ('- history: unknown\n'
            '  depth: 0\n'
            f'  reliability: {"reliable" if qos.reliable else "best_effort"}\n'
            f'  durability: {"transient_local" if qos.transient_local else "volatile"}\n'
            f'  deadline:{infinite}\n'
            f'  lifespan:{infinite}\n'
            '  liveliness: automatic\n'
            f'  liveliness_lease_duration:{infinite}\n'
            '  avoid_ros_namespace_conventions: false')
