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
