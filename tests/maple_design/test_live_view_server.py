"""The live view's server binds this host only, refuses a taken port in one line, and serves
what the shipped Foxglove layout shows (its decoding by Foxglove's client: test_live_view)."""

from __future__ import annotations

import json
import socket

import pytest

from maple_design.live_view import scene
from maple_design.live_view.server import HOST, LiveViewError, LiveViewServer
from support.live_view_driver import listening_addresses
from support.repository import ROOT

LAYOUT = ROOT / 'docs' / 'foxglove-layout.json'


def test_the_server_listens_on_127_0_0_1_only():
    server = LiveViewServer(0)
    try:
        assert listening_addresses(server.port) == ['0100007F']
    finally:
        server.stop()
    assert listening_addresses(server.port) == []


def test_a_port_already_taken_is_one_clear_error_naming_it():
    with socket.socket() as taken:
        taken.bind((HOST, 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(LiveViewError, match=f'cannot serve on 127.0.0.1:{port}: .*in use'):
            LiveViewServer(port)


def test_the_shipped_layout_shows_the_live_views_scene_and_plots_its_score():
    layout = json.loads(LAYOUT.read_text())
    shown = layout['configById']['3D!arena']['topics']
    assert shown[scene.ARENA_TOPIC]['visible'] and shown[scene.ROBOTS_TOPIC]['visible']
    paths = {path['value'] for key, panel in layout['configById'].items()
             if key.startswith('Plot!') for path in panel['paths']}
    topic, field = f'{scene.SCORE_TOPIC}.data'.split('.')
    assert f'{topic}.{field}' in paths
    assert scene.score_schema()['properties'][field]['type'] == 'number'
    assert scene.score_message(2.5, 7)[field] == 2.5
