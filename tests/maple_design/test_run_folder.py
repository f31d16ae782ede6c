"""A run folder's configuration: what a journal must share, and folders older than an option."""

from __future__ import annotations

from dataclasses import asdict
import json

from maple_design.design.run_folder import (
    create_run_folder,
    DESIGN_SUBSTEPS,
    read_run_config,
    RunConfig,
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
