"""Issue 8, the paper's three studies: plans, statistics against scipy, figures with the dummy
line, each study end to end at the tiny scale (consistent with its journals), and a study
killed and resumed writing the same report as an uninterrupted one.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import shutil
import signal
import sqlite3
import subprocess
import time

import numpy as np
import pytest
from scipy import stats

from maple_design.cli import study
from maple_design.design.design_run import check_design_budget
from maple_design.design.journal import Journal
from maple_design.methods.methods import method_by_name
from maple_design.race.budget import BudgetError
from maple_design.studies.claims import DUMMY, paper_claims, Side
from maple_design.studies.figures import DUMMY_LINE_ID, study_figure
from maple_design.studies.plans import (
    budget_fit,
    PAPER_STUDY2_BUDGETS,
    PSEUDO_REALITY,
    Scale,
    SIMULATION,
    study_plan,
)
from maple_design.studies.records import journal_digest
from maple_design.studies.report import (
    claims_overview,
    OVERVIEW_BEGIN,
    OVERVIEW_END,
    replace_overview,
    results_document,
    study_report,
)
from maple_design.studies.results import side_of, StudyResults
from maple_design.studies.statistics import Outcome, rank_sum_test, smallest_p_value
from maple_design.studies.units import (
    campaign_units,
    study_units,
    unit_config,
    unit_folder,
    UnitKey,
)
from support.process_tree import alive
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


def test_the_reference_scale_runs_five_designs_a_cell_at_the_budgets_it_names():
    one, two, three = (study_plan(k, Scale.REFERENCE) for k in (1, 2, 3))
    assert len(one.designs) == 3 * 2 * 5 and {d.budget for d in one.designs} == {5000}
    assert sorted({d.budget for d in two.designs}) == [1000, 5000, 10000]
    assert len(three.designs) == 6 * 2 * 5
    assert one.settings.assessment_runs == 20 and not one.settings.pooled
    assert {d.budget for d in one.dummies} == {1000}


def test_budgets_below_irace_minimum_race_with_the_most_iterations_the_budget_allows():
    fewer = {(d.method, d.budget, d.iterations) for d in study_plan(2, Scale.PAPER).designs
             if d.iterations is not None}
    assert fewer == {('chocolate', 500, 5), ('chocolate', 1000, 7), ('maple', 500, 5)}
    assert not any(d.skipped for d in study_plan(2, Scale.PAPER).designs)
    for method, budget, iterations in fewer:
        check_design_budget(method_by_name(method, 'maximise'), budget, iterations)
        with pytest.raises(BudgetError):
            check_design_budget(method_by_name(method, 'maximise'), budget, iterations + 1)


def test_no_iteration_count_fits_a_budget_too_small_and_the_plan_says_why():
    iterations, problem = budget_fit('chocolate', 'foraging', 40)
    assert iterations is None and 'below the minimum' in problem


def test_studies_share_their_common_units_once():
    plans = [study_plan(k, Scale.REFERENCE) for k in (1, 2, 3)]
    units = campaign_units(plans)
    assert len(units) == len({unit.key for unit in units}) == 122
    assert [unit.key.method for unit in units[:2]] == ['dummy', 'dummy']
    seeds = [unit.key.seed for unit in units[2:]]
    assert seeds == sorted(seeds), 'seed by seed, so a cut-short study is even across cells'
    shared = UnitKey('maple', 'foraging', 5000, 1)
    assert all(shared in {u.key for u in study_units(plan)} for plan in plans)


def test_every_designed_unit_is_assessed_in_both_environments_whichever_study_lists_it():
    for k in (1, 2, 3):
        plan = study_plan(k, Scale.REFERENCE)
        for unit in study_units(plan):
            expected = ({SIMULATION: 100} if unit.key.method == DUMMY else
                        {SIMULATION: 20, PSEUDO_REALITY: 20})
            assert dict(unit.assessment) == expected, unit.key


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
    assert f'of {len(claims)} testable comparisons reproduce' in report


def reference_study2_results(drop: Side | None = None) -> StudyResults:
    """Study 2 at the reference scale with fixed boxes: Chocolate 1k better than Maple 1k."""
    plan = study_plan(2, Scale.REFERENCE)
    boxes = {}
    for design in (*plan.dummies, *plan.designs):
        side = side_of(design, SIMULATION)
        high = side.method == 'chocolate' and side.paper_budget == 1000
        boxes[side] = tuple(np.linspace(0.6, 0.7, 5) if high else np.linspace(0.1, 0.5, 5))
    boxes.pop(drop, None)
    return StudyResults(plan, tuple(boxes.items()), ())


def test_a_claim_not_reproduced_says_what_the_reference_pipeline_gives_there():
    report = study_report(reference_study2_results())
    row = next(line for line in report.splitlines()
               if line.startswith('| aggregation | maple 1k | chocolate 1k |'))
    assert '| better | worse |' in row and '**not reproduced (irace 3.5 with ARGoS3' in row
    assert 'Chocolate at a median of 0.50 and Maple at 0.40' in row


def test_an_untested_claim_says_whether_the_scale_or_the_records_lack_its_box():
    report = study_report(reference_study2_results(drop=Side('maple', 'aggregation', 10000)))
    lines = report.splitlines()
    scale = next(line for line in lines if line.startswith('| aggregation | maple 50k |'))
    assert 'not testable at this scale: maple 50k is not run' in scale
    missing = next(line for line in lines if line.startswith('| aggregation | maple 10k |'))
    assert 'not testable yet: maple 10k has no recorded design' in missing


# --- end to end, tiny scale -------------------------------------------------------------------

def executable(name: str) -> list[str]:
    """The command of a maple_design executable itself, as `ros2 run` starts it.

    A signal must reach the command itself: `ros2 run` forwards SIGINT and SIGTERM, but a
    SIGKILL would only end `ros2 run` and leave its child running.
    """
    return [str(WORKSPACE / 'install' / 'lib' / 'maple_design' / name)]


def study_command(studies: list[int], records: Path, work: Path, *options: str,
                  program: tuple[str, ...] = (ROS2, 'run', 'maple_design', 'study')
                  ) -> list[str]:
    return [*program, *map(str, studies), '--scale', 'tiny', '--missions', MISSION, '--jobs',
            '2', '--records', str(records), '--work', str(work), *options]


def run_command(command: list[str], expected: int = 0) -> subprocess.CompletedProcess:
    result = subprocess.run(command, env=ros_environment(), capture_output=True, text=True,
                            timeout=900)
    assert result.returncode == expected, result.stderr[-3000:]
    return result


@pytest.fixture(scope='module')
def campaign(tmp_path_factory) -> Path:
    """The three tiny studies designed together, and each one's report from the records."""
    root = tmp_path_factory.mktemp('campaign')
    run_command(study_command([1, 2, 3], root / 'records', root / 'work'))
    run_command(study_command([1, 2, 3], root / 'records', root / 'work', '--report', '--out',
                              str(root / 'out')))
    return root


