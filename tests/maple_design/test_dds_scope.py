"""dds_scope: the environment that keeps DDS on this host, and reading a process's UDP sockets."""

from __future__ import annotations

import os
import socket

from maple_design.ros.dds_scope import (
    _local_address,
    host_only_environment,
    is_loopback,
    udp_sockets,
)


def test_with_an_existing_profile_the_range_is_system_default_and_both_variables_name_it(
        tmp_path):
    profile = tmp_path / 'profile.xml'
    profile.write_text('<dds/>')
    environment = host_only_environment({'FASTRTPS_DEFAULT_PROFILES_FILE': str(profile),
                                         'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
    assert environment['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SYSTEM_DEFAULT'
    assert environment['FASTDDS_DEFAULT_PROFILES_FILE'] == str(profile)


def test_without_a_profile_file_the_range_falls_back_to_localhost(tmp_path):
    environment = host_only_environment(
        {'FASTRTPS_DEFAULT_PROFILES_FILE': str(tmp_path / 'missing.xml'),
         'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SYSTEM_DEFAULT'})
    assert environment['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


def test_proc_net_udp_addresses_decode_for_ipv4_and_ipv6():
    assert _local_address('0100007F:1CE8') == ('127.0.0.1', 7400)
    assert _local_address('00000000000000000000000001000000:0050') == ('::1', 80)
    assert _local_address('0000000000000000FFFF00000100007F:0001') == ('::ffff:7f00:1', 1)


def test_loopback_covers_127_8_ipv6_and_mapped_addresses_only():
    assert all(map(is_loopback, ['127.0.0.1', '127.9.0.1', '::1', '::ffff:7f00:1']))
    assert not any(map(is_loopback, ['0.0.0.0', '10.99.0.1', '::', '239.255.0.1']))


def test_the_sockets_of_this_process_are_listed_with_their_bound_address():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as udp:
        udp.bind(('127.0.0.1', 0))
        assert ('127.0.0.1', udp.getsockname()[1]) in udp_sockets(os.getpid())
