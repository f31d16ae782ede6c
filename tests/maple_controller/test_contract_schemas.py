"""The contract ships the ros2msg schemas and type hashes of its types, as rosbag2 writes them."""

from __future__ import annotations

import json
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
import pytest
import yaml

from maple_controller.contract import topics
from maple_controller.contract.schemas import (
    message_definition,
    message_text,
    qos_to_yaml,
    SEPARATOR,
    spelled_dependencies,
    TYPE_HASHES,
)

RECORDED_TYPES = sorted({topic.type_name for _, topic in topics.recorded_topics(1)})
CONTRACT_TYPES = sorted({*RECORDED_TYPES, topics.RECORDER_PROGRESS.type_name})
NOT_IN_WHEELS = frozenset({'tf2_msgs/msg/TFMessage'})
TF_MESSAGE_TEXT = 'geometry_msgs/TransformStamped[] transforms\n'
"""tf2_msgs/msg/TFMessage.msg of ros2/geometry2, branch jazzy."""


def shipped_types() -> list[str]:
    found, pending = set(), list(CONTRACT_TYPES)
    while pending:
        name = pending.pop()
        if name not in found:
            found.add(name)
            pending += [f'{package}/msg/{kind}' for package, kind in
                        (spelled.split('/') for spelled in spelled_dependencies(name))]
    return sorted(found)


@pytest.mark.parametrize('type_name', shipped_types())
def test_a_shipped_text_is_the_installed_one(type_name):
    if type_name in NOT_IN_WHEELS:
        assert message_text(type_name) == TF_MESSAGE_TEXT
        return
    package, _, name = type_name.split('/')
    installed = Path(get_package_share_directory(package)) / 'msg' / f'{name}.msg'
    assert message_text(type_name) == installed.read_text()


def test_a_type_outside_the_contract_is_named():
    with pytest.raises(KeyError, match='nav_msgs/msg/Odometry is not a message type'):
        message_text('nav_msgs/msg/Odometry')


def test_a_definition_is_laid_out_as_rosbag2_lays_it_out_regression_issue_22():
    # rosbag2 (LocalMessageDefinitionSource): the text, then each dependency in sorted order,
    # depth first, headed by the type as the field spells it, after a blank line.
    def part(spelled, full):
        return f'\n{SEPARATOR}\nMSG: {spelled}\n{message_text(full)}'
    expected = (message_text('sensor_msgs/msg/PointCloud2')
                + part('sensor_msgs/PointField', 'sensor_msgs/msg/PointField')
                + part('std_msgs/Header', 'std_msgs/msg/Header')
                + part('builtin_interfaces/Time', 'builtin_interfaces/msg/Time'))
    assert message_definition('sensor_msgs/msg/PointCloud2') == expected


def test_the_transforms_schema_names_every_type_it_uses_once():
    headers = [line for line in message_definition('tf2_msgs/msg/TFMessage').splitlines()
               if line.startswith('MSG: ')]
    assert headers == ['MSG: geometry_msgs/TransformStamped', 'MSG: geometry_msgs/Transform',
                       'MSG: geometry_msgs/Quaternion', 'MSG: geometry_msgs/Vector3',
                       'MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time']


def test_every_recorded_type_has_a_hash():
    assert sorted(TYPE_HASHES) == RECORDED_TYPES


@pytest.mark.parametrize('type_name', sorted(set(RECORDED_TYPES) - NOT_IN_WHEELS))
def test_a_type_hash_is_the_installed_type_description_s(type_name):
    package, _, name = type_name.split('/')
    description = Path(get_package_share_directory(package)) / 'msg' / f'{name}.json'
    hashes = json.loads(description.read_text())['type_hashes']
    assert TYPE_HASHES[type_name] == hashes[0]['hash_string']


def test_the_transforms_type_hash_is_rosidl_s_hash_of_the_shipped_text(tmp_path):
    from rosidl_adapter.msg import convert_msg_to_idl
    from rosidl_generator_type_description import (
        calculate_type_hash,
        serialize_individual_type_description,
    )
    from rosidl_parser.definition import IdlLocator, Message
    from rosidl_parser.parser import parse_idl_file
    (tmp_path / 'tf2_msgs').mkdir()
    (tmp_path / 'tf2_msgs' / 'TFMessage.msg').write_text(message_text('tf2_msgs/msg/TFMessage'))
    idl = convert_msg_to_idl(tmp_path, 'tf2_msgs', Path('tf2_msgs/TFMessage.msg'), tmp_path)
    message = parse_idl_file(IdlLocator(tmp_path, idl.relative_to(tmp_path))).content \
        .get_elements_of_type(Message)[0]
    own = serialize_individual_type_description(message.structure.namespaced_type,
                                                message.structure.members)
    stamped = json.loads((Path(get_package_share_directory('geometry_msgs')) / 'msg'
                          / 'TransformStamped.json').read_text())['type_description_msg']
    referenced = sorted([stamped['type_description'], *stamped['referenced_type_descriptions']],
                        key=lambda description: description['type_name'])
    assert TYPE_HASHES['tf2_msgs/msg/TFMessage'] == calculate_type_hash(
        {'type_description': own, 'referenced_type_descriptions': referenced})


def test_qos_text_is_what_rosbag2_writes_of_a_discovered_publisher():
    # DDS discovery carries no history: rclpy reports history 3 (unknown) and depth 0.
    assert qos_to_yaml(topics.SCORE_QOS) == (
        '- history: unknown\n  depth: 0\n  reliability: reliable\n'
        '  durability: transient_local\n'
        '  deadline:\n    sec: 9223372036\n    nsec: 854775807\n'
        '  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n'
        '  liveliness: automatic\n'
        '  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n'
        '  avoid_ros_namespace_conventions: false')
    profile = yaml.safe_load(qos_to_yaml(topics.STREAM_QOS))[0]
    assert profile['reliability'] == 'reliable' and profile['durability'] == 'volatile'
