"""The Markdown report of a study: what ran, the boxes, and every paper comparison tested.

The report is a pure function of the plan and the journals' scores (no time, no paths of
this machine), so an interrupted and resumed study writes the same report as an uninterrupted
one. The comparisons are the paper's (`claims`), each tested with `rank_sum_test`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import json
from pathlib import Path
from types import MappingProxyType

import numpy as np

from maple_design.studies.claims import Claim, DUMMY, paper_claims, REFERENCE_PIPELINE, Side
from maple_design.studies.figures import FIGURE_NUMBERS, save_figure, study_figure
from maple_design.studies.plans import SIMULATION, StudyPlan
from maple_design.studies.results import side_of, StudyResults
from maple_design.studies.statistics import (
    CONFIDENCE,
    Outcome,
    rank_sum_test,
    RankSumTest,
    smallest_p_value,
)
from maple_design.studies.units import study_units
from maple_design.studies.verification import Check, verification_lines

REPORT_FILE = 'report.md'
RESULTS_FILE = 'results.json'
STUDY_TITLES = MappingProxyType({1: 'performance in simulation and pseudo-reality',
                2: 'performance versus design budget',
                3: 'Maple and its variants'})


@dataclass(frozen=True)
class TestedClaim:
    """A paper comparison and what our data say.

    Attributes:
        claim: the comparison.
        test: the rank-sum test of A against B.
    """

    claim: Claim
    test: RankSumTest

    @property
    def testable(self) -> bool:
        """Whether the boxes have designs enough for the test to ever find a difference."""
        return smallest_p_value(self.test.size_a, self.test.size_b) < 1 - CONFIDENCE

    @property
    def agrees(self) -> bool:
        """Whether the test can tell and gives the paper's outcome."""
        return self.testable and self.test.outcome is self.claim.expected

    @property
    def verdict(self) -> str:
        """What our data say of the claim: reproduced, not reproduced, or not testable yet.

        'not reproduced' names the reference pipeline's result where it is known; 'not
        testable yet' means too few designs are recorded for any outcome to mean anything.
        """
        if not self.testable:
            return (f'not testable yet: {self.test.size_a} against {self.test.size_b} points '
                    'can never give p < 0.05')
        if self.agrees:
            return 'reproduced'
        known = REFERENCE_PIPELINE.get(self.claim.key())
        return 'not reproduced' + (f' ({known})' if known else '')


def untested_reason(results: StudyResults, claim: Claim) -> str:
    """Why `claim` is not tested: a box this scale does not run, or one not recorded yet."""
    planned = planned_sides(results.plan)
    absent = [side for side in (claim.a, claim.b) if not results.box(side)]
    if any(side not in planned for side in absent):
        return 'not testable at this scale: ' + ', '.join(
            f'{side.label()} is not run' for side in absent if side not in planned)
    return 'not testable yet: ' + ', '.join(f'{side.label()} has no recorded design'
                                            for side in absent)


def planned_sides(plan: StudyPlan) -> set[Side]:
    """Return every box `plan` runs (skipped cells excluded)."""
    return {side_of(d, env) for d in (*plan.dummies, *plan.designs) if not d.skipped
            for env in ((SIMULATION,) if d.method == DUMMY else plan.environments)}


def tested_claims(results: StudyResults) -> tuple[list[TestedClaim], list[Claim]]:
    """Return the claims whose two boxes exist, tested, and those the study did not run."""
    tested, missing = [], []
    missions = set(results.plan.missions)
    for claim in paper_claims(results.plan.study):
        if claim.a.mission not in missions:
            continue
        a, b = results.box(claim.a), results.box(claim.b)
        if not a or not b:
            missing.append(claim)
            continue
        tested.append(TestedClaim(claim, rank_sum_test(a, b)))
    return tested, missing


