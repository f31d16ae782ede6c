"""Race overhead (issue 6): evaluations per second inside a design run against bare episodes.

Run: `ros2_ws/enter python bench/bench_race_overhead.py [--method maple] [--mission foraging]
[--budget 5000] [--seed 1] [--jobs 2] [--designs 64:64,16:32]`.

Measured side by side in one run, on one pool of `--jobs` worker processes:

1. a design run as `race` makes it (Iterated F-race, journal, the method's software), timed
   from its first evaluation to its best (set-up and post-evaluation excluded): evaluations
   per second; once per `--designs` pair of batch limit and lookahead (by default `race`'s,
   then the same without lookahead), and every run must journal the same evaluations;
2. the very episodes it ran (every journaled training evaluation: software, seed, sub-steps),
   run again by the same pool in one call, as `episode` runs a list of seeds, once per batch
   limit the design runs used: episodes per second; their scores must equal the journal's.

The ratio of 1 to 2 (at the same batch limit) is the race's throughput as a fraction of bare
episode throughput; the target is at least 85 %. The design run's wall time is also the
"5000-run design" figure.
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
                 lookahead: int | None = None, batch_size: int = DEFAULT_BATCH_SIZE
                 ) -> tuple[DesignOutcome, Journal, float]:
    """Run the design of `config` as `race` does; return outcome, open journal, wall seconds.

    `lookahead` defaults to `race`'s: 32 per worker.
    """
    journal = Journal(folder / 'journal.sqlite', config.identity())
    if lookahead is None:
        lookahead = default_lookahead(pool.jobs)
    run = DesignRun(config, journal, pool, batch_size, lambda count, status: None, lookahead)
    start = time.monotonic()
    outcome = run.run()
    foreseen = run.evaluator.foreseen
    if foreseen:
        print(f'  lookahead {lookahead}: {foreseen} runs foreseen, '
              f'{run.evaluator.foreseen_used} of them used')
    return outcome, journal, time.monotonic() - start


def parse_designs(text: str | None, jobs: int) -> list[tuple[int, int]]:
    """The (batch limit, lookahead) of each design run: `B:L,B:L`, or race's defaults then L 0."""
    if text is None:
        return [(DEFAULT_BATCH_SIZE, default_lookahead(jobs)), (DEFAULT_BATCH_SIZE, 0)]
    pairs = []
    for item in text.split(','):
        batch, _, lookahead = item.partition(':')
        try:
            pairs.append((int(batch), int(lookahead)))
        except ValueError:
            raise SystemExit(f'bench_race_overhead: --designs wants BATCH:LOOKAHEAD pairs, '
                             f'got {item!r}') from None
    return pairs


def main(argv: list[str] | None = None) -> int:
    """Print each design's and the bare episodes' throughput and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--method', default='maple')
    parser.add_argument('--mission', default='foraging')
    parser.add_argument('--budget', type=int, default=5000)
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--designs', help='comma-separated BATCH:LOOKAHEAD pairs, one design '
                        "run each (default: race's batch limit and lookahead, then lookahead 0)")
    args = parser.parse_args(argv)
    designs = parse_designs(args.designs, args.jobs)
    config = RunConfig(args.method, args.mission, args.budget, args.seed, post_eval=0,
                       record_count=0)
    with tempfile.TemporaryDirectory() as folder, LocalBackend(args.jobs) as pool:
        runs = [design_seconds(config, pool, Path(folder) / f'design-{k}', lookahead, batch)
                for k, (batch, lookahead) in enumerate(designs)]
        entries = runs[0][0]
        if any(other != entries for other, _ in runs[1:]):
            raise SystemExit('bench_race_overhead: the batching changed the journal')
        specs = [EpisodeSpec(config.mission, e.seed, e.software, config.profile, config.substeps)
                 for e in entries]
        bare_rates = {batch: bare_rate(pool, specs, batch, [e.score for e in entries])
                      for batch in dict.fromkeys(batch for batch, _ in designs)}
    print(f'{args.method} on {args.mission}, budget {args.budget}, seed {args.seed}, '
          f'{args.jobs} jobs, {config.substeps} sub-steps: {len(entries)} evaluations')
    for batch, rate in bare_rates.items():
        print(f'bare episodes, batches of at most {batch}: {len(entries) / rate:.1f} s wall, '
              f'{rate:.2f} episodes/s')
    for (batch, lookahead), (_, design_s) in zip(designs, runs, strict=True):
        race_rate = len(entries) / design_s
        print(f'design run, batches of at most {batch}, lookahead {lookahead}: {design_s:.1f} s '
              f'wall ({design_s / 60:.2f} min), {race_rate:.2f} evaluations/s, race / bare '
              f'throughput {race_rate / bare_rates[batch]:.1%} (target >= 85 %)')
    return 0


def bare_rate(pool: LocalBackend, specs: list[EpisodeSpec], batch_size: int,
              journaled: list[float]) -> float:
    """Run `specs` again in one call, as `episode` does; return episodes per second."""
    start = time.monotonic()
    results = pool.run(specs, batch_size)
    seconds = time.monotonic() - start
    if [r.score for r in results] != journaled:
        raise SystemExit('bench_race_overhead: the bare episodes differ from the journal')
    return len(specs) / seconds


def design_seconds(config: RunConfig, pool: LocalBackend, folder: Path, lookahead: int,
                   batch_size: int) -> tuple[list[JournalEntry], float]:
    """Run one timed design in a folder of its own; return its entries (timings cleared)."""
    folder.mkdir()
    _, journal, seconds = timed_design(config, pool, folder, lookahead, batch_size)
    entries = [dataclasses.replace(entry, wall_s=0.0) for entry in journal.entries()]
    journal.close()
    return entries, seconds


if __name__ == '__main__':
    sys.exit(main())
