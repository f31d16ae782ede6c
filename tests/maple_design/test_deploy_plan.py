"""`deploy` checks every input before anything starts (one line, exit status 2), prints what
each robot runs, and plans the lab computer's processes: the pure planning core."""

from __future__ import annotations

import dataclasses
import shlex

from hypothesis import given
from hypothesis import strategies as st
import pytest

from maple_controller.driver_bridge import driver_remappings
from maple_controller.software.source import canonical_string, load_software
from maple_design.cli.deploy import main
from maple_design.deploy.plan import (
    DeployError,
    lab_nodes,
    parse_robot_names,
    plan_trial,
    ROBOT_NAME,
)
from maple_sim.arena.mission import load_mission

SOFTWARE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
            '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')
NAMES = ','.join(f'epuck_{k:02d}' for k in range(1, 21))


@pytest.fixture
def software_file(tmp_path):
    path = tmp_path / 'best.txt'
    path.write_text(SOFTWARE + '\n')
    return str(path)


def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize('options, named', [
    (['--mission', 'no-such-mission'], 'no-such-mission'),
    (['--robots', 'epuck_01,epuck_02'], "--robots: 2 robots named, but the mission's swarm"),
    (['--robots', NAMES.replace('epuck_20', 'epuck_01')], '--robots: epuck_01 named more than'),
    (['--robots', NAMES.replace('epuck_20', 'epuck 20')], "--robots: 'epuck 20' is not a robot"),
    (['--robots', NAMES.replace('epuck_20', '')], "--robots: '' is not a robot name"),
    (['--tracking', 'gps'], "--tracking: 'gps' is not one of vrpn, markers"),
    (['--tracking', 'markers'], '--marker-map is required with --tracking markers'),
    (['--marker-map', 'map.yaml'], '--marker-map goes with --tracking markers only'),
    (['--tracking', 'markers', '--marker-map', 'no-such-map.yaml'], 'no-such-map.yaml'),
    (['--duration', '0'], '--duration: 0 s must be a positive multiple of 0.1 s'),
    (['--duration', '2.05'], '--duration: 2.05 s must be'),
    (['--duration', '500'], "at most the mission's 120 s"),
    (['--software', '--fsm-config --nstates 9'], "token 2 '9'"),
    (['--seed', '-1'], '--seed must be in [0, 2147483647], got -1'),
    (['--live-view', '0'], '--live-view must be in [1, 65535], got 0'),
])
def test_a_mistake_is_one_line_naming_it_exit_status_2_and_nothing_starts(
        capsys, tmp_path, software_file, options, named):
    given = {'--software': software_file, '--mission': 'aggregation', '--robots': NAMES,
             '--record': str(tmp_path / 'trial')}
    given.update(dict(zip(options[::2], options[1::2], strict=True)))
    code, out, err = run(capsys, *[word for pair in given.items() for word in pair])
    assert code == 2 and out == ''
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('deploy: ') and named in lines[0], err
    assert not (tmp_path / 'trial').exists()  # no folder made for a trial that cannot run


def test_the_plan_says_what_every_robot_runs_and_starts_nothing(capsys, software_file):
    code, out, err = run(capsys, '--software', software_file, '--mission', 'aggregation',
                         '--robots', NAMES, '--seed', '7', '--virtual-ground', '--plan')
    assert code == 0, err
    lines = out.splitlines()
    assert len(lines) == 20 * 4
    canonical = canonical_string(load_software(SOFTWARE))
    for robot in range(20):
        name = f'epuck_{robot + 1:02d}'
        header, driver, bridge, controller = lines[4 * robot:4 * robot + 4]
        assert header == f'# {name} (contract robot {robot}), on its Pi-puck:'
        driver_words = shlex.split(driver)
        assert driver_words[:6] == ['ros2', 'run', 'epuck_ros2_driver', 'driver', '--ros-args',
                                    '-r']
        assert driver_words[6] == f'__ns:=/driver/{name}'
        assert driver_words[8::2] == driver_remappings(name)
        assert dict(word.split(':=', 1) for word in shlex.split(bridge)[6::2]) == {
            'robot': str(robot), 'names': name, 'calibration': 'calibration',
            'ground_module': 'false'}
        parameters = dict(word.split(':=', 1) for word in shlex.split(controller)[6::2])
        assert parameters == {'robot': str(robot), 'count': '1', 'robots': '20', 'seed': '7',
                              'profile': 'automode', 'software': f'"{canonical}"'}


def test_a_shorter_trial_is_the_mission_with_only_its_duration_changed(software_file):
    plan = plan_trial(software_file, 'foraging', NAMES, duration_s=2.0)
    assert plan.mission.duration_steps == 20
    assert plan.mission == dataclasses.replace(load_mission('foraging'), duration_s=2.0)


def test_the_lab_computer_starts_the_tracker_first_and_the_lab_tracker_last(
        tmp_path, software_file):
    map_file = tmp_path / 'map.yaml'
    map_file.write_text(''.join(f'epuck_{k:02d}: {k - 1}\n' for k in range(1, 21)))
    plan = plan_trial(software_file, 'aggregation', NAMES, tracking='markers',
                      marker_map=str(map_file), seed=4)
    nodes = lab_nodes(plan, tmp_path / 'mission.yaml', tmp_path / 'trial.mcap', 8765)
    assert [node.name for node in nodes] == ['tracker', 'recorder', 'live_view', 'lab_tracker']
    tracker, recorder, _, lab = (dict(node.parameters) for node in nodes)
    assert tracker['listeners'] == 3 and tracker['exit_when_done'] == 'true'
    assert recorder['output'] == str(tmp_path / 'trial.mcap') and recorder['robots'] == 20
    assert lab == {'mission': str(tmp_path / 'mission.yaml'), 'seed': 4, 'robots': NAMES,
                   'tracking': 'markers', 'virtual_ground': 'false',
                   'marker_map': str(map_file)}
    unrecorded = lab_nodes(plan, tmp_path / 'mission.yaml', None, None)
    assert [node.name for node in unrecorded] == ['tracker', 'lab_tracker']
    assert dict(unrecorded[0].parameters)['listeners'] == 2


names = st.from_regex(ROBOT_NAME, fullmatch=True).filter(lambda n: len(n) < 40)


@given(st.lists(names, min_size=1, max_size=8, unique=True))
def test_distinct_names_of_the_swarms_size_parse_back_in_order(robots):
    assert parse_robot_names(','.join(robots), len(robots)) == tuple(robots)


@given(st.lists(names, min_size=1, max_size=8, unique=True), st.data())
def test_a_name_given_twice_or_a_wrong_count_is_refused(robots, data):
    twice = robots + [data.draw(st.sampled_from(robots))]
    with pytest.raises(DeployError, match='named more than once'):
        parse_robot_names(','.join(twice), len(twice))
    with pytest.raises(DeployError, match='robots named, but'):
        parse_robot_names(','.join(robots), len(robots) + 1)
