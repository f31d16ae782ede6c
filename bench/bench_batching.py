"""Equal batches against the earlier cut, on the calls a design run makes (issue 6).

Run: `ros2_ws/enter python bench/bench_batching.py [--budget 1000] [--jobs 2] [--repeats 2]`.

A design run (as `race` makes it, journaled) gives the calls its race makes: a race step
evaluates every candidate that needs it on one task, so the journal's runs of consecutive
evaluations on one task are its calls. Every
call is then run again on one pool of `--jobs` workers, cut into batches both ways, taking
turns call by call (`--repeats` times), in wall time:

1. `balanced_batch_size` as it is: equal batches, as few per worker as the batch limit
   (`DEFAULT_BATCH_SIZE`) allows;
2. the earlier cut: batches of min(limit, ceil(n / jobs)), the last one holding the rest.

Both must give the journal's scores. Prints the wall time of each, overall and by call size.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
import itertools
from pathlib import Path
import sys
import tempfile
import time

from bench_race_overhead import timed_design

from maple_design.backends.local import LocalBackend
from maple_design.design.run_folder import RunConfig
from maple_design.episodes import process_pool
from maple_design.episodes.spec import EpisodeSpec

SIZE_CLASSES = ((1, 8), (9, 16), (17, 32), (33, 64), (65, 10**9))


def earlier_batch_size(count: int, jobs: int, batch_size: int) -> int:
    """The cut before equal batches: fill batches of the limit, give every worker one."""
    return max(1, min(batch_size, -(-count // jobs)))


def design_calls(config: RunConfig, pool: LocalBackend, folder: Path) -> list[list[EpisodeSpec]]:
    """Run the design; return its calls, each the episodes of one race step."""
    _, journal, _ = timed_design(config, pool, folder)
    entries = journal.entries()
    journal.close()
    calls = []
    for _, group in itertools.groupby(entries, key=lambda entry: entry.task):
        calls.append([EpisodeSpec(config.mission, e.seed, e.software, config.profile,
                                  config.substeps) for e in group])
    return calls


def timed_call(pool: LocalBackend, specs: Sequence[EpisodeSpec],
               cut: Callable[[int, int, int], int]) -> tuple[float, list[float]]:
    """Run one call with the batch cut `cut`; return its wall seconds and scores."""
    original = process_pool.balanced_batch_size
    process_pool.balanced_batch_size = cut
    try:
        start = time.monotonic()
        results = pool.run(specs)
        return time.monotonic() - start, [result.score for result in results]
    finally:
        process_pool.balanced_batch_size = original


def main(argv: list[str] | None = None) -> int:
    """Print both cuts' wall time over the design's calls, overall and by call size."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--budget', type=int, default=1000)
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--repeats', type=int, default=2)
    args = parser.parse_args(argv)
    config = RunConfig('maple', 'foraging', args.budget, 1, post_eval=0, record_count=0)
    cuts = {'equal': process_pool.balanced_batch_size, 'earlier': earlier_batch_size}
    seconds = {name: [0.0] * len(SIZE_CLASSES) for name in cuts}
    with tempfile.TemporaryDirectory() as folder, LocalBackend(args.jobs) as pool:
        calls = design_calls(config, pool, Path(folder))
        for _, specs in itertools.product(range(args.repeats), calls):
            size_class = next(i for i, (low, high) in enumerate(SIZE_CLASSES)
                              if low <= len(specs) <= high)
            scores = {}
            for name, cut in cuts.items():
                wall, scores[name] = timed_call(pool, specs, cut)
                seconds[name][size_class] += wall
            if scores['equal'] != scores['earlier']:
                raise SystemExit('bench_batching: the two cuts gave different scores')
    print(f'maple on foraging, budget {args.budget}: {len(calls)} calls, '
          f'{sum(map(len, calls))} episodes, {args.jobs} jobs, {args.repeats} repeats')
    for i, (low, high) in enumerate(SIZE_CLASSES):
        count = sum(low <= len(c) <= high for c in calls)
        label = f'{low}+' if high > 10**8 else f'{low}-{high}'
        print(f'calls of {label} episodes ({count}): equal {seconds["equal"][i]:.1f} s, '
              f'earlier {seconds["earlier"][i]:.1f} s')
    equal, earlier = sum(seconds['equal']), sum(seconds['earlier'])
    print(f'all calls: equal {equal:.1f} s, earlier {earlier:.1f} s, '
          f'earlier / equal {earlier / equal:.3f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
