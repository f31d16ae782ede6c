"""`episode`: per-seed scores independent of processes and batch size; one-line user errors."""

from __future__ import annotations

import json
import subprocess

import pytest

from maple_design.cli.episode import main
from support.design_runs import shortened_mission
from support.repository import WORKSPACE

CHOCOLATE = ('--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
             '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')  # facts c.3
SEEDS = '1-8'


@pytest.fixture
def short_mission(tmp_path):
    # aggregation as shipped, 5 s long (50 control steps): scores already differ by seed
    return str(shortened_mission(tmp_path, 'aggregation', 5))


def scores(capsys, *options):
    assert main(['--software', CHOCOLATE, '--seeds', SEEDS, '--json', *options]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['seeds'] == list(range(1, 9))
    return result['scores']


def test_one_and_two_processes_give_the_same_per_seed_scores(capsys, short_mission):
    one = scores(capsys, '--mission', short_mission, '--jobs', '1')
    two = scores(capsys, '--mission', short_mission, '--jobs', '2')
    assert one == two
    assert len(set(one)) > 1, 'the seeds differ, so equality is not trivial'


def test_batch_sizes_one_and_eight_give_the_same_per_seed_scores(capsys, short_mission):
    single = scores(capsys, '--mission', short_mission, '--batch-size', '1')
    eight = scores(capsys, '--mission', short_mission, '--batch-size', '8')
    assert single == eight


def test_render_writes_the_first_seeds_picture(capsys, short_mission, tmp_path):
    picture = tmp_path / 'pictures' / 'first.png'
    scores(capsys, '--mission', short_mission, '--render', str(picture))
    assert picture.stat().st_size > 0


def a_file(tmp_path):
    path = tmp_path / 'a-file'
    path.write_text('')
    return path


@pytest.mark.parametrize('options, named', [
    (['--mission', 'no-such-mission'], 'no-such-mission'),
    (['--software', '--fsm-config --nstates 9'], "token 2 '9'"),
    (['--seeds', '1-x'], "'1-x'"),
    (['--seeds', '5-1'], "'5-1'"),
    (['--record', '{file}/records'], 'a-file'),
    (['--render', '{file}/out.png'], 'a-file'),
    (['--render', 'out.jpg'], 'out.jpg'),
    (['--substeps', '0'], '--substeps'),
])
def test_bad_input_is_one_line_naming_it_and_exit_status_2(capsys, tmp_path, short_mission,
                                                           options, named):
    given = {'--mission': short_mission, '--software': CHOCOLATE, '--seeds': '1-2'}
    file = a_file(tmp_path)
    for switch, value in zip(options[::2], options[1::2], strict=True):
        given[switch] = value.format(file=file)
    argv = [word for pair in given.items() for word in pair]
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ''
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('episode: ') and named in lines[0]
    assert 'Traceback' not in captured.err


def test_ros2_run_reports_an_unknown_mission_in_one_line():
    completed = subprocess.run(
        [str(WORKSPACE / 'bin' / 'ros2'), 'run', 'maple_design', 'episode', '--mission',
         'no-such-mission', '--software', CHOCOLATE], capture_output=True, text=True,
        timeout=120, check=False)
    assert completed.returncode == 2
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1 and 'no-such-mission' in lines[0], completed.stderr
    assert completed.stdout.splitlines() == ['[ros2run]: Process exited with failure 2']


@pytest.mark.parametrize('options, said', [
    (['--live-view', '8765'], 'episode: --live-view needs --graph'),
    (['--graph', '--jobs', '2', '--live-view', '8765'], 'episode: --live-view runs one graph'),
    (['--graph', '--live-view', '70000'], 'episode: --live-view must be in [1, 65535], got 70000'),
])  # the parser's own errors begin with its prog, 'ros2 run maple_design episode: '
def test_a_live_view_without_one_graph_at_a_time_or_a_port_is_one_line(capsys, short_mission,
                                                                       options, said):
    argv = ['--mission', short_mission, '--software', CHOCOLATE, '--seeds', '1', *options]
    try:
        code = main(argv)
    except SystemExit as exit_:  # the parser's own one-line usage errors
        code = exit_.code
    assert code == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and said in lines[0], captured.err
