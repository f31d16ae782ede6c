"""The contract ships the ros2msg schemas of its types, equal to the installed Jazzy texts."""

from __future__ import annotations

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
import pytest
import yaml

from maple_controller.contract import topics
from maple_controller.contract.schemas import (
    field_types,
    message_definition,
    message_text,
    qos_to_yaml,
)

CONTRACT_TYPES = sorted({topic.type_name for topic in
                         (*topics.ROBOT_TOPICS, *topics.GLOBAL_TOPICS, topics.RECORDER_PROGRESS)})


def shipped_types() -> list[str]:
    found, pending = set(), list(CONTRACT_TYPES)
    while pending:
        name = pending.pop()
        if name not in found:
            found.add(name)
            pending += field_types(name)
    return sorted(found)


@pytest.mark.parametrize('type_name', shipped_types())
def test_a_shipped_text_is_the_installed_one(type_name):
    package, _, name = type_name.split('/')
    installed = Path(get_package_share_directory(package)) / 'msg' / f'{name}.msg'
    assert message_text(type_name) == installed.read_text()


def test_a_type_outside_the_contract_is_named():
    with pytest.raises(KeyError, match='nav_msgs/msg/Odometry is not a message type'):
        message_text('nav_msgs/msg/Odometry')


def test_a_definition_lists_each_dependency_once_after_a_separator():
    definition = message_definition('sensor_msgs/msg/PointCloud2')
    headers = [line for line in definition.splitlines() if line.startswith('MSG: ')]
    assert headers == ['MSG: std_msgs/msg/Header', 'MSG: builtin_interfaces/msg/Time',
                       'MSG: sensor_msgs/msg/PointField']
    assert definition.count('=' * 80 + '\nMSG: ') == 3


def test_qos_text_is_yaml_rosbag2_reads():
    profile = yaml.safe_load(qos_to_yaml(topics.STREAM_QOS))[0]
    assert profile['history'] == 'keep_last' and profile['depth'] == 10
    latched = yaml.safe_load(qos_to_yaml(topics.SCORE_QOS))[0]
    assert latched['durability'] == 'transient_local' and latched['reliability'] == 'reliable'
