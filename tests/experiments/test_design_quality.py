"""The design-quality experiment (experiments/design_quality.py): its cells are checked
against the methods' minimum budgets, its journal resumes and names a bad line, and its report
tests the first cell against the second one-sidedly."""

from __future__ import annotations

import pytest

from support.bench_modules import experiment_module


@pytest.fixture(scope='module')
def study():
    with experiment_module('design_quality', imports_siblings=True) as module:
        yield module


def designs(study, method, qualities):
    return [study.Design('aggregation', method, 1000, seed, 50, quality, '--bt-config x', 60.0)
            for seed, quality in enumerate(qualities, start=1)]


def test_a_cell_is_a_method_and_a_budget_it_can_run(study):
    assert study.parse_cell('maple:1000', 'aggregation') == study.Cell('maple', 1000)
    with pytest.raises(SystemExit, match='1350'):
        study.parse_cell('chocolate:1000', 'aggregation')
    with pytest.raises(SystemExit, match='METHOD:BUDGET'):
        study.parse_cell('maple', 'aggregation')
    with pytest.raises(SystemExit, match='nosuch'):
        study.parse_cell('nosuch:1000', 'aggregation')


def test_the_journal_gives_back_what_was_appended_and_names_a_bad_line(study, tmp_path):
    path = tmp_path / 'designs.jsonl'
    written = designs(study, 'maple', [0.5, 0.7])
    for design in written:
        study.append_journal(path, design)
    assert list(study.read_journal(path).values()) == written
    with path.open('a') as journal:
        journal.write('{"mission": "aggregation"}\n')
    with pytest.raises(SystemExit, match=r'designs\.jsonl:3'):
        study.read_journal(path)


def test_the_report_tests_whether_the_first_cell_designs_better(study):
    better = {study.Cell('maple', 1000): designs(study, 'maple', [0.8, 0.9, 0.85, 0.95, 0.7]),
              study.Cell('chocolate', 1350): designs(study, 'chocolate',
                                                     [0.3, 0.4, 0.35, 0.5, 0.45])}
    text = study.report('aggregation', better, '1-5', 50)
    assert 'maple designs better' in text
    assert '| maple at 1000 | 5 | 0.85 | 0.8 | 0.9 | 1.0 |' in text
    worse = dict(zip(better, reversed(better.values()), strict=True))
    text = study.report('aggregation', worse, '1-5', 50)
    assert 'not told apart at 95 %. The reverse test' in text
    assert 'chocolate designs better.' in text