def _plan_section(plan: StudyPlan) -> list[str]:
    settings = plan.settings
    budgets = ', '.join(f'{run:g} (paper {paper:g})' for paper, run in plan.budgets)
    how = ('every assessment run of its designs (pooled)' if settings.pooled
           else 'one point per design (the mean of its assessment runs)')
    lines = [f'- scale: `{plan.scale.value}`; missions: {", ".join(plan.missions)}',
             f'- methods: {", ".join(plan.methods)}; design budgets: {budgets} runs',
             f'- designs per cell: {len(plan.designs) // max(len(_cells(plan)), 1)}; '
             f'seeds from 1; dummy budget {settings.dummy_budget} runs',
             f'- assessment: {settings.assessment_runs} fresh run(s) per design and '
             f'environment (seeds 2**31 + k, common to all designs); a box holds {how}',
             f'- simulation runs planned: {plan.runs()}']
    if settings.mission_duration_s is not None or settings.mission_robots is not None:
        lines.append(f'- missions scaled down: {settings.mission_duration_s:g} s, '
                     f'{settings.mission_robots} robots')
    skipped = sorted({(d.method, d.budget, d.skipped) for d in plan.designs if d.skipped})
    lines += [f'- **not run**: {method} at {budget} runs: {reason}'
              for method, budget, reason in skipped]
    return lines


def _cells(plan: StudyPlan) -> set[tuple[str, str, int]]:
    return {(d.method, d.mission, d.budget) for d in plan.designs}


def _box_table(results: StudyResults) -> list[str]:
    runs = dict(results.plan.budgets) | {None: results.plan.settings.dummy_budget}
    lines = ['| box | mission | budget run | n | median | mean | q1 | q3 |',
             '|---|---|---|---|---|---|---|---|']
    for side, scores in results.boxes:
        q1, median, q3 = np.percentile(scores, [25, 50, 75])
        lines.append(f'| {side.label()} | {side.mission} | {runs[side.paper_budget]} | '
                     f'{len(scores)} | {median:.4g} | {np.mean(scores):.4g} | {q1:.4g} | '
                     f'{q3:.4g} |')
    return lines


def _outcome_text(outcome: Outcome) -> str:
    return {Outcome.BETTER: 'better', Outcome.WORSE: 'worse',
            Outcome.NO_DIFFERENCE: 'no difference'}[outcome]


def _claim_table(tested: list[TestedClaim]) -> list[str]:
    lines = ['| mission | A | B | paper: A vs B | ours: A vs B | p | verdict | where |',
             '|---|---|---|---|---|---|---|---|']
    for item in tested:
        claim, test = item.claim, item.test
        lines.append(f'| {claim.a.mission} | {claim.a.label()} | {claim.b.label()} | '
                     f'{_outcome_text(claim.expected)} | {_outcome_text(test.outcome)} | '
                     f'{test.p_value:.3g} | {_bold_unless(item.agrees, item.verdict)} | '
                     f'{claim.source} |')
    return lines


def _bold_unless(agrees: bool, verdict: str) -> str:
    return verdict if agrees or verdict.startswith('not testable') else f'**{verdict}**'


def _completeness(results: StudyResults) -> list[str]:
    recorded, planned = results.designs
    if not results.incomplete:
        return [f'All {planned} designs of the plan are recorded.']
    return [f'**{recorded} of {planned} designs** are recorded: the study is incomplete, and '
            'every box and test below stands on the designs recorded so far.']


def study_report(results: StudyResults, checks: Sequence[Check] = ()) -> str:
    """Return the Markdown report of a study's results and of the checks of its records."""
    plan = results.plan
    tested, missing = tested_claims(results)
    agreeing = sum(item.agrees for item in tested)
    testable = sum(item.testable for item in tested)
    stem = figure_stem(plan)
    units = {unit.key.name for unit in study_units(plan)}
    lines = [f'# Study {plan.study}: {STUDY_TITLES[plan.study]}', '', *_completeness(results),
             '',
             f"Reproduces the paper's Study {plan.study} (Fig. {FIGURE_NUMBERS[plan.study]}). "
             'Every comparison the paper states is tested with a two-sided Wilcoxon rank-sum '
             'test at 95 % ("better" / "worse": p < 0.05, in the direction of the rank sums).',
             '', '## Plan', '', *_plan_section(plan), '',
             f'![Study {plan.study}]({stem}.png) ([SVG]({stem}.svg)); dotted line: the '
             "dummy's median in simulation.", '', '## Boxes', '', *_box_table(results), '',
             "## The paper's comparisons", '',
             f"{agreeing} of {testable} testable comparisons reproduce the paper's "
             f"({len(tested)} have both boxes). Boxes are named by the paper's budgets; the "
             'plan above maps them to the runs used.', '',
             *_claim_table(tested)]
    if missing:
        lines += ['', '| mission | A | B | paper: A vs B | verdict | where |',
                  '|---|---|---|---|---|---|']
        lines += [f'| {c.a.mission} | {c.a.label()} | {c.b.label()} | '
                  f'{_outcome_text(c.expected)} | {untested_reason(results, c)} | {c.source} |'
                  for c in missing]
    lines += ['', '## Records checked on other commits', '', *verification_lines(checks, units)]
    if results.incomplete:
        lines += ['', 'Not recorded yet: ' + ', '.join(results.incomplete) + '.']
    return '\n'.join(lines) + '\n'


