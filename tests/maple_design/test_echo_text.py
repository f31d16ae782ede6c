"""`echo` prints a message as `ros2 topic echo` does: YAML of its fields, then '---'."""

from __future__ import annotations

from geometry_msgs.msg import TwistStamped
import pytest
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import Float64

from maple_design.cli.echo_text import echo_text, EchoOptions


def test_a_message_is_its_fields_in_declaration_order_then_a_separator():
    message = TwistStamped()
    message.header.stamp.sec, message.header.frame_id = 3, 'epuck_00/base_link'
    message.twist.linear.x, message.twist.angular.z = 0.1, -2.5
    assert echo_text(message, EchoOptions()) == (
        'header:\n'
        '  stamp:\n'
        '    sec: 3\n'
        '    nanosec: 0\n'
        '  frame_id: epuck_00/base_link\n'
        'twist:\n'
        '  linear:\n'
        '    x: 0.1\n'
        '    y: 0.0\n'
        '    z: 0.0\n'
        '  angular:\n'
        '    x: 0.0\n'
        '    y: 0.0\n'
        '    z: -2.5\n'
        '---\n')


def cloud() -> PointCloud2:
    message = PointCloud2(width=2, point_step=8)
    message.fields = [PointField(name='value', offset=0, datatype=8, count=1)]
    message.data = bytes(range(16))
    return message


def test_long_sequences_and_strings_are_cut_at_the_truncate_length_and_end_in_dots():
    text = echo_text(cloud(), EchoOptions(truncate_length=3))
    assert "data:\n- 0\n- 1\n- 2\n- '...'\nis_dense: false\n---\n" in text
    assert 'fields:\n- name: val...\n  offset: 0\n  datatype: 8\n  count: 1\n' in text


def test_full_length_shows_every_element():
    text = echo_text(cloud(), EchoOptions(truncate_length=None))
    assert text.split('data:\n')[1].count('- ') == 16 and '- name: value\n' in text


@pytest.mark.parametrize('options, expected', [
    (EchoOptions(no_arr=True), "data: '<sequence length: 16>'"),
    (EchoOptions(no_str=True), "frame_id: '<string length: <0>>'"),
])
def test_sequences_and_strings_can_be_shown_by_length_only(options, expected):
    assert expected in echo_text(cloud(), options)


def test_flow_style_is_one_line_per_message():
    assert echo_text(Float64(data=0.5), EchoOptions(flow_style=True)) == '{data: 0.5}\n---\n'
