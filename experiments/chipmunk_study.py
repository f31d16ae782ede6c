"""The Chipmunk settings study (issue 23, item 3): which solver settings keep the scores, faster?

Run: `ros2_ws/enter python experiments/chipmunk_study.py [--seeds 1-100] [--jobs 1]
[--settings NAME ...] [--out experiments/results/chipmunk.md]`.

The cases are the public ARGoS3 cases of `tests/data/argos-fidelity-public.json` (turned into
software strings as `experiments/fidelity.py` does); the two dummies of SPEC section 4 are
its first two cases. Each setting of `GRID` (solver iterations, the spatial hash against
Chipmunk's bounding-box tree, the collision slop) plays every case on the same seeds through
the batch path `episode` uses, at the design default of 2 sub-steps. Each case's score
distribution is compared with the one of the reference's settings at the same 2 sub-steps by
a two-sided Wilcoxon rank-sum test; the p-values of a setting's cases are Holm-corrected, and
the setting is told apart from the reference's when any corrected p-value is below 0.05.

Throughput is measured side by side in this process: each setting steps one batch of the two
dummies (half foraging, half aggregation), `ROUNDS` times in rotating order, timed in process
CPU time (per core); a setting's rate is the median of its rounds. One more round times the
pymunk stepping within it (`maple_sim.physics.native.drive`: the velocity write, Chipmunk's
sub-steps and the read, one compiled call per batch step). The timing noise is the spread of the
reference's own rounds (largest less smallest, over the median), and never less than
`RATE_NOISE`. The study picks the fastest setting not told apart: the reference's settings
stay unless a setting not told apart is faster than them by more than the noise; among such
settings, those within the noise of the fastest tie, and the earliest in `GRID` (the closest
to the reference) wins. The Markdown report, with the study's own wall time, is printed and
written to `--out`.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
import sys
import time

import _bench_path  # noqa: F401 (puts bench/ on the path for bench_physics_share)
from bench_physics_share import RecordedPhysics
from fidelity import FidelityCase, load_cases  # experiments/ is this script's folder
import numpy as np
from scipy.stats import ranksums

from maple_design.cli.seed_ranges import parse_seed_ranges
from maple_design.design.run_folder import DESIGN_SUBSTEPS
from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.process_pool import run_episodes
from maple_design.episodes.spec import EpisodeSpec
from maple_sim.physics.chipmunk import ChipmunkSettings, REFERENCE_CHIPMUNK
from maple_sim.physics.epuck import EPUCK_RADIUS_M

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / 'experiments' / 'results' / 'chipmunk.md'
SIGNIFICANCE = 0.05
"""A Holm-corrected p-value below this tells a setting's scores apart (the 95 % test)."""
THROUGHPUT_EPISODES = 32
ROUNDS = 5
RATE_NOISE = 0.05
"""Throughputs closer than this fraction are never told apart (this machine is shared)."""
ROBOT_DIAMETER_M = 2 * EPUCK_RADIUS_M


@dataclass(frozen=True)
class Setting:
    """One point of the grid: a name for the tables and the Chipmunk settings it plays."""

    name: str
    chipmunk: ChipmunkSettings


GRID = (
    Setting('reference', REFERENCE_CHIPMUNK),
    Setting('iterations 5', ChipmunkSettings(iterations=5)),
    Setting('iterations 3', ChipmunkSettings(iterations=3)),
    Setting('iterations 2', ChipmunkSettings(iterations=2)),
    Setting('spatial hash', ChipmunkSettings(spatial_hash_cell_m=ROBOT_DIAMETER_M)),
    Setting('slop 0.01 m', ChipmunkSettings(collision_slop_m=0.01)),
    Setting('slop 0.2 m', ChipmunkSettings(collision_slop_m=0.2)),
)
"""The settings studied, the reference's first; a tie of throughputs goes to the earlier."""


def holm(p_values: Sequence[float]) -> list[float]:
    """Return Holm's step-down adjusted p-values, in the order given.

    The i-th smallest of m p-values is multiplied by m - i (i from 0), capped at 1, and made no
    smaller than the adjusted value before it, so the family-wise error rate stays at the
    level each adjusted value is compared with.
    """
    order = np.argsort(p_values, kind='stable')
    adjusted = np.empty(len(p_values))
    running = 0.0
    for rank, index in enumerate(order):
        running = max(running, min(1.0, (len(p_values) - rank) * float(p_values[index])))
        adjusted[index] = running
    return adjusted.tolist()


