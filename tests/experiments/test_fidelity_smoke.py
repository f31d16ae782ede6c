"""The fidelity experiment (experiments/fidelity.py) still runs: one reference case on a few
seeds."""

from __future__ import annotations

import pytest

from maple_controller.software.automode_string import parse_software
from support.bench_modules import experiment_module

SEEDS = (1, 2, 3)


@pytest.fixture(scope='module')
def fidelity():
    with experiment_module('fidelity') as module:
        yield module


def test_the_six_reference_cases_load_and_their_software_parses(fidelity):
    cases = fidelity.load_cases()
    assert len(cases) == 6
    for case in cases:
        assert len(case.argos_scores) == 30
        parse_software(case.software)


def test_one_case_runs_through_the_experiments_function_and_is_tabled(fidelity):
    case = next(c for c in fidelity.load_cases() if c.name == 'bt-dummy-aggregation')
    result = fidelity.run_case(case, SEEDS)
    assert len(result.scores) == len(SEEDS)
    assert all(0.0 <= score <= 1.0 for score in result.scores)
    assert 0.0 <= result.p_value <= 1.0 and result.tolerance == 0.05
    row = fidelity.markdown_table([result]).splitlines()[-1]
    assert row.startswith('| bt-dummy-aggregation | aggregation | automode-bt-2018 | 0.4 |')
    assert row.endswith(('| pass |', '| FAIL |'))


def test_the_verdict_needs_both_the_test_and_the_medians(fidelity):
    case = next(c for c in fidelity.load_cases() if c.name == 'chocolate-foraging-1')
    assert fidelity.median_tolerance(case) == pytest.approx(2.75)  # 10 % of 27.5
    assert fidelity.compare(case, case.argos_scores).passed
    shifted = fidelity.compare(case, [score + 3.0 for score in case.argos_scores])
    assert shifted.median - shifted.argos_median == 3.0 and not shifted.passed
    dummy = next(c for c in fidelity.load_cases() if c.name == 'fsm-dummy-foraging')
    assert fidelity.median_tolerance(dummy) == 1.0  # max(1, 10 % of 3.5)


def test_the_window_study_judges_each_set_of_30_seeds_and_the_pool(fidelity):
    case = next(c for c in fidelity.load_cases() if c.name == 'chocolate-foraging-1')
    faithful = list(case.argos_scores)
    shifted = [score + 5.0 for score in case.argos_scores]
    row = fidelity.window_row(fidelity.compare(case, faithful + shifted + faithful))
    cells = [cell.strip() for cell in row.strip('|').split('|')]
    assert cells[0] == 'chocolate-foraging-1' and cells[1] == '27.5'
    assert cells[5] == '1 of 3' and cells[7] == '31-60'
    assert float(cells[6]) < 0.05