def post_evaluation_rows(journal: Path) -> list[float]:
    with sqlite3.connect(journal) as db:
        return [row[0] for row in db.execute(
            'SELECT score FROM evaluations WHERE candidate = -1 ORDER BY task')]


def journal_boxes(k: int, work: Path) -> dict[str, list[float]]:
    """Every box recomputed from the journals (tiny pools the assessment runs)."""
    plan = study_plan(k, Scale.TINY, (MISSION,))
    boxes: dict[str, list[float]] = {}
    for design in (*plan.dummies, *plan.designs):
        run = unit_folder(work, UnitKey(design.method, design.mission, design.budget,
                                        design.seed))
        environments = (SIMULATION,) if design.method == DUMMY else plan.environments
        for environment in environments:
            journal = run / ('journal.sqlite' if environment == SIMULATION else
                             f'{PSEUDO_REALITY}/journal.sqlite')
            boxes.setdefault(side_of(design, environment).label(), []).extend(
                post_evaluation_rows(journal))
    return boxes


@pytest.mark.slow
@pytest.mark.parametrize('k', [1, 2, 3])
def test_a_tiny_study_reports_from_its_records_what_its_journals_hold(campaign, k):
    folder = campaign / 'out' / f'study{k}'
    document = json.loads((folder / 'results.json').read_text())
    boxes = {box['box']: box['scores'] for box in document['boxes']}
    assert boxes == journal_boxes(k, campaign / 'work')
    for comparison in document['comparisons']:
        a, b = boxes[comparison['a']], boxes[comparison['b']]
        assert comparison['p_value'] == rank_sum_test(a, b).p_value
        assert comparison['ours'] == rank_sum_test(a, b).outcome.value
    report = (folder / 'report.md').read_text()
    assert report.count(f'| {MISSION} | ') == len(boxes) + len(document['comparisons']) + len(
        document['not_tested'])
    figures = {path.suffix: path for path in folder.glob('study*-fig*.*')}
    assert figures['.png'].read_bytes()[:4] == b'\x89PNG'
    assert DUMMY_LINE_ID in figures['.svg'].read_text()
    planned = len(study_units(study_plan(k, Scale.TINY, (MISSION,))))
    assert document['designs'] == {'recorded': planned, 'planned': planned}
    assert not document['incomplete'] and f'All {planned} designs' in report


