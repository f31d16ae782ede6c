"""Our Iterated F-race against irace 3.5 itself, on the same problems and budgets (issue 6).

Run: `ros2_ws/enter python experiments/irace_comparison.py [--problems synthetic mission]
[--budgets 1000 5000] [--seeds 1-10] [--method maple] [--mission foraging] [--jobs 2]
[--post-eval 50] [--out experiments/results/irace.md] [--journal FILE.jsonl]`. Needs Debian's
`r-cran-irace` (3.5): `apt-get install r-cran-irace`.

With `--journal`, every design pair is appended to the file (one JSON line) as it ends, and a
pair the file already holds is not run again: an interrupted comparison resumes where it
stopped, and a table can grow seed by seed over several runs. The table is made from the
journal's pairs of the requested problems, budgets and seeds.

irace runs in Rscript (`experiments/irace_race.R`) with a `targetRunnerParallel` that sends
every race step's experiments here over a localhost socket; they are answered by the same
evaluation our race uses, so the two optimisers differ only in how they race and sample:

- `mission`: the method's grammar (the same irace parameter file for both), each experiment an
  episode of the method's software on the mission at the design sub-steps, run by one shared
  pool of `--jobs` processes. Ours is the design run `race` makes (journaled). Each best is
  post-evaluated on the same fresh seeds at the reference's sub-steps; the quality is its mean.
- `synthetic`: a noisy function of mixed parameters (real, integer, categorical, conditional)
  with a known optimum; the quality of a best is its true (noise-free) cost.

For each problem and budget the table gives both optimisers' median quality over the design
seeds, a one-sided Wilcoxon rank-sum test of "ours is worse" (ours is not worse when it cannot
be concluded at 95 %), and the wall-time ratio irace / ours (set-up excluded for ours; irace's
includes starting R, about a second).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass
import hashlib
from pathlib import Path
import shutil
import socket
import subprocess
import sys
import tempfile
import time

import _bench_path  # noqa: F401 (puts bench/ on the path for bench_race_overhead)
from bench_race_overhead import timed_design
from jsonl_journal import append_record, read_records
import numpy as np
from scipy.stats import ranksums

from maple_controller.software.automode_string import format_software
from maple_design.backends.local import LocalBackend
from maple_design.cli.seed_ranges import parse_seed_ranges
from maple_design.design.design_run import post_evaluation_tasks
from maple_design.design.run_folder import DESIGN_SUBSTEPS, RunConfig
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.spec import EpisodeSpec
from maple_design.methods.methods import (
    command_line,
    configuration_from_command_line,
    DesignMethod,
    method_by_name,
)
from maple_design.race.candidates import Candidate, Task
from maple_design.race.iterated_race import iterated_race
from maple_design.race.parameter_file import parse_parameters
from maple_design.race.parameter_space import ParameterSpace
from maple_design.race.settings import Settings

ROOT = Path(__file__).resolve().parents[1]
R_SCRIPT = ROOT / 'experiments' / 'irace_race.R'
RESULTS = ROOT / 'experiments' / 'results' / 'irace.md'
SIGNIFICANCE = 0.05

SYNTHETIC_PARAMETERS = """\
# a noisy function with its optimum at x1 7.3, x2 2.1, n 17, kind b, y 0.4 (true cost 0)
x1    "--x1 "   r (0, 10)
x2    "--x2 "   r (0, 10)
n     "--n "    i (1, 50)
kind  "--kind " c (a, b, c, d)
y     "--y "    r (0, 1)     | kind %in% c("b", "c")
"""
SYNTHETIC_KIND_COST = {'a': 1.0, 'b': 0.0, 'c': 0.5, 'd': 2.0}
SYNTHETIC_NOISE_SD = 0.5

Evaluate = Callable[[Sequence[tuple[int, str]]], list[float]]
"""Costs of (seed, command line) experiments, in order."""


def synthetic_true_cost(text: str) -> float:
    """Return the noise-free cost of a synthetic configuration's command line."""
    words = text.split()
    values = dict(zip(words[::2], words[1::2], strict=True))
    kind = values['--kind']
    cost = ((float(values['--x1']) - 7.3) ** 2 + (float(values['--x2']) - 2.1) ** 2) / 10
    cost += ((int(values['--n']) - 17) / 10) ** 2 + SYNTHETIC_KIND_COST[kind]
    if kind in ('b', 'c'):
        cost += 4 * (float(values['--y']) - 0.4) ** 2
    return cost


