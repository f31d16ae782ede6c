"""Hostile mission files: each is one `MissionError` line, fast, echoing no file content."""

from __future__ import annotations

import importlib.resources
import time

import pytest

from maple_sim.arena.mission import load_mission, MissionError

FORAGING = (importlib.resources.files('maple_sim') / 'missions' / 'foraging.yaml').read_text()


def edited(old: str, new: str) -> str:
    assert old in FORAGING
    return FORAGING.replace(old, new)


@pytest.mark.parametrize('name, content, problem', [
    ('long.yaml', edited('duration_s: 120', 'duration_s: 1.0e+308'), 'at most 3600'),
    ('huge.yaml', edited('duration_s: 120', 'duration_s: ' + '9' * 400), 'a finite number'),
    ('billion.yaml', edited('duration_s: 120', 'duration_s: 1000000000'), 'at most 3600'),
    ('sides.yaml', edited('sides: 12', 'sides: 1000000'), 'in 3-64'),
    ('swarm.yaml', edited('count: 20', 'count: 10000'), 'in 1-1000'),
    ('key.yaml', '? [a, b]\n: 1\n', 'found unhashable key'),
    ('deep.yaml', 'arena: ' + '[' * 800 + ']' * 800, 'nested deeper than'),
    ('bomb.yaml', 'a0: &a0 [x]\n' + ''.join(
        f'a{i}: &a{i} [' + ', '.join([f'*a{i - 1}'] * 9) + ']\n' for i in range(1, 10)),
     'aliases are expanded'),
])
def test_hostile_missions_are_refused_in_one_line(tmp_path, name, content, problem):
    path = tmp_path / name
    path.write_text(content)
    started = time.process_time()
    with pytest.raises(MissionError, match=problem) as raised:
        load_mission(path)
    assert time.process_time() - started < 5.0
    assert str(raised.value).startswith(str(path)) and '\n' not in str(raised.value)


@pytest.mark.parametrize('data, problem', [
    (FORAGING.encode('utf-16'), 'UTF-16'),
    (FORAGING.encode('utf-8').replace(b'Carry', b'\xe9\xff'), 'not UTF-8'),
])
def test_missions_in_other_encodings_name_the_encoding(tmp_path, data, problem):
    path = tmp_path / 'encoded.yaml'
    path.write_bytes(data)
    with pytest.raises(MissionError, match=problem):
        load_mission(path)


@pytest.mark.parametrize('device', ['/dev/zero', '/dev/urandom'])
def test_devices_are_not_read(device):
    started = time.process_time()
    with pytest.raises(MissionError, match='not a regular file'):
        load_mission(device)
    assert time.process_time() - started < 1.0


def test_a_file_that_is_not_a_mission_is_not_echoed(tmp_path):
    secret = tmp_path / 'passwd'
    secret.write_text('root:x:0:0:root:/root:/bin/bash\n')
    with pytest.raises(MissionError) as raised:
        load_mission(secret)
    assert 'root' not in str(raised.value).replace(str(tmp_path), '')
    assert 'expected a mapping' in str(raised.value)


def test_missions_within_the_bounds_still_load(tmp_path):
    path = tmp_path / 'big.yaml'
    path.write_text(edited('duration_s: 120', 'duration_s: 3600'))
    assert load_mission(path).duration_s == 3600.0