def figure_stem(plan: StudyPlan) -> str:
    """Return the figures' file stem: study<k>-fig<n>."""
    return f'study{plan.study}-fig{FIGURE_NUMBERS[plan.study]}'


def results_document(results: StudyResults) -> dict[str, object]:
    """Return the boxes and the tested comparisons as a JSON-ready document."""
    tested, missing = tested_claims(results)
    return {
        'study': results.plan.study, 'scale': results.plan.scale.value,
        'boxes': [{'box': side.label(), 'mission': side.mission, 'method': side.method,
                   'paper_budget': side.paper_budget, 'environment': side.environment,
                   'scores': list(scores)} for side, scores in results.boxes],
        'comparisons': [{'mission': t.claim.a.mission, 'a': t.claim.a.label(),
                         'b': t.claim.b.label(), 'paper': t.claim.expected.value,
                         'ours': t.test.outcome.value, 'p_value': t.test.p_value,
                         'u_statistic': t.test.u_statistic, 'verdict': t.verdict,
                         'source': t.claim.source}
                        for t in tested],
        'not_tested': [{'mission': c.a.mission, 'a': c.a.label(), 'b': c.b.label(),
                        'paper': c.expected.value, 'verdict': untested_reason(results, c),
                        'source': c.source} for c in missing],
        'designs': {'recorded': results.designs[0], 'planned': results.designs[1]},
        'incomplete': list(results.incomplete)}


def write_study_outputs(results: StudyResults, folder: Path,
                        checks: Sequence[Check] = ()) -> list[Path]:
    """Write report.md, results.json and the PNG and SVG figures into `folder`."""
    figure = study_figure(results)
    png, svg = save_figure(figure, folder, figure_stem(results.plan))
    report, document = folder / REPORT_FILE, folder / RESULTS_FILE
    report.write_text(study_report(results, checks))
    document.write_text(json.dumps(results_document(results), indent=2) + '\n')
    return [report, document, png, svg]


OVERVIEW_BEGIN = '<!-- claims table: written by `study 1 2 3 --report`, do not edit -->'
OVERVIEW_END = '<!-- end of the claims table -->'


def claims_overview(documents: Mapping[int, Mapping[str, object]],
                    reports: Mapping[int, str]) -> list[str]:
    """Return one Markdown table of every claim of the studies' results documents.

    `reports` maps a study to the link of its report.
    """
    lines = ['| study | mission | A | B | paper: A vs B | ours | p | verdict |',
             '|---|---|---|---|---|---|---|---|']
    for study in sorted(documents):
        document, link = documents[study], reports[study]
        designs = document['designs']
        label = f'[{study}]({link}) ({designs["recorded"]} of {designs["planned"]} designs)'
        for row in document['comparisons']:
            lines.append(f'| {label} | {row["mission"]} | {row["a"]} | {row["b"]} | '
                         f'{row["paper"]} | {row["ours"]} | {row["p_value"]:.3g} | '
                         f'{row["verdict"]} |')
        for row in document['not_tested']:
            lines.append(f'| {label} | {row["mission"]} | {row["a"]} | {row["b"]} | '
                         f'{row["paper"]} | | | {row["verdict"]} |')
    return lines


def replace_overview(text: str, table: Sequence[str]) -> str | None:
    """Return `text` with the lines between the overview's markers replaced by `table`.

    None if `text` has no such markers (in this order).
    """
    begin, end = text.find(OVERVIEW_BEGIN), text.find(OVERVIEW_END)
    if begin < 0 or end < begin:
        return None
    head, tail = text[:begin + len(OVERVIEW_BEGIN)], text[end:]
    return head + '\n' + '\n'.join(table) + '\n' + tail
