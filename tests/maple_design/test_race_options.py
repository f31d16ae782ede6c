"""Regression for issue 22 (item 7): irace's knobs in `race`, `--iterations` (nbIterations)
and `--digits`, recorded in the run folder and honoured on `--resume`; defaults unchanged."""

from __future__ import annotations

import pytest

from maple_design.cli import race as race_cli
from maple_design.design.design_run import method_for_run, race_settings
from maple_design.design.run_folder import read_run_config, RunConfig
from maple_design.methods.methods import method_by_name
from maple_design.race.budget import BudgetError


def prepared(tmp_path, *options: str) -> RunConfig:
    args = race_cli.parser().parse_args(['--method', 'chocolate', '--mission', 'aggregation',
                                         '--out', str(tmp_path / 'run'), *options])
    config, _ = race_cli.prepare(args)
    return config


def test_chocolate_is_refused_1000_runs_with_irace_s_iteration_count(tmp_path):
    with pytest.raises(BudgetError, match=r'minimum of 1350 runs .* \(fewer --iterations '):
        prepared(tmp_path, '--budget', '1000')
    with pytest.raises(BudgetError, match='minimum of 1120 runs .* space$'):
        prepared(tmp_path, '--budget', '1000', '--iterations', '8')


def test_seven_iterations_let_chocolate_race_on_1000_runs_and_resume_keeps_them(tmp_path):
    config = prepared(tmp_path, '--budget', '1000', '--iterations', '7')
    assert config.iterations == 7
    resumed = read_run_config(tmp_path / 'run')
    assert resumed == config
    assert race_settings(resumed).num_iterations == 7


def test_the_defaults_leave_the_race_settings_and_the_identity_as_before(tmp_path):
    config = prepared(tmp_path, '--budget', '2000')
    assert config.iterations is None and config.digits == 2
    assert race_settings(config).num_iterations is None
    assert set(config.identity()) == {'method', 'mission', 'mission_sha256', 'budget', 'seed',
                                      'profile', 'parameters_sha256', 'substeps'}


def test_digits_round_the_method_s_own_space_and_resume_keeps_them(tmp_path):
    assert prepared(tmp_path, '--budget', '2000', '--digits', '3').digits == 3
    assert method_for_run(read_run_config(tmp_path / 'run')).space.digits == 3


def test_the_help_states_the_digits_default_and_irace_s():
    text = race_cli.parser().format_help()
    assert "(default 2, as AutoMoDe; irace's default is 4)" in ' '.join(text.split())


@pytest.mark.parametrize('options, global_digits, noticed', [
    ([], None, True), (['--digits', '4'], None, False), ([], 4, False),
    (['--digits', '4'], 3, True),  # the file's [global] line wins
])
def test_a_parameter_file_rounding_otherwise_than_irace_says_so_once(tmp_path, monkeypatch,
                                                                     capsys, options,
                                                                     global_digits, noticed):
    grammar = method_by_name('chocolate', 'aggregation').grammar
    if global_digits is not None:
        grammar += f'\n[global]\ndigits = {global_digits}\n'
    parameters = tmp_path / 'parameters.txt'
    parameters.write_text(grammar)
    monkeypatch.setattr(race_cli, 'design', lambda config, folder, args: 'designed')
    code = race_cli.main(['--method', 'chocolate', '--mission', 'aggregation', '--budget', '2000',
                          '--parameters', str(parameters), '--out', str(tmp_path / 'run'),
                          *options])
    assert code == 0
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == int(noticed)
    if noticed:
        assert "irace's default is 4" in lines[0] and str(parameters) in lines[0]
