"""Race overhead (issue 6): evaluations per second inside a design run against bare episodes.

Run: `ros2_ws/enter python bench/bench_race_overhead.py [--method maple] [--mission foraging]
[--budget 5000] [--seed 1] [--jobs 2] [--lookahead 32,0]`.

Measured side by side in one run, on one pool of `--jobs` worker processes:

1. a design run as `race` makes it (Iterated F-race, journal, the method's software), timed
   from its first evaluation to its best (set-up and post-evaluation excluded): evaluations
   per second; once per `--lookahead` value (the first is `race`'s default, one batch per
   worker), and every run must journal the same evaluations;
2. the very episodes it ran (every journaled training evaluation: software, seed, sub-steps),
   run again by the same pool in one call, as `episode` runs a list of seeds: episodes per
   second; their scores must equal the journal's.

The ratio of 1 to 2 is the race's throughput as a fraction of bare episode throughput; the
target is at least 85 %. The design run's wall time is also the "5000-run design" figure.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
import sys
import tempfile
import time

from maple_design.backends.local import LocalBackend
from maple_design.design.design_run import default_lookahead, DesignOutcome, DesignRun
from maple_design.design.journal import Journal, JournalEntry
from maple_design.design.run_folder import RunConfig
from maple_design.episodes.process_pool import DEFAULT_BATCH_SIZE
from maple_design.episodes.spec import EpisodeSpec


def timed_design(config: RunConfig, pool: LocalBackend, folder: Path,
                 lookahead: int | None = None) -> tuple[DesignOutcome, Journal, float]:
    """Run the design of `config` as `race` does; return outcome, open journal, wall seconds.

    `lookahead` defaults to `race`'s: one batch per worker.
    """
    journal = Journal(folder / 'journal.sqlite', config.identity())
    if lookahead is None:
        lookahead = default_lookahead(pool.jobs, DEFAULT_BATCH_SIZE)
    run = DesignRun(config, journal, pool, DEFAULT_BATCH_SIZE, lambda count, status: None,
                    lookahead)
    start = time.monotonic()
    outcome = run.run()
    foreseen = run.evaluator.foreseen
    if foreseen:
        print(f'  lookahead {lookahead}: {foreseen} runs foreseen, '
              f'{run.evaluator.foreseen_used} of them used')
    return outcome, journal, time.monotonic() - start


def main(argv: list[str] | None = None) -> int:
    """Print the design's and the bare episodes' throughput and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--method', default='maple')
    parser.add_argument('--mission', default='foraging')
    parser.add_argument('--budget', type=int, default=5000)
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--lookahead', help='comma-separated values, one design run each '
                        "(default: race's, jobs x batch size, then 0)")
    args = parser.parse_args(argv)
    lookaheads = ([default_lookahead(args.jobs, DEFAULT_BATCH_SIZE), 0] if args.lookahead is None
                  else [int(value) for value in args.lookahead.split(',')])
    config = RunConfig(args.method, args.mission, args.budget, args.seed, post_eval=0,
                       record_count=0)
    with tempfile.TemporaryDirectory() as folder, LocalBackend(args.jobs) as pool:
        designs = [design_seconds(config, pool, Path(folder) / f'design-{k}', lookahead)
                   for k, lookahead in enumerate(lookaheads)]
        entries = designs[0][0]
        if any(other != entries for other, _ in designs[1:]):
            raise SystemExit('bench_race_overhead: the lookahead changed the journal')
        specs = [EpisodeSpec(config.mission, e.seed, e.software, config.profile, config.substeps)
                 for e in entries]
        start = time.monotonic()
        results = pool.run(specs)
        bare_s = time.monotonic() - start
    if [r.score for r in results] != [e.score for e in entries]:
        raise SystemExit('bench_race_overhead: the bare episodes differ from the journal')
    bare_rate = len(entries) / bare_s
    print(f'{args.method} on {args.mission}, budget {args.budget}, seed {args.seed}, '
          f'{args.jobs} jobs, {config.substeps} sub-steps: {len(entries)} evaluations')
    print(f'bare episodes: {bare_s:.1f} s wall, {bare_rate:.2f} episodes/s')
    for lookahead, (_, design_s) in zip(lookaheads, designs, strict=True):
        race_rate = len(entries) / design_s
        print(f'design run, lookahead {lookahead}: {design_s:.1f} s wall '
              f'({design_s / 60:.2f} min), {race_rate:.2f} evaluations/s, race / bare '
              f'throughput {race_rate / bare_rate:.1%} (target >= 85 %)')
    return 0


def design_seconds(config: RunConfig, pool: LocalBackend, folder: Path, lookahead: int
                   ) -> tuple[list[JournalEntry], float]:
    """Run one timed design in a folder of its own; return its entries (timings cleared)."""
    folder.mkdir()
    _, journal, seconds = timed_design(config, pool, folder, lookahead)
    entries = [dataclasses.replace(entry, wall_s=0.0) for entry in journal.entries()]
    journal.close()
    return entries, seconds


if __name__ == '__main__':
    sys.exit(main())