def synthetic_cost(seed: int, text: str) -> float:
    """Return the noisy cost: the true cost plus Gaussian noise keyed by (seed, configuration)."""
    key = hashlib.sha256(f'{seed}|{text}'.encode()).digest()
    noise = np.random.default_rng(int.from_bytes(key[:8], 'little')).normal(
        0.0, SYNTHETIC_NOISE_SD)
    return synthetic_true_cost(text) + float(noise)


@dataclass
class MissionProblem:
    """Designing the method's software for a mission: one pool serves both optimisers."""

    method: DesignMethod
    method_name: str
    mission: str
    pool: LocalBackend
    post_eval: int

    @property
    def grammar(self) -> str:
        """The irace parameter file both optimisers search."""
        return self.method.grammar

    def evaluate(self, experiments: Sequence[tuple[int, str]]) -> list[float]:
        """Minus the score of each experiment's episode at the design sub-steps."""
        specs = [EpisodeSpec(self.mission, seed, self._software(text), 'automode',
                             DESIGN_SUBSTEPS) for seed, text in experiments]
        return [-r.score for r in self.pool.run(specs)]

    def _software(self, text: str) -> str:
        configuration = configuration_from_command_line(self.method.space, text)
        return format_software(self.method.software_from_configuration(configuration))

    def ours(self, budget: int, seed: int) -> tuple[str, float]:
        """Design with our race as `race` does; return the best's command line and seconds."""
        config = RunConfig(self.method_name, self.mission, budget, seed, post_eval=0,
                           record_count=0)
        with tempfile.TemporaryDirectory() as folder:
            outcome, journal, seconds = timed_design(config, self.pool, Path(folder))
            journal.close()
        return format_software(outcome.best), seconds

    def quality(self, best: str) -> float:
        """Mean post-evaluation score of a best (software string or irace command line)."""
        ours = best.startswith(('--bt-config', '--fsm-config'))  # irace's: a command line
        software = best if ours else self._software(best)
        specs = [EpisodeSpec(self.mission, task.seed, software, 'automode')
                 for task in post_evaluation_tasks(self.post_eval)]
        return float(np.mean([r.score for r in self.pool.run(specs)]))


@dataclass
class SyntheticProblem:
    """The noisy synthetic function: quality is the true cost of a best (lower is better)."""

    grammar: str = SYNTHETIC_PARAMETERS

    @property
    def space(self) -> ParameterSpace:
        """The synthetic parameter space."""
        return parse_parameters(self.grammar, '<synthetic>')

    def evaluate(self, experiments: Sequence[tuple[int, str]]) -> list[float]:
        """The noisy cost of each experiment."""
        return [synthetic_cost(seed, text) for seed, text in experiments]

    def ours(self, budget: int, seed: int) -> tuple[str, float]:
        """Race the synthetic function with our Iterated F-race."""
        space = self.space

        def evaluate(candidates: Sequence[Candidate], tasks: Sequence[Task]) -> np.ndarray:
            return np.array([[synthetic_cost(task.seed, command_line(space, c.configuration))
                              for task in tasks] for c in candidates])

        start = time.monotonic()
        result = iterated_race(space, Settings(max_experiments=budget), evaluate, seed,
                               num_instances=1)
        return command_line(space, result.best.configuration), time.monotonic() - start

    def quality(self, best: str) -> float:
        """The true cost of the best."""
        return synthetic_true_cost(best)