@pytest.mark.slow
def test_the_status_counts_every_unit_of_the_studies_once(campaign):
    status = run_command(study_command([1, 2, 3], campaign / 'records', campaign / 'work',
                                       '--status')).stdout
    units = campaign_units([study_plan(k, Scale.TINY, (MISSION,)) for k in (1, 2, 3)])
    assert f'together: {len(units)} of {len(units)} units recorded' in status
    assert 'runs: ' in status and ', 0 left' in status


@pytest.mark.slow
def test_a_unit_designed_in_a_study_journals_what_race_alone_journals(campaign, tmp_path):
    plan = study_plan(3, Scale.TINY, (MISSION,))
    unit = next(u for u in study_units(plan) if u.key.method == 'maple-sp')
    config = unit_config(plan, campaign / 'work', unit, SIMULATION)
    run_command([ROS2, 'run', 'maple_design', 'race', '--method', config.method, '--mission',
                 config.mission, '--budget', str(config.budget), '--seed', str(config.seed),
                 '--post-eval', str(config.post_eval), '--record', '0', '--out',
                 str(tmp_path / 'alone')])
    journals = [Journal(folder / 'journal.sqlite', config.identity())
                for folder in (unit_folder(campaign / 'work', unit.key), tmp_path / 'alone')]
    in_study, alone = (journal_digest({SIMULATION: journal}) for journal in journals)
    assert in_study == alone and alone[1] >= unit.key.budget


def session_processes(session: int) -> list[int]:
    """Every live process of the session `session`."""
    found = []
    for entry in Path('/proc').iterdir():
        if entry.name.isdigit():
            try:
                if os.getsid(int(entry.name)) == session and alive(int(entry.name)):
                    found.append(int(entry.name))
            except (ProcessLookupError, PermissionError):
                continue
    return found


def journaled_count(work: Path) -> int:
    total = 0
    for journal in work.glob('**/journal.sqlite'):
        try:
            with sqlite3.connect(journal) as db:
                total += db.execute('SELECT COUNT(*) FROM evaluations').fetchone()[0]
        except sqlite3.OperationalError:
            pass
    return total


