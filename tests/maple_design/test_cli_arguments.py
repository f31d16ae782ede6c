"""Command-line usage errors are one line, and counts are bounded with the bound named."""

from __future__ import annotations

import pytest

from maple_design.cli.arguments import ArgumentParser, check_count, CountError


def test_a_usage_error_is_one_line_with_exit_status_2(capsys):
    parser = ArgumentParser(prog='tool')
    parser.add_argument('--jobs', type=int)
    with pytest.raises(SystemExit) as stop:
        parser.parse_args(['--jobs', 'many'])
    assert stop.value.code == 2
    assert capsys.readouterr().err == ("tool: argument --jobs: invalid int value: 'many' "
                                       '(see --help)\n')


def test_a_count_outside_its_bounds_names_the_option_and_the_bounds():
    assert check_count('--jobs', 4, 1, 8) == 4
    with pytest.raises(CountError, match=r'--jobs must be in \[1, 8\], got 9'):
        check_count('--jobs', 9, 1, 8)
