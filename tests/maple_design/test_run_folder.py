"""A run folder's configuration: what a journal must share, and folders older than an option."""

from __future__ import annotations

from dataclasses import asdict
import json

import pytest

from maple_design.design.run_folder import (
    check_run_config,
    create_run_folder,
    DESIGN_SUBSTEPS,
    read_run_config,
    RunConfig,
    RunConfigError,
    RunFolderError,
)


def test_a_new_run_trains_at_the_design_sub_steps_and_its_journal_says_so(tmp_path):
    config = read_run_config(create_run_folder(tmp_path / 'run', RunConfig('maple', 'foraging',
                                                                           5000, 1)))
    assert config.substeps == DESIGN_SUBSTEPS
    assert config.identity()['substeps'] == str(DESIGN_SUBSTEPS)
    assert RunConfig('maple', 'foraging', 5000, 1, substeps=10).identity() != config.identity()


def test_a_folder_written_before_the_sub_step_option_reads_as_the_reference_ten(tmp_path):
    folder = tmp_path / 'old'
    folder.mkdir()
    written = asdict(RunConfig('maple', 'foraging', 5000, 1))
    del written['substeps']
    (folder / 'config.json').write_text(json.dumps(written))
    config = read_run_config(folder)
    assert config.substeps == 10
    assert 'substeps' not in config.identity()  # as its journal recorded it


def test_the_iterations_and_digits_options_are_recorded_and_named_in_the_identity(tmp_path):
    config = RunConfig('chocolate', 'aggregation', 1000, 1, iterations=7, digits=4)
    assert read_run_config(create_run_folder(tmp_path / 'run', config)) == config
    identity = config.identity()
    assert identity['iterations'] == '7' and identity['digits'] == '4'


def test_a_folder_written_before_the_iterations_and_digits_options_reads_as_the_defaults(
        tmp_path):
    folder = tmp_path / 'old'
    folder.mkdir()
    written = asdict(RunConfig('maple', 'foraging', 5000, 1))
    del written['iterations'], written['digits']
    (folder / 'config.json').write_text(json.dumps(written))
    config = read_run_config(folder)
    assert config.iterations is None and config.digits == 2
    assert 'iterations' not in config.identity() and 'digits' not in config.identity()


@pytest.mark.parametrize('edit, message', [
    ({'budget': '2000'}, "budget must be an integer in \\[1, 1000000\\], got '2000'"),
    ({'post_eval': -1}, r'post_eval must be an integer in \[0, 10000\], got -1'),
    ({'post_eval': 10**9}, r'post_eval must be an integer in \[0, 10000\]'),
    ({'seed': True}, 'seed must be an integer'),
    ({'profile': 'nope'}, 'profile must be one of automode'),
    ({'iterations': 0}, r'iterations must be an integer in \[1, 1000\]'),
    ({'colour': 'red'}, "unknown field 'colour'"),
])
def test_an_edited_config_is_checked_like_the_command_line_issue_24(tmp_path, edit, message):
    written = {**asdict(RunConfig('maple', 'foraging', 5000, 1)), **edit}
    (tmp_path / 'config.json').write_text(json.dumps(written))
    with pytest.raises(RunFolderError, match=f'{tmp_path / "config.json"}: {message}'):
        read_run_config(tmp_path)


def test_the_command_line_and_the_file_name_a_field_their_own_way():
    with pytest.raises(RunConfigError, match='--budget must be'):
        check_run_config(RunConfig('maple', 'foraging', 0, 1), lambda name: f'--{name}')
