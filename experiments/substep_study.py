"""The sub-step study (issue 3): how few physics sub-steps per control step keep the scores?

Run: `ros2_ws/enter python experiments/substep_study.py [--seeds 1-100] [--jobs 2]
[--substeps 1 2 5 10] [--out experiments/results/substeps.md]`.

The two dummy control softwares of SPEC section 4 (the reference's, as in
`tests/data/argos-fidelity-public.json`: foraging = exploration; aggregation =
exploration until black floor, then stop), and Chocolate's example of the fidelity set as a
designed software, play the same seeds at each sub-step count through the batch path
`episode` uses. Each distribution is compared with the one at 10 sub-steps (the reference's)
by a two-sided Wilcoxon rank-sum test at 95 %. Throughput is measured side by side in this
process, one sub-step count after the other, as episodes per second of process CPU time (per
core) on the foraging dummy. The design default is the fastest count whose dummy score
distributions cannot be told apart from 10 sub-steps; the Markdown table is printed and
written to `--out`.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
import sys
import time
from typing import Sequence

import numpy as np
from scipy.stats import ranksums

from maple_design.cli.seed_ranges import parse_seed_ranges
from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.process_pool import run_episodes
from maple_design.episodes.spec import EpisodeSpec

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / 'experiments' / 'results' / 'substeps.md'
REFERENCE_SUBSTEPS = 10
SIGNIFICANCE = 0.05
THROUGHPUT_EPISODES = 16
RATE_NOISE = 0.05
"""Throughputs closer than this fraction are not told apart (this machine is noisy)."""


@dataclass(frozen=True)
class StudyCase:
    """A control software on a mission; `deciding` cases choose the design default."""

    name: str
    mission: str
    software: str
    deciding: bool


CASES = (
    StudyCase('dummy (foraging)', 'foraging', '--fsm-config --nstates 1 --s0 0 --rwm0 50', True),
    StudyCase('dummy (aggregation)', 'aggregation',
              '--fsm-config --nstates 2 --s0 0 --rwm0 50 --n0 1 --n0x0 0 --c0x0 0 --p0x0 1 '
              '--s1 1', True),
    StudyCase('Chocolate example (foraging)', 'foraging',
              '--fsm-config --nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 '
              '--s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57', False),
)


def case_scores(case: StudyCase, substeps: int, seeds: Sequence[int],
                jobs: int) -> np.ndarray:
    """Return the scores of `case` on `seeds` at `substeps` physics sub-steps."""
    specs = [EpisodeSpec(case.mission, seed, case.software, 'automode', substeps)
             for seed in seeds]
    return np.array([result.score for result in run_episodes(specs, jobs=jobs)])


def episodes_per_cpu_second(substeps: int) -> float:
    """Return episodes per second of process CPU time of one batch of the foraging dummy."""
    case = CASES[0]
    specs = [EpisodeSpec(case.mission, 10_000 + k, case.software, 'automode', substeps)
             for k in range(THROUGHPUT_EPISODES)]
    start = time.process_time()
    run_batch(specs)
    return THROUGHPUT_EPISODES / (time.process_time() - start)


def design_default(acceptable: set[int], rates: dict[int, float]) -> int:
    """Return the fastest acceptable sub-step count.

    Counts within the timing noise of the fastest are ties, won by the most sub-steps (the
    closest to the reference).
    """
    fastest = max(rates[count] for count in acceptable)
    return max(count for count in acceptable if rates[count] >= (1 - RATE_NOISE) * fastest)


def _row(case: StudyCase, substeps: int, scores: np.ndarray, reference: np.ndarray,
         rate: float) -> tuple[str, bool]:
    p_value = float(ranksums(scores, reference).pvalue) if substeps != REFERENCE_SUBSTEPS \
        else 1.0
    same = p_value >= SIGNIFICANCE
    verdict = 'reference' if substeps == REFERENCE_SUBSTEPS else (
        'same' if same else 'DIFFERENT')
    q1, median, q3 = np.percentile(scores, [25, 50, 75])
    return (f'| {case.name} | {substeps} | {np.mean(scores):.3g} | {median:.3g} | {q1:.3g} | '
            f'{q3:.3g} | {p_value:.3f} | {verdict} | {rate:.2f} |'), same


def study_table(substep_counts: Sequence[int], seeds: Sequence[int], jobs: int) -> str:
    """Run the study and return its Markdown report, the chosen default included."""
    rates = {count: episodes_per_cpu_second(count) for count in substep_counts}
    lines = [f'Sub-step study on seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} episodes per row); '
             f'p-value of a two-sided Wilcoxon rank-sum test against {REFERENCE_SUBSTEPS} '
             'sub-steps; throughput in episodes/s/core (process CPU time, one batch of '
             f'{THROUGHPUT_EPISODES} foraging-dummy episodes, measured side by side).', '',
             '| software | sub-steps | mean | median | q1 | q3 | p-value | vs 10 | ep/s/core |',
             '|---|---:|---:|---:|---:|---:|---:|---|---:|']
    acceptable = set(substep_counts)
    for case in CASES:
        reference = case_scores(case, REFERENCE_SUBSTEPS, seeds, jobs)
        for count in substep_counts:
            scores = reference if count == REFERENCE_SUBSTEPS else case_scores(
                case, count, seeds, jobs)
            line, same = _row(case, count, scores, reference, rates[count])
            lines.append(line)
            if case.deciding and not same:
                acceptable.discard(count)
    chosen = design_default(acceptable, rates)
    lines += ['', f'Design default: {chosen} sub-steps (the fastest count whose dummy score '
              f'distributions the test does not tell apart from {REFERENCE_SUBSTEPS}; counts '
              f'within {RATE_NOISE:.0%} of the fastest are ties, won by the most sub-steps); '
              f'{rates[chosen] / rates[REFERENCE_SUBSTEPS]:.2f}x the throughput of '
              f'{REFERENCE_SUBSTEPS}.']
    return '\n'.join(lines) + '\n'


def main(argv: list[str] | None = None) -> int:
    """Run the study, print its table and write it to `--out`."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seeds', default='1-100')
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--substeps', type=int, nargs='+', default=[1, 2, 5, 10])
    parser.add_argument('--out', type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    counts = sorted(set(args.substeps) | {REFERENCE_SUBSTEPS})
    table = study_table(counts, parse_seed_ranges(args.seeds), args.jobs)
    print(table, end='')
    args.out.write_text(table)
    return 0


if __name__ == '__main__':
    sys.exit(main())