def setting_scores(setting: Setting, cases: Sequence[FidelityCase], seeds: Sequence[int],
                   jobs: int) -> list[np.ndarray]:
    """Return, per case, the scores on `seeds` at the design sub-steps with `setting`.

    All cases go to the pool at once, so cases sharing a mission and profile share batches.
    """
    specs = [EpisodeSpec(case.mission, seed, case.software, case.profile, DESIGN_SUBSTEPS,
                         setting.chipmunk) for case in cases for seed in seeds]
    scores = np.array([result.score for result in run_episodes(specs, jobs=jobs)])
    return list(scores.reshape(len(cases), len(seeds)))


def throughput_specs(cases: Sequence[FidelityCase], chipmunk: ChipmunkSettings
                     ) -> list[EpisodeSpec]:
    """Return the timed batch: the two dummies (the first two cases), half the batch each."""
    dummies = cases[:2]
    return [EpisodeSpec(dummies[k % 2].mission, 10_000 + k, dummies[k % 2].software,
                        dummies[k % 2].profile, DESIGN_SUBSTEPS, chipmunk)
            for k in range(THROUGHPUT_EPISODES)]


def throughputs(settings: Sequence[Setting], cases: Sequence[FidelityCase]
                ) -> tuple[dict[str, list[float]], dict[str, float]]:
    """Return each setting's episodes per CPU second by round, and its pymunk s per episode.

    A warm-up batch compiles the kernels first; the rounds rotate the settings' order, so no
    setting is always timed first or last.
    """
    run_batch(throughput_specs(cases, REFERENCE_CHIPMUNK)[:2])  # compile, fill caches
    rounds: dict[str, list[float]] = {setting.name: [] for setting in settings}
    for round_index in range(ROUNDS):
        shift = round_index % len(settings)
        for setting in [*settings[shift:], *settings[:shift]]:
            specs = throughput_specs(cases, setting.chipmunk)
            start = time.process_time()
            run_batch(specs)
            rounds[setting.name].append(len(specs) / (time.process_time() - start))
    pymunk = {}
    for setting in settings:
        specs = throughput_specs(cases, setting.chipmunk)
        with RecordedPhysics() as physics:
            run_batch(specs)
        pymunk[setting.name] = physics.seconds / len(specs)
    return rounds, pymunk


def timing_noise(reference_rounds: Sequence[float]) -> float:
    """Return the relative spread of the reference's rounds, never less than `RATE_NOISE`."""
    spread = (max(reference_rounds) - min(reference_rounds)) / float(np.median(reference_rounds))
    return max(RATE_NOISE, spread)


def chosen_setting(acceptable: Sequence[str], rates: dict[str, float], noise: float) -> str:
    """Return the setting the study picks among the acceptable ones (in GRID order).

    The reference's (the first), unless acceptable settings are faster than it by more than
    `noise`; then the earliest of those within `noise` of the fastest of them.
    """
    reference = GRID[0].name
    faster = [name for name in acceptable
              if rates[name] > (1 + noise) * rates[reference]]
    if not faster:
        return reference
    fastest = max(rates[name] for name in faster)
    return next(name for name in faster if rates[name] >= (1 - noise) * fastest)


def _score_row(setting: Setting, case: FidelityCase, scores: np.ndarray, p_value: float,
               adjusted: float) -> str:
    q1, median, q3 = np.percentile(scores, [25, 50, 75])
    verdict = 'reference' if setting.name == GRID[0].name else (
        'same' if adjusted >= SIGNIFICANCE else 'DIFFERENT')
    return (f'| {setting.name} | {case.name} | {np.mean(scores):.3g} | {median:.3g} | '
            f'{q1:.3g} | {q3:.3g} | {p_value:.3f} | {adjusted:.3f} | {verdict} |')


