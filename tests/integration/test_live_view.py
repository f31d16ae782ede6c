"""The live view, watched with Foxglove's own WebSocket client, shows what the world published:
a real `live_view` fed by a stand-in simulator and tracker, decoded by tests/foxglove/live.mjs."""

from __future__ import annotations

import json
import math
from pathlib import Path
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from maple_controller.contract.markers import MarkerShape
from maple_design.live_view import scene
from support.design_runs import shortened_mission
from support.live_view_driver import FOXGLOVE, NODE, served_markers
from support.ros_processes import in_loopback_namespace, ros_environment

DRIVER = Path(__file__).parents[1] / 'support' / 'live_view_driver.py'
STEPS, ROBOTS = 6, 4
CHOCOLATE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')

pytestmark = [pytest.mark.graph, pytest.mark.slow]


@pytest.fixture(scope='module')
def watched(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp('live') / 'result.json'
    command = [sys.executable, str(DRIVER), '--steps', str(STEPS), '--robots', str(ROBOTS),
               '--out', str(out)]
    result = subprocess.run(['timeout', '-k', '5', '180', *in_loopback_namespace(command)],
                            env=ros_environment(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    watched = json.loads(out.read_text())
    assert watched['serving'] is not None, watched['live_output']
    assert watched['client_returncode'] == 0, watched['client_errors']
    return watched


def messages_of(watched: dict, topic: str) -> list[dict]:
    return [line for line in watched['decoded'] if line.get('topic') == topic]


def test_the_server_listens_on_loopback_only_and_stops_cleanly_on_ctrl_c(watched):
    assert watched['serving'].startswith('serving on ws://127.0.0.1:')
    assert watched['listening'] == ['0100007F']  # 127.0.0.1, and no IPv6 socket
    assert watched['live_returncode'] == 0, watched['live_output']


def test_the_robots_decoded_are_the_poses_served_step_by_step(watched):
    robots = messages_of(watched, scene.ROBOTS_TOPIC)
    assert [m['schemaName'] for m in robots] == ['foxglove.SceneUpdate'] * STEPS
    for served, decoded in zip(watched['served']['steps'], robots, strict=True):
        entities = {e['id']: e for e in decoded['message']['entities']}
        assert sorted(entities) == sorted([f'epuck_{r:02d}' for r in range(ROBOTS)]
                                          + [scene.SCORE_ENTITY])
        for robot in range(ROBOTS):
            entity = entities[f'epuck_{robot:02d}']
            assert entity['frame_id'] == 'arena'
            assert entity['timestamp'] == {'seconds': served['step'] // 10,
                                           'nanos': served['step'] % 10 * 100_000_000}
            pose = entity['arrows'][0]['pose']
            x, y = served['position'][robot]
            assert (pose['position']['x'], pose['position']['y']) == (x, y)
            yaw = 2.0 * math.atan2(pose['orientation']['z'], pose['orientation']['w'])
            assert yaw == pytest.approx(served['yaw'][robot], abs=1e-12)
            assert entity['cylinders'][0]['pose']['position']['x'] == x


def test_the_scores_decoded_are_the_scores_served_with_their_steps(watched):
    scores = messages_of(watched, scene.SCORE_TOPIC)
    assert [m['encoding'] for m in scores] == ['json'] * STEPS
    served = watched['served']['steps']
    assert [m['message'] for m in scores] == [{'data': s['score'], 'step': s['step']}
                                              for s in served]
    # each step's label shows the score heard before it: none before the first
    labels = [next(e for e in m['message']['entities'] if e['id'] == scene.SCORE_ENTITY)
              ['texts'][0]['text'] for m in messages_of(watched, scene.ROBOTS_TOPIC)]
    assert labels[0].endswith('score none yet')
    for step in range(1, STEPS):
        assert labels[step] == scene.score_label(served[step - 1]['score'], step)


def test_the_arena_reaches_a_client_that_subscribed_before_it_was_published(watched):
    arena = messages_of(watched, scene.ARENA_TOPIC)
    assert len(arena) == 1 and arena[0]['schemaName'] == 'foxglove.SceneUpdate'
    entities = arena[0]['message']['entities']
    markers = served_markers()
    assert len(entities) == watched['served']['markers'] == len(markers)
    drawn_as = {MarkerShape.CUBE: 'cubes', MarkerShape.SPHERE: 'spheres',
                MarkerShape.CYLINDER: 'cylinders', MarkerShape.TRIANGLE_LIST: 'triangles',
                MarkerShape.LINE_STRIP: 'lines'}
    assert {marker.shape for marker in markers} == set(drawn_as)
    for marker, entity in zip(markers, entities, strict=True):
        assert entity['id'] == f'{marker.namespace}/{marker.marker_id}'
        assert entity['frame_id'] == 'arena' and entity['frame_locked']
        [primitive] = entity[drawn_as[marker.shape]]
        position = primitive['pose']['position']
        assert (position['x'], position['y'], position['z']) == marker.position_m
        colour = primitive.get('color')
        assert (colour['r'], colour['g'], colour['b'], colour['a']) == tuple(
            float(np.float32(c)) for c in marker.rgba)  # ColorRGBA on /arena/markers is float32
        if marker.points_m:
            assert [(p['x'], p['y'], p['z']) for p in primitive['points']] == list(
                marker.points_m)
        else:
            size = primitive['size']
            assert (size['x'], size['y'], size['z']) == marker.scale_m


@pytest.mark.parametrize('port, says', [('70000', 'must be an integer in 0..65535, got 70000'),
                                        ('abc', 'must be an integer')])
def test_a_bad_port_is_one_line_and_exit_status_2(port, says):
    result = subprocess.run(['ros2', 'run', 'maple_design', 'live_view', '--ros-args', '-p',
                             f'port:={port}'], env=ros_environment(), capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('live_view: parameter port ')
    assert says in lines[0]


def wait_for_port(port: int, process: subprocess.Popen, timeout_s: float) -> bool:
    """Return True once something accepts connections on 127.0.0.1:`port`."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and process.poll() is None:
        with socket.socket() as probe:
            if probe.connect_ex(('127.0.0.1', port)) == 0:
                return True
        time.sleep(0.1)
    return False


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


def test_a_graph_episode_with_live_view_is_watched_while_it_runs(tmp_path):
    mission, port = shortened_mission(tmp_path, 'foraging', 5.0), free_port()
    episode = subprocess.Popen(
        ['ros2', 'run', 'maple_design', 'episode', '--mission', str(mission), '--software',
         CHOCOLATE, '--seeds', '2', '--graph', '--live-view', str(port), '--json'],
        env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert wait_for_port(port, episode, 120), episode.communicate()[1][-2000:]
        client = subprocess.run(
            [str(NODE), 'live.mjs', str(port), '/arena/markers=1', '/tracking/poses=3',
             '/tracking/score=3', '--timeout', '120'],
            cwd=FOXGLOVE, capture_output=True, text=True, timeout=150)
        output, errors = episode.communicate(timeout=240)
    finally:
        if episode.poll() is None:
            episode.kill()
    assert client.returncode == 0, client.stderr
    assert episode.returncode == 0, errors[-2000:]
    decoded = [json.loads(line) for line in client.stdout.splitlines()]
    robots = [m for m in decoded if m.get('topic') == scene.ROBOTS_TOPIC]
    ids = {e['id'] for e in robots[0]['message']['entities']}
    assert ids == {f'epuck_{r:02d}' for r in range(20)} | {scene.SCORE_ENTITY}
    steps = [int(e['metadata'][0]['value']) for m in robots for e in m['message']['entities']
             if e['id'] == 'epuck_00']
    assert steps == sorted(set(steps)) and steps[-1] <= 50
    for message in robots:
        for entity in message['message']['entities']:
            if entity['id'] != scene.SCORE_ENTITY:
                position = entity['arrows'][0]['pose']['position']
                assert abs(position['x']) < 1.3 and abs(position['y']) < 1.3
    assert json.loads(output)['scores'][0] >= 0.0
