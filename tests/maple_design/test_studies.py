"""Issue 8, the paper's three studies: plans, statistics against scipy, figures with the dummy
line, each study end to end at the tiny scale (consistent with its journals), and a study
killed and resumed writing the same report as an uninterrupted one.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import signal
import sqlite3
import subprocess
import time

import numpy as np
import pytest
from scipy import stats

from maple_design.studies.claims import DUMMY, paper_claims
from maple_design.studies.figures import DUMMY_LINE_ID, study_figure
from maple_design.studies.plans import (
    PAPER_STUDY2_BUDGETS,
    PSEUDO_REALITY,
    Scale,
    SIMULATION,
    study_plan,
)
from maple_design.studies.report import study_report
from maple_design.studies.results import side_of, StudyResults
from maple_design.studies.statistics import Outcome, rank_sum_test
from support.repository import WORKSPACE
from support.ros_processes import ros_environment

ROS2 = str(WORKSPACE / 'bin' / 'ros2')
MISSION = 'aggregation'  # scores vary even in the tiny one-second mission (foraging's are 0)


# --- statistics -------------------------------------------------------------------------------

FIXED_SAMPLES = [
    ([1, 2, 3, 4, 5], [6, 7, 8, 9, 10]),               # exact: p = 2 / 252 (R: 0.007937)
    ([0.3, 0.35, 0.5, 0.45, 0.6, 0.55], [0.1, 0.2, 0.15, 0.3, 0.25]),  # one tie: asymptotic
    ([3.0, 1.0, 4.0, 1.5], [2.0, 6.0, 5.0]),          # exact, no difference
    (list(np.linspace(0, 1, 60)), list(np.linspace(0.2, 1.2, 55))),  # large: asymptotic
]


@pytest.mark.parametrize('a, b', FIXED_SAMPLES)
def test_the_rank_sum_test_is_scipys_mann_whitney_as_r_computes_it(a, b):
    ties = len(set(a) | set(b)) < len(a) + len(b)
    method = 'asymptotic' if ties or len(a) >= 50 or len(b) >= 50 else 'exact'
    expected = stats.mannwhitneyu(a, b, alternative='two-sided', method=method)
    test = rank_sum_test(a, b)
    assert test.p_value == pytest.approx(expected.pvalue, rel=1e-12)
    assert test.u_statistic == expected.statistic
    assert (test.size_a, test.size_b) == (len(a), len(b))


def test_the_textbook_case_is_significant_in_the_right_direction():
    worse = rank_sum_test([1, 2, 3, 4, 5], [6, 7, 8, 9, 10])
    assert worse.p_value == pytest.approx(2 / 252)
    assert worse.outcome is Outcome.WORSE
    assert rank_sum_test([6, 7, 8, 9, 10], [1, 2, 3, 4, 5]).outcome is Outcome.BETTER
    assert rank_sum_test([3.0, 1.0, 4.0, 1.5], [2.0, 6.0, 5.0]).outcome is Outcome.NO_DIFFERENCE


def test_equal_or_empty_samples_show_no_difference():
    assert rank_sum_test([0.0] * 5, [0.0] * 4).outcome is Outcome.NO_DIFFERENCE
    assert rank_sum_test([], [1.0]).p_value == 1.0


def test_two_designs_a_side_can_never_be_significant():
    assert rank_sum_test([9, 10], [1, 2]).p_value == pytest.approx(1 / 3)


# --- plans and claims -------------------------------------------------------------------------

def test_the_paper_scale_runs_the_papers_numbers():
    one, two, three = (study_plan(k, Scale.PAPER) for k in (1, 2, 3))
    assert len(one.designs) == 3 * 2 * 10 and {d.budget for d in one.designs} == {50000}
    assert one.environments == (SIMULATION, PSEUDO_REALITY)
    assert len(two.designs) == 2 * 2 * 6 * 20
    assert sorted({d.budget for d in two.designs}) == list(PAPER_STUDY2_BUDGETS)
    assert len(three.designs) == 6 * 2 * 20 and {d.budget for d in three.designs} == {50000}
    assert {d.budget for d in one.dummies} == {1000}


def test_budgets_below_irace_minimum_are_kept_as_skipped_cells_with_the_reason():
    skipped = {(d.method, d.budget) for d in study_plan(2, Scale.PAPER).designs if d.skipped}
    assert skipped == {('chocolate', 500), ('chocolate', 1000), ('maple', 500)}
    reasons = {d.skipped for d in study_plan(2, Scale.PAPER).designs if d.skipped}
    assert all('below the minimum' in reason for reason in reasons)


@pytest.mark.parametrize('study', [1, 2, 3])
def test_every_claim_compares_boxes_of_the_paper_scale_plan(study):
    plan = study_plan(study, Scale.PAPER)
    boxes = {side_of(d, env) for d in (*plan.designs, *plan.dummies) for env in plan.environments}
    claims = paper_claims(study)
    assert claims
    for claim in claims:
        assert claim.a in boxes and claim.b in boxes, claim


# --- figures and report from fixed data -------------------------------------------------------

def fixed_results(study: int) -> StudyResults:
    """Boxes of a tiny plan filled with fixed scores (no simulation)."""
    plan = study_plan(study, Scale.TINY, ('foraging', 'aggregation'))
    generator = np.random.default_rng(8)
    boxes = {}
    for design in (*plan.dummies, *plan.designs):
        environments = (SIMULATION,) if design.method == DUMMY else plan.environments
        for environment in environments:
            boxes[side_of(design, environment)] = tuple(generator.uniform(0, 1, 6).round(3))
    return StudyResults(plan, tuple(boxes.items()), ())


@pytest.mark.parametrize('study', [1, 2, 3])
def test_every_panel_carries_the_dummy_median_as_a_dotted_line(study):
    results = fixed_results(study)
    figure = study_figure(results)
    for axes, mission in zip(figure.axes, results.plan.missions, strict=True):
        lines = [line for line in axes.get_lines() if line.get_gid() == DUMMY_LINE_ID]
        assert len(lines) == 1
        assert lines[0].get_linestyle() == ':'
        assert set(lines[0].get_ydata()) == {results.dummy_median(mission)}
        assert len(axes.patches) > 0  # the boxes


def test_study_one_draws_a_simulation_and_a_pseudo_reality_box_per_method():
    figure = study_figure(fixed_results(1))
    faces = [patch.get_facecolor() for patch in figure.axes[0].patches]
    assert len(faces) == 2 * 3 and faces[0] != faces[1] and faces[0] == faces[2]


def test_the_report_tables_every_claim_of_the_missions_run():
    results = fixed_results(3)
    report = study_report(results)
    claims = paper_claims(3)
    assert report.count('| Study 3, ') == len(claims)
    assert f'of {len(claims)} tested comparisons agree' in report


# --- end to end, tiny scale -------------------------------------------------------------------

def study_command(study: int, out: Path) -> list[str]:
    return [ROS2, 'run', 'maple_design', 'study', str(study), '--scale', 'tiny', '--missions',
            MISSION, '--out', str(out)]


def run_study(study: int, out: Path) -> Path:
    result = subprocess.run(study_command(study, out), env=ros_environment(),
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    return out


@pytest.fixture(scope='module')
def studies(tmp_path_factory) -> dict[int, Path]:
    root = tmp_path_factory.mktemp('studies')
    return {study: run_study(study, root / f'study{study}') for study in (1, 2, 3)}


def post_evaluation_rows(journal: Path) -> list[float]:
    with sqlite3.connect(journal) as db:
        return [row[0] for row in db.execute(
            'SELECT score FROM evaluations WHERE candidate = -1 ORDER BY task')]


def journal_boxes(study: int, folder: Path) -> dict[str, list[float]]:
    """Every box recomputed from the journals (tiny pools the assessment runs)."""
    plan = study_plan(study, Scale.TINY, (MISSION,))
    boxes: dict[str, list[float]] = {}
    for design in (*plan.dummies, *plan.designs):
        run = folder / 'designs' / design.folder_name
        environments = (SIMULATION,) if design.method == DUMMY else plan.environments
        for environment in environments:
            journal = run / ('journal.sqlite' if environment == SIMULATION else
                             f'{PSEUDO_REALITY}/journal.sqlite')
            boxes.setdefault(side_of(design, environment).label(), []).extend(
                post_evaluation_rows(journal))
    return boxes


@pytest.mark.slow
@pytest.mark.parametrize('study', [1, 2, 3])
def test_a_tiny_study_writes_report_figures_and_statistics_consistent_with_its_journals(
        studies, study):
    folder = studies[study]
    document = json.loads((folder / 'results.json').read_text())
    boxes = {box['box']: box['scores'] for box in document['boxes']}
    assert boxes == journal_boxes(study, folder)
    for comparison in document['comparisons']:
        a, b = boxes[comparison['a']], boxes[comparison['b']]
        assert comparison['p_value'] == rank_sum_test(a, b).p_value
        assert comparison['ours'] == rank_sum_test(a, b).outcome.value
    report = (folder / 'report.md').read_text()
    assert report.count(f'| {MISSION} | ') == len(boxes) + len(document['comparisons'])
    figures = {path.suffix: path for path in folder.glob('study*-fig*.*')}
    assert figures['.png'].read_bytes()[:4] == b'\x89PNG'
    assert DUMMY_LINE_ID in figures['.svg'].read_text()
    assert not document['incomplete']


def journaled_count(folder: Path) -> int:
    total = 0
    for journal in folder.glob('designs/*/journal.sqlite'):
        try:
            with sqlite3.connect(journal) as db:
                total += db.execute('SELECT COUNT(*) FROM evaluations').fetchone()[0]
        except sqlite3.OperationalError:
            pass
    return total


@pytest.mark.slow
def test_a_study_killed_and_resumed_writes_the_same_report(studies, tmp_path):
    out = tmp_path / 'killed'
    process = subprocess.Popen(study_command(2, out), env=ros_environment(),
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and process.poll() is None:
        if journaled_count(out) >= 2000:  # the dummy done, the first design part-way
            os.kill(process.pid, signal.SIGKILL)
            break
        time.sleep(0.05)
    process.wait()
    assert process.returncode == -signal.SIGKILL, 'the study was killed mid-way'
    resumed = subprocess.run([ROS2, 'run', 'maple_design', 'study', '--resume', str(out)],
                             env=ros_environment(), capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    for name in ('report.md', 'results.json', 'study2-fig5.svg'):
        assert (out / name).read_text() == (studies[2] / name).read_text(), name


# --- command line -----------------------------------------------------------------------------

def one_line_error(capsys, argv: list[str]) -> str:
    from maple_design.cli.study import main
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize('argv, message', [
    (['4'], "unknown study '4'"),
    (['1', '--scale', 'huge'], "unknown scale 'huge'"),
    (['2', '--missions', 'atlantis'], "unknown mission 'atlantis'"),
    ([], 'say which study to run'),
    (['1', '--batch-size', '0'], '--batch-size must be in [1, 4096], got 0'),
])
def test_bad_requests_are_one_line_and_create_nothing(capsys, tmp_path, argv, message):
    out = tmp_path / 'study'
    assert message in one_line_error(capsys, [*argv, '--out', str(out)])
    assert not out.exists()


def test_an_existing_study_folder_is_never_overwritten(capsys, tmp_path):
    (tmp_path / 'study.json').write_text('{}')
    error = one_line_error(capsys, ['1', '--scale', 'tiny', '--out', str(tmp_path)])
    assert 'already exists and is not empty (resume it with --resume)' in error


def test_resuming_a_folder_that_is_no_study_is_named(capsys, tmp_path):
    assert 'is not a study folder' in one_line_error(capsys, ['--resume', str(tmp_path)])