def study_report(settings: Sequence[Setting], seeds: Sequence[int], jobs: int) -> str:
    """Run the study and return its Markdown report, the verdict included."""
    started = time.monotonic()
    cases = load_cases()
    rounds, pymunk = throughputs(settings, cases)
    rates = {name: float(np.median(values)) for name, values in rounds.items()}
    noise = timing_noise(rounds[settings[0].name])
    reference = setting_scores(settings[0], cases, seeds, jobs)
    score_lines, summary, acceptable = [], [], []
    for setting in settings:
        scores = reference if setting is settings[0] else setting_scores(
            setting, cases, seeds, jobs)
        p_values = [1.0 if setting is settings[0] else float(ranksums(own, ref).pvalue)
                    for own, ref in zip(scores, reference, strict=True)]
        adjusted = holm(p_values)
        for case, own, p_value, corrected in zip(cases, scores, p_values, adjusted,
                                                 strict=True):
            score_lines.append(_score_row(setting, case, own, p_value, corrected))
        same = min(adjusted) >= SIGNIFICANCE
        if same:
            acceptable.append(setting.name)
        print(f'{setting.name}: smallest Holm p {min(adjusted):.3f}', file=sys.stderr)
        share = pymunk[setting.name] * rates[setting.name]
        summary.append(
            f'| {setting.name} | {setting.chipmunk.label()} | {min(adjusted):.3f} | '
            f'{"reference" if setting is settings[0] else ("same" if same else "DIFFERENT")} '
            f'| {rates[setting.name]:.2f} ({min(rounds[setting.name]):.2f}-'
            f'{max(rounds[setting.name]):.2f}) '
            f'| {rates[setting.name] / rates[settings[0].name]:.3f} '
            f'| {pymunk[setting.name]:.4f} | {share:.0%} |')
    chosen = chosen_setting(acceptable, rates, noise)
    minutes = (time.monotonic() - started) / 60
    return '\n'.join(_report_lines(settings, seeds, summary, score_lines, chosen, rates,
                                   noise, minutes, jobs)) + '\n'


def _report_lines(settings: Sequence[Setting], seeds: Sequence[int], summary: list[str],
                  score_lines: list[str], chosen: str, rates: dict[str, float],
                  noise: float, minutes: float, jobs: int) -> list[str]:
    reference = settings[0].name
    if chosen == reference:
        verdict = (f"Verdict: the reference's settings ({settings[0].chipmunk.label()}) stay "
                   'the design default: no setting the test does not tell apart is faster than '
                   f'them by more than the timing noise ({noise:.1%}).')
    else:
        picked = next(setting for setting in settings if setting.name == chosen)
        verdict = (f'Verdict: {chosen} ({picked.chipmunk.label()}) is the fastest setting the '
                   f"test does not tell apart from the reference's, "
                   f'{rates[chosen] / rates[reference]:.3f}x their throughput (timing noise '
                   f'{noise:.1%}).')
    return [
        f'Chipmunk settings study on seeds {seeds[0]}-{seeds[-1]} ({len(seeds)} episodes per '
        f'case and setting), all at the design default of {DESIGN_SUBSTEPS} sub-steps, against '
        f"the reference's settings at the same {DESIGN_SUBSTEPS} sub-steps; two-sided "
        'Wilcoxon rank-sum test per case, Holm-corrected over the cases of each setting, at '
        f'95 %. Throughput in episodes/s/core: process CPU time of one batch of '
        f'{THROUGHPUT_EPISODES} dummy episodes (half foraging, half aggregation), median '
        f'(and range) of {ROUNDS} rounds side by side; pymunk is the CPU time of the '
        'stepping (`maple_sim.physics.native.drive`) per episode in one more round, and its '
        'share of the episode.', '',
        '| setting | Chipmunk | smallest Holm p | vs reference | ep/s/core | x reference '
        '| pymunk s/ep | pymunk share |',
        '|---|---|---:|---|---:|---:|---:|---:|', *summary, '', verdict,
        f'Study wall time: {minutes:.1f} min (--jobs {jobs}).', '',
        '| setting | case | mean | median | q1 | q3 | p-value | Holm p | verdict |',
        '|---|---|---:|---:|---:|---:|---:|---:|---|', *score_lines]


def main(argv: list[str] | None = None) -> int:
    """Run the study, print its report and write it to `--out`."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seeds', default='1-100')
    parser.add_argument('--jobs', type=int, default=1)
    parser.add_argument('--settings', nargs='+', choices=[setting.name for setting in GRID],
                        help='only these settings of the grid (the reference always runs)')
    parser.add_argument('--out', type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    wanted = set(args.settings or [setting.name for setting in GRID]) | {GRID[0].name}
    settings = [setting for setting in GRID if setting.name in wanted]
    report = study_report(settings, parse_seed_ranges(args.seeds), args.jobs)
    print(report, end='')
    args.out.write_text(report)
    return 0


if __name__ == '__main__':
    sys.exit(main())
