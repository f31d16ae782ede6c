"""A study's throughput against bare episodes on the same shared pool, side by side.

Run: `ros2_ws/enter python bench/bench_study_throughput.py [--units 4] [--budget 1000]
[--bare 1000] [--jobs 2] [--scale reference]`.

1. The first `--units` designed units of Studies 1, 2 and 3 (in the order `study` runs them),
   each at `--budget` runs and without assessment, designed at once over one `SharedPool` as
   `study` does (`Campaign`, three units per job at once): episodes per second, from the first
   unit's start to the last one's end.
2. `--bare` of the very episodes they journaled (software, seed, sub-steps; drawn with a fixed
   seed), run again by the same pool in one call: episodes per second. Their scores must equal
   the journal's.

3. The first unit designed alone, as `race` designs it (its own pool of `--jobs` workers):
   its journal must be identical (digest) to the one it journaled inside the study.

The ratio of 1 to 2 is the study's throughput as a fraction of bare episode throughput; the
target is at least 90 %. Never run it beside another computation.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import random
import tempfile
import time

from maple_design.backends.local import LocalBackend
from maple_design.cli import race
from maple_design.design.design_run import default_lookahead, DesignRun
from maple_design.design.journal import Journal
from maple_design.design.run_folder import DESIGN_SUBSTEPS
from maple_design.episodes.process_pool import DEFAULT_BATCH_SIZE
from maple_design.episodes.shared_pool import SharedPool
from maple_design.episodes.spec import EpisodeSpec
from maple_design.studies.campaign import Campaign, Limits, UnitContext
from maple_design.studies.claims import DUMMY
from maple_design.studies.plans import budget_fit, Scale, SIMULATION, study_plan
from maple_design.studies.records import journal_digest
from maple_design.studies.units import (
    campaign_units,
    DesignUnit,
    unit_config,
    unit_folder,
    UnitKey,
)


def bench_units(scale: Scale, count: int, budget: int) -> list[DesignUnit]:
    """The first `count` designed units of the three studies, at `budget`, unassessed."""
    units = [u for u in campaign_units([study_plan(k, scale) for k in (1, 2, 3)])
             if u.key.method != DUMMY]
    picked = []
    for unit in units[:count]:
        key = UnitKey(unit.key.method, unit.key.mission, budget, unit.key.seed)
        iterations, problem = budget_fit(key.method, key.mission, budget)
        if problem:
            raise SystemExit(f'--budget {budget}: {problem}')
        picked.append(DesignUnit(key, iterations, {SIMULATION: 0}))
    return picked


def journaled_specs(units: list[DesignUnit], plan_scale: Scale, work: Path,
                    count: int) -> tuple[list[EpisodeSpec], list[float]]:
    """`count` of the units' journaled training episodes, drawn with seed 1, and their scores."""
    plan = study_plan(1, plan_scale)
    runs = []
    for unit in units:
        config = unit_config(plan, work, unit, SIMULATION)
        journal = Journal(unit_folder(work, unit.key) / 'journal.sqlite', config.identity())
        runs += [(config.mission, entry) for entry in journal.entries() if entry.candidate >= 0]
        journal.close()
    drawn = random.Random(1).sample(runs, min(count, len(runs)))
    specs = [EpisodeSpec(mission, e.seed, e.software, substeps=DESIGN_SUBSTEPS)
             for mission, e in drawn]
    return specs, [e.score for _, e in drawn]


def alone_digest(unit: DesignUnit, scale: Scale, work: Path, jobs: int) -> tuple[str, int]:
    """Design `unit` alone as `race` does, in `work`; return its journal's digest."""
    config = unit_config(study_plan(1, scale), work, unit, SIMULATION)
    journal = Journal(work / 'journal.sqlite', config.identity())
    with LocalBackend(jobs) as pool:
        DesignRun(config, journal, pool, DEFAULT_BATCH_SIZE, lambda count, status: None,
                  default_lookahead(jobs)).run()
    try:
        return journal_digest({SIMULATION: journal})
    finally:
        journal.close()


def study_digest(unit: DesignUnit, scale: Scale, work: Path) -> tuple[str, int]:
    """Return the digest of the journal `unit` wrote inside the study."""
    config = unit_config(study_plan(1, scale), work, unit, SIMULATION)
    journal = Journal(unit_folder(work, unit.key) / 'journal.sqlite', config.identity())
    try:
        return journal_digest({SIMULATION: journal})
    finally:
        journal.close()


def main() -> None:
    """Measure both throughputs on one pool and print them and their ratio."""
    options = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    options.add_argument('--units', type=int, default=4)
    options.add_argument('--budget', type=int, default=1000)
    options.add_argument('--bare', type=int, default=1000)
    options.add_argument('--jobs', type=int, default=2)
    options.add_argument('--scale', default='reference')
    args = options.parse_args()
    scale = Scale(args.scale)
    units = bench_units(scale, args.units, args.budget)
    with tempfile.TemporaryDirectory() as scratch, SharedPool(args.jobs) as pool:
        work = Path(scratch)
        context = UnitContext(study_plan(1, scale), work, pool, default_lookahead(args.jobs),
                              race.write_outputs, 'bench', 'bench')
        started = time.monotonic()
        Campaign(context, work / 'records', 3 * args.jobs, lambda line: None).run(units,
                                                                                 Limits())
        study_s, studied = time.monotonic() - started, pool.simulated
        specs, scores = journaled_specs(units, scale, work, args.bare)
        started = time.monotonic()
        with pool.client():
            results = pool.run(specs)
        bare_s = time.monotonic() - started
        in_study = study_digest(units[0], scale, work)
        (work / 'alone').mkdir()
        alone = alone_digest(units[0], scale, work / 'alone', args.jobs)
    if [result.score for result in results] != scores:
        raise SystemExit('the bare episodes scored otherwise than the journals: a bug')
    study_rate, bare_rate = studied / study_s, len(specs) / bare_s
    print(f'study: {", ".join(u.key.name for u in units)}')
    print(f'  {studied} episodes in {study_s:.1f} s: {study_rate:.2f} episodes/s')
    print(f'bare: {len(specs)} of those episodes in one call: {bare_s:.1f} s: '
          f'{bare_rate:.2f} episodes/s')
    print(f'study / bare: {study_rate / bare_rate:.1%} (--jobs {args.jobs})')
    same = 'identical' if alone == in_study else 'DIFFERENT'
    print(f'{units[0].key.name} alone and in the study: {same} journals ({alone[1]} rows, '
          f'sha256 {alone[0][:16]}... and {in_study[0][:16]}...)')


if __name__ == '__main__':
    main()
