"""Check our simulator against the ARGoS3 reference scores of six control softwares (issue 5).

Run: `ros2_ws/enter python experiments/fidelity.py [--seeds 1-30] [--jobs 1] [--out FILE]`, or
`... --windows 10` for the window study below.

For each case of `tests/data/argos-fidelity-public.json` (ARGoS3 scores on seeds
1-30; read the .md beside it), the case's control software runs on the case's mission and
module profile through the batch path `episode` uses (`run_episodes`), on 30 seeds of ours.
A case passes when a two-sided Wilcoxon rank-sum test does not tell the two samples apart at
95 % and the medians are within 0.05 (aggregation) or max(1, 10 % of the ARGoS median)
(foraging). The Markdown table is printed and written to `experiments/results/fidelity.md`.

One set of 30 seeds can fail by chance: a faithful simulator fails each case's test on about
5 % of seed sets. `--windows K` runs our seeds 1 .. 30 K and judges each of the K consecutive
sets of 30 seeds on its own, and all of them pooled (more power against a real difference);
the table goes to `experiments/results/fidelity-windows.md`.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import json
from pathlib import Path
import sys
from typing import Sequence

import numpy as np
from scipy.stats import ranksums

from maple_design.cli.seed_ranges import parse_seed_ranges
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.process_pool import run_episodes
from maple_design.episodes.spec import EpisodeSpec

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / 'tests' / 'data' / 'argos-fidelity-public.json'
RESULTS = ROOT / 'experiments' / 'results' / 'fidelity.md'
WINDOW_RESULTS = ROOT / 'experiments' / 'results' / 'fidelity-windows.md'
SIGNIFICANCE = 0.05
"""A p-value below this tells the two distributions apart (the 95 % test)."""
AGGREGATION_MEDIAN_TOLERANCE = 0.05
FORAGING_MEDIAN_TOLERANCE = 1.0
FORAGING_MEDIAN_FRACTION = 0.10
CONFIG_FLAGS = {'fsm': '--fsm-config', 'bt': '--bt-config'}
"""The AutoMoDe flag in front of a case's `config`, by the case's `kind`."""


@dataclass(frozen=True)
class FidelityCase:
    """One reference case: a control software on a mission, with its ARGoS3 scores.

    Attributes:
        name: the case's name in the reference file.
        mission: our mission name.
        profile: the module profile matching the reference branch.
        software: the AutoMoDe string (flag and configuration).
        argos_scores: the 30 ARGoS3 scores.
    """

    name: str
    mission: str
    profile: str
    software: str
    argos_scores: tuple[float, ...]


@dataclass(frozen=True)
class CaseResult:
    """Our scores on one case and the verdict of the comparison.

    Attributes:
        case: the reference case.
        scores: our scores, one per seed.
        p_value: of the two-sided Wilcoxon rank-sum test.
        tolerance: the largest allowed difference of medians.
    """

    case: FidelityCase
    scores: tuple[float, ...]
    p_value: float
    tolerance: float

    @property
    def argos_median(self) -> float:
        """Median of the ARGoS3 scores."""
        return float(np.median(self.case.argos_scores))

    @property
    def median(self) -> float:
        """Median of our scores."""
        return float(np.median(self.scores))

    @property
    def passed(self) -> bool:
        """True when the test does not tell the samples apart and the medians are close."""
        close = abs(self.median - self.argos_median) <= self.tolerance + 1e-9
        return self.p_value >= SIGNIFICANCE and close

    @property
    def verdict(self) -> str:
        """'pass' or 'FAIL', as the tables print it."""
        return 'pass' if self.passed else 'FAIL'


def load_cases(path: Path = REFERENCE) -> list[FidelityCase]:
    """Return the cases of the reference file, in file order.

    Raises:
        OSError: if the file cannot be read.
        KeyError: on a case without a known `kind` or a required field.
    """
    cases = []
    for entry in json.loads(path.read_text()):
        software = f'{CONFIG_FLAGS[entry["kind"]]} {entry["config"]}'
        cases.append(FidelityCase(entry['name'], entry['mission'], entry['profile'], software,
                                  tuple(float(score) for score in entry['scores'])))
    return cases


def median_tolerance(case: FidelityCase) -> float:
    """Return the allowed difference of medians: 0.05 (aggregation), max(1, 10 %) (foraging)."""
    objective = cached_mission(case.mission).objective.name
    if objective == 'foraging':
        reference = float(np.median(case.argos_scores))
        return max(FORAGING_MEDIAN_TOLERANCE, FORAGING_MEDIAN_FRACTION * reference)
    return AGGREGATION_MEDIAN_TOLERANCE


def compare(case: FidelityCase, scores: Sequence[float]) -> CaseResult:
    """Compare our `scores` on `case` with the ARGoS3 ones (rank-sum test and medians)."""
    p_value = float(ranksums(scores, case.argos_scores).pvalue)
    return CaseResult(case, tuple(float(s) for s in scores), p_value, median_tolerance(case))


def run_case(case: FidelityCase, seeds: Sequence[int], jobs: int = 1,
             batch_size: int = 16) -> CaseResult:
    """Run `case` on `seeds` through the batch path of `episode` and compare with ARGoS3."""
    specs = [EpisodeSpec(case.mission, seed, case.software, case.profile) for seed in seeds]
    results = run_episodes(specs, jobs=jobs, batch_size=batch_size)
    return compare(case, [result.score for result in results])


def markdown_table(results: Sequence[CaseResult]) -> str:
    """Return the results as a Markdown table (case, both medians, p-value, verdict)."""
    lines = ['| case | mission | profile | ARGoS median | ours median | tolerance | p-value '
             '| result |', '|---|---|---|---:|---:|---:|---:|---|']
    for result in results:
        lines.append(f'| {result.case.name} | {result.case.mission} | {result.case.profile} '
                     f'| {result.argos_median:g} | {result.median:g} | {result.tolerance:g} '
                     f'| {result.p_value:.3f} | {result.verdict} |')
    return '\n'.join(lines)


def window_row(pooled: CaseResult) -> str:
    """Return one case's line of the window study: failing windows, and the pooled comparison.

    `pooled` holds ours on seeds 1 .. n, cut here into windows as long as the reference.
    """
    case, scores, size = pooled.case, pooled.scores, len(pooled.case.argos_scores)
    windows = [compare(case, scores[start:start + size])
               for start in range(0, len(scores) - size + 1, size)]
    failing = [f'{w * size + 1}-{(w + 1) * size}'
               for w, result in enumerate(windows) if not result.passed]
    lowest = min(result.p_value for result in windows)
    listed = ', '.join(failing) or '-'
    return (f'| {case.name} | {pooled.argos_median:g} | {pooled.median:g} '
            f'| {pooled.p_value:.3f} | {pooled.verdict} | {len(failing)} of {len(windows)} '
            f'| {lowest:.3f} | {listed} |')


def window_study(cases: Sequence[FidelityCase], windows: int, jobs: int) -> str:
    """Run every case on seeds 1 .. 30 `windows` and return the study's Markdown."""
    lines = [f'Fidelity to ARGoS3 by windows of 30 seeds (reference seeds 1-30; ours 1-'
             f'{30 * windows} in {windows} windows; two-sided Wilcoxon rank-sum at 95 %)', '',
             '| case | ARGoS median | ours median (pooled) | pooled p | pooled '
             '| windows failing | lowest window p | failing windows |',
             '|---|---:|---:|---:|---|---|---:|---|']
    for case in cases:
        seeds = range(1, len(case.argos_scores) * windows + 1)
        result = run_case(case, seeds, jobs)
        lines.append(window_row(result))
        print(lines[-1], file=sys.stderr)
    return '\n'.join(lines)