class IraceHarness:
    """Runs irace 3.5 in Rscript, answering its experiments with `evaluate` over a socket."""

    def __init__(self) -> None:
        """Check that Rscript and irace are installed."""
        if shutil.which('Rscript') is None:
            raise SystemExit('irace_comparison: no Rscript; install irace with '
                             '`apt-get install r-cran-irace`')

    def run(self, grammar: str, budget: int, seed: int, evaluate: Evaluate) -> tuple[str, float]:
        """Return irace's best command line and the wall seconds irace took."""
        with tempfile.TemporaryDirectory() as folder, socket.socket() as server:
            parameters = Path(folder) / 'parameters.txt'
            parameters.write_text(grammar)
            server.bind(('127.0.0.1', 0))
            server.listen(1)
            start = time.monotonic()
            process = subprocess.Popen(
                ['Rscript', str(R_SCRIPT), str(server.getsockname()[1]), str(parameters),
                 str(budget), str(seed), folder], stdout=subprocess.DEVNULL)
            try:
                best = self._serve(server, evaluate)
            finally:
                code = process.wait(timeout=60)
            if code != 0:
                raise RuntimeError(f'irace failed with exit status {code}')
            return best, time.monotonic() - start

    @staticmethod
    def _serve(server: socket.socket, evaluate: Evaluate) -> str:
        server.settimeout(120)
        connection, _ = server.accept()
        connection.settimeout(None)
        with connection, connection.makefile('rw', encoding='utf-8') as stream:
            while True:
                head = stream.readline().strip()
                if head == 'BEST':
                    return stream.readline().strip()
                if not head:
                    raise RuntimeError('irace closed the connection before naming its best')
                lines = [stream.readline().rstrip('\n').split('\t') for _ in range(int(head))]
                costs = evaluate([(int(seed), text) for _, seed, text in lines])
                stream.write(''.join(f'{cost!r}\n' for cost in costs))
                stream.flush()


@dataclass(frozen=True)
class DesignPair:
    """Both optimisers' design on one problem, budget and design seed (a journal line).

    `ours_seconds` and `irace_seconds` are None for a pair entered from an older table that
    kept only the total wall time; such pairs count for quality, not for the time ratio.
    `ours_best` and `irace_best` (our software string, irace's command line) are None in the
    lines written before they were kept.
    """

    problem: str
    budget: int
    seed: int
    ours: float
    irace: float
    ours_seconds: float | None
    irace_seconds: float | None
    ours_best: str | None = None
    irace_best: str | None = None

    @property
    def key(self) -> tuple[str, int, int]:
        """What identifies the pair in a journal."""
        return self.problem, self.budget, self.seed


def read_journal(path: Path | None) -> dict[tuple[str, int, int], DesignPair]:
    """Return the design pairs a journal holds (none without one, or before its first line)."""
    return read_records(path, DesignPair, lambda pair: pair.key, 'irace_comparison',
                        'a design pair')


def append_journal(path: Path | None, pair: DesignPair) -> None:
    """Append a finished pair to the journal (nothing without one)."""
    append_record(path, pair)


def time_ratio(pairs: Sequence[DesignPair]) -> str:
    """Return irace's wall time over ours, over the pairs with kept times (named if not all)."""
    timed = [pair for pair in pairs if pair.ours_seconds is not None]
    if not timed:
        return 'n/a'
    ratio = sum(p.irace_seconds for p in timed) / sum(p.ours_seconds for p in timed)
    if len(timed) == len(pairs):
        return f'{ratio:.2f}'
    return f'{ratio:.2f} (seeds {", ".join(str(p.seed) for p in timed)})'


