"""A payload encodes to the CDR rclpy sends for the node's message, and decodes back to it."""

from __future__ import annotations

import pytest
from rclpy.serialization import deserialize_message, serialize_message

from maple_controller.contract import payloads, topics, world_payloads
from maple_controller.ros import conversions
from maple_controller.ros.topics import message_class
from maple_design.recording import cdr
from maple_design.ros.contract_loopback import synthetic_contract_step


def every_payload():
    values = synthetic_contract_step(seed=5, num_robots=3, step=7)
    sensed = payloads.readings_to_payloads(values.readings, 0, 1, values.step)
    return [
        (topics.PROXIMITY.type_name, sensed.proximity),
        (topics.RANGE_AND_BEARING.type_name, sensed.range_and_bearing),
        (topics.CMD_VEL.type_name,
         payloads.wheel_command_to_payloads(values.command, 0, values.step)[2]),
        (topics.CLOCK.type_name, payloads.step_to_clock(values.step)),
        (topics.TRACKING_POSES.type_name, world_payloads.poses_to_payload(
            values.poses.position_m[0], values.poses.yaw_rad[0], values.step)),
        (topics.TRACKING_SCORE.type_name, world_payloads.score_to_payload(values.score)),
        (topics.ARENA_MARKERS.type_name, world_payloads.markers_to_payload(values.markers)),
    ]


@pytest.mark.parametrize('type_name, payload', every_payload(), ids=lambda v: str(v)[:30])
def test_a_payload_encodes_to_the_message_rclpy_would_send(type_name, payload):
    msg_type = message_class(type_name)
    msg = conversions.payload_to_msg(payload, msg_type)
    data = cdr.encoder(type_name)(payload)
    assert deserialize_message(data, msg_type) == msg
    assert len(data) == len(serialize_message(msg))


@pytest.mark.parametrize('type_name, payload', every_payload(), ids=lambda v: str(v)[:30])
def test_a_decoded_payload_is_the_node_side_payload(type_name, payload):
    msg = conversions.payload_to_msg(payload, message_class(type_name))
    decoded = cdr.decoder(type_name)(cdr.encoder(type_name)(payload))
    assert decoded == conversions.msg_to_payload(msg)