def parse_arguments(argv: Sequence[str]) -> argparse.Namespace:
    """The command line of the fidelity check."""
    commands = argparse.ArgumentParser(description=__doc__,
                                       formatter_class=argparse.RawDescriptionHelpFormatter)
    commands.add_argument('--seeds', default='1-30', help='our seeds (default 1-30)')
    commands.add_argument('--jobs', type=int, default=1, help='worker processes')
    commands.add_argument('--cases', nargs='*', help='only these case names')
    commands.add_argument('--windows', type=int, help='the window study: this many sets of 30 '
                          'seeds (seeds 1 .. 30 K), each judged on its own, and pooled')
    commands.add_argument('--out', type=Path, help='Markdown file to write (default '
                          'experiments/results/fidelity.md, or fidelity-windows.md)')
    return commands.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> int:
    """Run every case, print the table, write it; exit status 1 when a case fails."""
    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    seeds = parse_seed_ranges(args.seeds)
    cases = [case for case in load_cases() if not args.cases or case.name in args.cases]
    if args.windows:
        text = window_study(cases, args.windows, args.jobs)
        print(text)
        (args.out or WINDOW_RESULTS).write_text(text + '\n')
        return 0
    results = []
    for case in cases:
        results.append(run_case(case, seeds, args.jobs))
        print(f'{case.name}: ours {sorted(results[-1].scores)}', file=sys.stderr)
    table = markdown_table(results)
    header = (f'Fidelity to ARGoS3 (reference seeds 1-30, ours {args.seeds}; two-sided '
              f'Wilcoxon rank-sum at 95 %)\n\n')
    print(header + table)
    out = args.out or RESULTS
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(header + table + '\n')
    return 0 if all(result.passed for result in results) else 1


if __name__ == '__main__':
    sys.exit(main())