@dataclass(frozen=True)
class Comparison:
    """Both optimisers on one problem and budget, one pair per design seed."""

    problem: str
    budget: int
    higher_is_better: bool
    pairs: tuple[DesignPair, ...]

    def row(self) -> str:
        """The Markdown row; the time ratio is over the pairs whose times were kept."""
        ours = [pair.ours for pair in self.pairs]
        irace = [pair.irace for pair in self.pairs]
        worse = 'less' if self.higher_is_better else 'greater'
        p_value = float(ranksums(ours, irace, alternative=worse).pvalue)
        verdict = 'not worse' if p_value >= SIGNIFICANCE else 'WORSE'
        ratio = time_ratio(self.pairs)
        return (f'| {self.problem} | {self.budget} | {len(self.pairs)} | '
                f'{np.median(ours):.4g} | {np.median(irace):.4g} | {p_value:.3f} | '
                f'{verdict} | {ratio} |')


def compare(name: str, problem: object, budget: int, seeds: Sequence[int],
            harness: IraceHarness, higher_is_better: bool, journal: Path | None) -> Comparison:
    """Run both optimisers on every seed the journal lacks; print a line per design pair."""
    done = read_journal(journal)
    pairs = []
    for seed in seeds:
        pair = done.get((name, budget, seed))
        if pair is None:
            ours_best, ours_seconds = problem.ours(budget, seed)
            ours = problem.quality(ours_best)
            irace_best, irace_seconds = harness.run(problem.grammar, budget, seed,
                                                    problem.evaluate)
            pair = DesignPair(name, budget, seed, ours, problem.quality(irace_best),
                              ours_seconds, irace_seconds, ours_best, irace_best)
            append_journal(journal, pair)
        pairs.append(pair)
        print(f'{name} budget {budget} seed {seed}: ours {pair.ours:.4g}, '
              f'irace {pair.irace:.4g}', flush=True)
    return Comparison(name, budget, higher_is_better, tuple(pairs))


def report(comparisons: Sequence[Comparison], args: argparse.Namespace) -> str:
    """The Markdown table of every comparison."""
    lines = [f'Our Iterated F-race against irace 3.5 (design seeds {args.seeds}; mission: '
             f'{args.method} on {args.mission}, quality = mean score of the best on '
             f'{args.post_eval} fresh seeds, higher is better; synthetic: true cost of the '
             'best, lower is better). p: one-sided Wilcoxon rank-sum test of "ours is worse".',
             '', '| problem | budget | designs | ours median | irace median | p | ours is | '
                 'wall time irace / ours |',
             '|---|---:|---:|---:|---:|---:|---|---:|']
    designs = ['', 'Quality of each design, by design seed:', '']
    designs += [f'- {c.problem} at {c.budget}: '
                f'ours {", ".join(f"{p.ours:.4g}" for p in c.pairs)}; '
                f'irace {", ".join(f"{p.irace:.4g}" for p in c.pairs)}' for c in comparisons]
    return '\n'.join(lines + [c.row() for c in comparisons] + designs) + '\n'


def main(argv: list[str] | None = None) -> int:
    """Run the comparisons, print and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--problems', nargs='+', default=['synthetic', 'mission'],
                        choices=['synthetic', 'mission'])
    parser.add_argument('--budgets', type=int, nargs='+', default=[1000, 5000])
    parser.add_argument('--seeds', default='1-10')
    parser.add_argument('--method', default='maple')
    parser.add_argument('--mission', default='foraging')
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--post-eval', type=int, default=50)
    parser.add_argument('--out', type=Path, default=RESULTS)
    parser.add_argument('--journal', type=Path, default=None)
    args = parser.parse_args(argv)
    harness, seeds = IraceHarness(), parse_seed_ranges(args.seeds)
    comparisons = []
    with LocalBackend(args.jobs) as pool:
        problems = {'synthetic': (SyntheticProblem(), False),
                    'mission': (MissionProblem(
                        method_by_name(args.method, cached_mission(args.mission).objective.name),
                        args.method, args.mission, pool, args.post_eval), True)}
        for name in args.problems:
            problem, higher = problems[name]
            comparisons += [compare(name, problem, budget, seeds, harness, higher, args.journal)
                            for budget in args.budgets]
    table = report(comparisons, args)
    print(table, end='')
    args.out.write_text(table)
    return 0


if __name__ == '__main__':
    sys.exit(main())
