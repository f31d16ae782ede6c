"""The Foxglove layout in docs/ draws the recorded topics: every name and field it uses exists."""

from __future__ import annotations

import json

import pytest

from maple_controller.contract import topics
from maple_design.recording.episode_recording import read_messages
from support.recordings import record_steps, synthetic_steps
from support.repository import ROOT

LAYOUT = ROOT / 'docs' / 'foxglove-layout.json'
ROBOTS = 20


@pytest.fixture(scope='module')
def layout():
    return json.loads(LAYOUT.read_text())


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    """The first message of every topic of a one-step recording of 20 robots, as payloads."""
    path = tmp_path_factory.mktemp('layout') / 'step.mcap'
    record_steps(path, ROBOTS, synthetic_steps(2, ROBOTS, 1))
    first = {}
    for record in read_messages(path):
        first.setdefault(record.topic, record.payload)
    return first


def test_every_panel_the_layout_places_is_configured(layout):
    def leaves(node):
        return [node] if isinstance(node, str) else [*leaves(node['first']),
                                                     *leaves(node['second'])]
    assert sorted(leaves(layout['layout'])) == sorted(layout['configById'])


def test_the_3d_panel_shows_the_arena_frame_with_markers_robots_and_every_cloud(layout):
    panel = layout['configById']['3D!arena']
    assert panel['followTf'] == topics.ARENA_FRAME
    shown = panel['topics']
    assert shown['/arena/markers']['visible'] and shown['/tracking/poses']['visible']
    clouds = {name for name, topic in topics.recorded_topics(ROBOTS)
              if topic.type_name == topics.POINT_CLOUD}
    assert clouds <= set(shown)


def test_every_cloud_is_coloured_by_one_of_its_fields(layout, recorded):
    for name, settings in layout['configById']['3D!arena']['topics'].items():
        if 'colorField' in settings:
            fields = [field['name'] for field in recorded[name]['fields']]
            assert settings['colorField'] in fields, name


def test_every_plotted_path_is_a_number_in_a_recorded_message(layout, recorded):
    paths = [path['value'] for key, panel in layout['configById'].items()
             if key.startswith('Plot!') for path in panel['paths']]
    assert '/tracking/score.data' in paths
    assert {f'/epuck_{r:02d}/cmd_vel.twist.linear.x' for r in range(ROBOTS)} <= set(paths)
    for path in paths:
        topic, *fields = path.split('.')
        value = recorded[topic]
        for field in fields:
            value = value[field]
        assert isinstance(value, float), path
