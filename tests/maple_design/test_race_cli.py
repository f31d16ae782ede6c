"""`race` end to end: a complete run folder, exact resume after SIGKILL, --jobs invariance,
and one-line errors for bad input that leave nothing behind.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import signal
import subprocess
import time

import pytest

from maple_controller.software.automode_string import parse_software
from maple_controller.software.btcpp_xml import from_btcpp_xml
from maple_design.cli.race import main
from maple_design.design.design_run import POST_EVALUATION_CANDIDATE
from maple_design.design.run_folder import DESIGN_SUBSTEPS
from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.spec import EpisodeSpec
from maple_design.race.parameter_file import parse_parameters
from maple_sim.physics.space import DEFAULT_SUBSTEPS
from support import design_runs
from support.design_runs import journal_rows, journaled_count, ROS2, shortened_mission
from support.ros_processes import ros_environment

BUDGET = '800'

pytestmark = pytest.mark.slow


@pytest.fixture(scope='module')
def mission(tmp_path_factory) -> Path:
    """Aggregation shortened to 2 s: a race takes seconds and its scores still differ."""
    return shortened_mission(tmp_path_factory.mktemp('missions'), 'aggregation', 2)


def race_command(mission: Path, out: Path, *extra: str) -> list[str]:
    return design_runs.race_command(mission, out, BUDGET, *extra)


@pytest.fixture(scope='module')
def uninterrupted(mission, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp('runs') / 'whole'
    result = subprocess.run(race_command(mission, out), env=ros_environment(),
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    return out


def test_a_run_folder_holds_everything_a_paper_needs(uninterrupted):
    best = (uninterrupted / 'best' / 'software.txt').read_text().strip()
    tree = parse_software(best)
    assert from_btcpp_xml((uninterrupted / 'best' / 'tree.xml').read_text()) == tree
    assert (uninterrupted / 'best' / 'software.dot').read_text().startswith('digraph')
    assert (uninterrupted / 'best' / 'software.yaml').stat().st_size > 0
    assert parse_parameters((uninterrupted / 'parameters.txt').read_text()).num_variables == 41
    assert (uninterrupted / 'progress.png').read_bytes()[:4] == b'\x89PNG'
    assert 'iteration 1:' in (uninterrupted / 'race.log').read_text()
    post = json.loads((uninterrupted / 'post-evaluation' / 'scores.json').read_text())
    assert post['software'] == best and len(post['scores']) == 4
    assert post['seeds'] == [2**31 + k for k in range(4)]
    assert len(list((uninterrupted / 'post-evaluation').glob('*.mcap'))) == 1
    rows = journal_rows(uninterrupted)
    assert len(rows) == len({(r[0], r[1]) for r in rows}), 'no evaluation is made twice'
    assert sum(1 for r in rows if r[0] >= 0) <= int(BUDGET)


def test_training_plays_the_design_sub_steps_and_the_post_evaluation_the_reference(
        uninterrupted):
    config = json.loads((uninterrupted / 'config.json').read_text())
    assert config['substeps'] == DESIGN_SUBSTEPS < DEFAULT_SUBSTEPS
    rows = journal_rows(uninterrupted)
    training = next(row for row in rows if row[0] >= 0)
    post = next(row for row in rows if row[0] == POST_EVALUATION_CANDIDATE)
    for (_, _, _, seed, _, software, score), substeps in ((training, DESIGN_SUBSTEPS),
                                                          (post, DEFAULT_SUBSTEPS)):
        spec = EpisodeSpec(config['mission'], seed, software, config['profile'], substeps)
        assert run_batch([spec])[0].score == score


@pytest.mark.parametrize('kill_after_rows', [30, 400])
def test_a_run_killed_and_resumed_equals_the_uninterrupted_run(mission, uninterrupted, tmp_path,
                                                               kill_after_rows):
    out = tmp_path / 'killed'
    process = subprocess.Popen(race_command(mission, out), env=ros_environment(),
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and process.poll() is None:
        if journaled_count(out) >= kill_after_rows:
            os.kill(process.pid, signal.SIGKILL)
            break
        time.sleep(0.05)
    process.wait()
    assert process.returncode == -signal.SIGKILL, 'the run was killed mid-way'
    journaled = len(journal_rows(out))
    resumed = subprocess.run([ROS2, 'run', 'maple_design', 'race', '--resume', str(out)],
                             env=ros_environment(), capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert journal_rows(out) == journal_rows(uninterrupted)
    assert journal_rows(out)[:journaled] == journal_rows(uninterrupted)[:journaled]
    for name in ('best/software.txt', 'post-evaluation/scores.json', 'race.log'):
        assert (out / name).read_text() == (uninterrupted / name).read_text(), name


def test_two_jobs_give_the_same_best_and_journal(mission, uninterrupted, tmp_path):
    out = tmp_path / 'two-jobs'
    result = subprocess.run(race_command(mission, out, '--jobs', '2'), env=ros_environment(),
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    assert journal_rows(out) == journal_rows(uninterrupted)
    assert (out / 'best' / 'software.txt').read_text() == \
        (uninterrupted / 'best' / 'software.txt').read_text()


def test_lookahead_changes_the_batches_only(mission, uninterrupted, tmp_path):
    # the uninterrupted run tops small race steps up to one batch (16); this one never does
    out = tmp_path / 'no-lookahead'
    result = subprocess.run(race_command(mission, out, '--lookahead', '0'),
                            env=ros_environment(), capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    assert journal_rows(out) == journal_rows(uninterrupted)
    for name in ('best/software.txt', 'race.log'):
        assert (out / name).read_text() == (uninterrupted / name).read_text(), name


def one_line_error(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize('argv, message', [
    (['--method', 'magic'], "unknown method 'magic'"),
    (['--mission', 'atlantis'], 'atlantis'),
    (['--budget', '100'], 'below the minimum of 728 runs'),
    (['--method', 'evostick', '--budget', '999'], 'below the minimum of 1000 runs'),
    (['--substeps', '0'], '--substeps must be an integer in [1, 100], got 0'),
    (['--lookahead', '-1'], '--lookahead must be in [0, 65536], got -1'),
    (['--jobs', '0'], '--jobs must be in [1, 256], got 0'),
])
def test_bad_requests_are_one_line_and_create_nothing(capsys, tmp_path, argv, message):
    out = tmp_path / 'run'
    assert message in one_line_error(capsys, [*argv, '--out', str(out)])
    assert not out.exists()


def test_an_existing_run_folder_is_never_overwritten(capsys, uninterrupted, mission):
    before = journal_rows(uninterrupted)
    error = one_line_error(capsys, ['--mission', str(mission), '--budget', BUDGET, '--out',
                                    str(uninterrupted)])
    assert 'already exists and is not empty (resume it with --resume)' in error
    assert journal_rows(uninterrupted) == before


def test_a_malformed_parameter_file_is_named_with_line_and_column(capsys, tmp_path, mission):
    bad = tmp_path / 'grammar.txt'
    bad.write_text('NumStates "--nstates " i (1, 4)\nS0 "--s0 " q (0, 1)\n')
    error = one_line_error(capsys, ['--method', 'chocolate', '--mission', str(mission),
                                    '--parameters', str(bad), '--out', str(tmp_path / 'run')])
    assert f'{bad}:2:' in error


def test_a_corrupt_journal_is_refused_on_resume(capsys, tmp_path, uninterrupted):
    copy = tmp_path / 'copy'
    copy.mkdir()
    (copy / 'config.json').write_text((uninterrupted / 'config.json').read_text())
    (copy / 'journal.sqlite').write_bytes(b'garbage' * 1000)
    assert 'not an SQLite journal' in one_line_error(capsys, ['--resume', str(copy)])


def test_resuming_a_folder_that_is_no_run_is_named(capsys, tmp_path):
    assert 'is not a design run folder' in one_line_error(capsys, ['--resume', str(tmp_path)])