def kill_mid_way(command: list[str], work: Path, signal_number: int) -> None:
    """Start `command`, send it `signal_number` once journals hold 1500 rows; no process stays."""
    process = subprocess.Popen(command, env=ros_environment(), stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and process.poll() is None:
        if journaled_count(work) >= 1500:  # the dummy done, designs part-way
            os.kill(process.pid, signal_number)
            break
        time.sleep(0.05)
    process.wait(timeout=60)
    assert process.returncode != 0, 'the study was stopped mid-way'
    ends = time.monotonic() + 5
    while session_processes(process.pid) and time.monotonic() < ends:
        time.sleep(0.1)
    assert not session_processes(process.pid), 'no worker outlives the study'


@pytest.mark.slow
@pytest.mark.parametrize('signal_number', [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_a_study_stopped_by_any_signal_leaves_no_process_and_resumes_to_the_same_report(
        campaign, tmp_path, signal_number):
    records, work = tmp_path / 'records', tmp_path / 'work'
    kill_mid_way(study_command([2], records, work, program=tuple(executable('study'))), work,
                 signal_number)
    run_command(study_command([2], records, work))
    run_command(study_command([2], records, work, '--report', '--out', str(tmp_path / 'out')))
    for name in ('report.md', 'results.json', 'study2-fig5.svg'):
        assert (tmp_path / 'out' / name).read_text() == \
            (campaign / 'out' / 'study2' / name).read_text(), name


@pytest.mark.slow
@pytest.mark.parametrize('signal_number', [signal.SIGKILL, signal.SIGTERM])
def test_a_race_killed_leaves_no_worker_behind(tmp_path, signal_number):
    plan = study_plan(3, Scale.TINY, (MISSION,))
    mission = unit_config(plan, tmp_path, study_units(plan)[1], SIMULATION).mission
    command = [*executable('race'), '--method', 'maple', '--mission', mission, '--budget', '5000',
               '--jobs', '2', '--out', str(tmp_path / 'run')]
    kill_mid_way(command, tmp_path, signal_number)


@pytest.mark.slow
def test_verify_re_runs_recorded_units_and_names_the_ones_that_differ(campaign, tmp_path):
    records = tmp_path / 'records'
    shutil.copytree(campaign / 'records', records)
    result = run_command(study_command([3], records, tmp_path / 'work', '--verify', '2'))
    assert 'all match their records' in result.stdout
    checks = json.loads((tmp_path / 'verification.json').read_text())
    assert len(checks) == 1 and len(checks[0]['units']) == 2 and not checks[0]['mismatched']
    for path in records.glob('*.json'):
        document = json.loads(path.read_text())
        document['assessment']['simulation']['scores'][0] += 1
        path.write_text(json.dumps(document))
    failed = run_command(study_command([3], records, tmp_path / 'work', '--verify', '1'), 1)
    assert 'differ from their records' in failed.stderr and '(assessment)' in failed.stderr
    run_command(study_command([3], records, tmp_path / 'work', '--report', '--out',
                              str(tmp_path / 'out')))
    report = (tmp_path / 'out' / 'report.md').read_text()
    assert '## Records checked on other commits' in report and '| 2 | none |' in report
    assert failed.stderr.split(': ')[-1].split(' (')[0] in report  # the differing unit


# --- command line -----------------------------------------------------------------------------

def one_line_error(capsys, argv: list[str]) -> str:
    assert study.main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize('argv, message', [
    (['4'], "unknown study '4'"),
    (['1', '--scale', 'huge'], "unknown scale 'huge'"),
    (['2', '--missions', 'atlantis'], "unknown mission 'atlantis'"),
    ([], 'say which study to run'),
    (['1', '--batch-size', '0'], '--batch-size must be in [1, 4096], got 0'),
    (['1', '--for', 'tomorrow'], 'expected a duration such as 150m'),
    (['1', '--for', '31d'], 'expected a duration'),
    (['1', '--for', '0s'], 'must be more than 0 s'),
    (['1', '--scale', 'paper'], 'the paper scale is for --dry-run'),
    (['1', '--at-once', '0'], '--at-once must be in'),
])
def test_bad_requests_are_one_line_and_create_nothing(capsys, tmp_path, argv, message):
    records, work = tmp_path / 'records', tmp_path / 'work'
    error = one_line_error(capsys, [*argv, '--records', str(records), '--work', str(work)])
    assert message in error
    assert not records.exists() and not work.exists()


@pytest.mark.parametrize('text, seconds', [('90s', 90), ('150m', 9000), ('2h30m', 9000),
                                           ('1h', 3600), ('1h0m5s', 3605)])
def test_durations_read_as_hours_minutes_and_seconds(text, seconds):
    assert study.parse_duration(text) == seconds



def test_the_overview_tables_every_claim_and_replaces_only_its_section():
    document = results_document(reference_study2_results(drop=Side('maple', 'foraging', 1000)))
    table = claims_overview({2: document}, {2: 'results/study2/report.md'})
    assert len(table) == 2 + len(paper_claims(2))
    assert all(row.startswith('| [2](results/study2/report.md) (') for row in table[2:])
    text = f'intro\n{OVERVIEW_BEGIN}\nold row\n{OVERVIEW_END}\nafter\n'
    replaced = replace_overview(text, table)
    assert 'old row' not in replaced and replaced.startswith('intro\n')
    assert replaced.endswith(f'{OVERVIEW_END}\nafter\n') and table[-1] in replaced
    assert replace_overview('no markers\n', table) is None


@pytest.mark.slow
def test_the_report_is_the_same_bytes_for_the_same_records(campaign, tmp_path):
    run_command(study_command([1, 2, 3], campaign / 'records', campaign / 'work', '--report',
                              '--out', str(tmp_path)))
    for k in (1, 2, 3):
        written = sorted(path.name for path in (tmp_path / f'study{k}').iterdir())
        assert len(written) == 4, written
        for name in written:
            assert (tmp_path / f'study{k}' / name).read_bytes() == \
                (campaign / 'out' / f'study{k}' / name).read_bytes(), name


@pytest.mark.parametrize('a, b', [(1, 1), (1, 5), (2, 2), (3, 4), (4, 4), (5, 5)])
def test_the_smallest_p_is_that_of_samples_apart(a, b):
    apart = rank_sum_test(list(range(10, 10 + a)), list(range(b)))
    assert smallest_p_value(a, b) == pytest.approx(apart.p_value)


def test_a_comparison_too_small_to_ever_differ_is_not_testable_yet_whatever_its_outcome():
    plan = study_plan(2, Scale.REFERENCE)
    one_design = {side_of(d, SIMULATION): (0.9 if d.method == 'maple' else 0.1,)
                  for d in plan.designs}
    dummies = {side_of(d, SIMULATION): (0.1, 0.2, 0.3, 0.4, 0.5) for d in plan.dummies}
    report = study_report(StudyResults(plan, tuple((one_design | dummies).items()), ()))
    rows = [line for line in report.splitlines() if line.startswith('| aggregation | maple ')]
    assert rows and all('not testable' in row for row in rows)
    assert any('not testable yet: 1 against 5 points can never give p < 0.05' in row
               for row in rows)
    assert '0 of 0 testable comparisons' in report
