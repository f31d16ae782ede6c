"""Benchmark the memory one episode costs inside a batch of 64 (issue 3, "Numbers").

Run: `ros2_ws/enter python bench/bench_memory.py [--steps 50] [--batch-sizes 1 16 64]
[--kinds rss tracemalloc]`.

Each measurement is a fresh child process (this file with `--child`), one after the other,
that imports the suite, loads the foraging mission (20 robots), then builds a
`BatchSimulation` of B episodes and the control software of a Chocolate PFSM (the four-state
PFSM of `bench_controller.py`, through `make_controller`), resets both and runs `--steps`
control steps (sense, control, physics; no scoring). Two kinds of child, so that neither
disturbs the other:

- `rss`: the peak resident set size (VmHWM of /proc/self/status, reset through
  /proc/self/clear_refs once the imports are done) and the resident size at the end, each
  minus the resident size after the imports. This is what the episodes cost the machine:
  numpy arrays, pymunk's C spaces, Python objects and the allocator's slack.
- `tracemalloc`: the peak and final size of what Python's allocators hand out after the
  imports (numpy's buffers included). It leaves out pymunk's C memory (Chipmunk allocates
  with malloc), so the difference from `rss` is mostly the spaces and allocator slack.

From batches of 1 and 64: per episode = (m64 - m1) / 63, fixed = m1 - per episode (what a
batch costs beyond the imports whatever its size). With a third size, the line through 1 and
64 is checked against it.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import json
from pathlib import Path
import subprocess
import sys
import tracemalloc

MEGABYTE = 1024.0 * 1024.0
KILOBYTE = 1024.0
DEFAULT_BATCH_SIZES = (1, 16, 64)
KINDS = ('rss', 'tracemalloc')


def status_kilobytes(field: str) -> int:
    """Return a `kB` field (VmRSS, VmHWM) of /proc/self/status."""
    for line in Path('/proc/self/status').read_text().splitlines():
        if line.startswith(f'{field}:'):
            return int(line.split()[1])
    raise KeyError(field)


def reset_peak_rss() -> bool:
    """Reset this process's VmHWM to its current RSS (Linux >= 4.0); return whether it worked."""
    try:
        Path('/proc/self/clear_refs').write_text('5')
    except OSError:
        return False
    return True


def episode_runner(num_episodes: int, steps: int) -> Callable[[], tuple[object, ...]]:
    """Import the suite and return a function running B foraging episodes for `steps` steps.

    The imports and the mission load happen here, before any measurement starts; the
    function returns the simulation, the controller and the last readings, so that the
    caller can measure while the batch is still alive.
    """
    from bench_controller import CHOCOLATE_PFSM

    from maple_controller.execution.controller import make_controller
    from maple_controller.software.automode_string import parse_software
    from maple_sim.arena.mission import load_mission
    from maple_sim.simulation import BatchSimulation

    mission = load_mission('foraging')
    software = parse_software(CHOCOLATE_PFSM)

    def run() -> tuple[object, ...]:
        seeds = list(range(1, num_episodes + 1))
        simulation = BatchSimulation()
        controller = make_controller([software] * num_episodes, num_robots=mission.num_robots)
        readings = simulation.reset(mission, seeds)
        controller.reset(seeds)
        for step in range(steps):
            readings = simulation.step(controller.step(readings, step))
        return simulation, controller, readings

    return run


def child(kind: str, num_episodes: int, steps: int) -> dict[str, float]:
    """Measure one batch in this (fresh) process; return its figures in bytes."""
    run = episode_runner(num_episodes, steps)
    baseline = status_kilobytes('VmRSS') * KILOBYTE
    if kind == 'tracemalloc':
        tracemalloc.start()
        alive = run()
        end, peak = tracemalloc.get_traced_memory()
        del alive
        return {'baseline': baseline, 'peak': float(peak), 'end': float(end)}
    if not reset_peak_rss():
        raise SystemExit('cannot reset VmHWM through /proc/self/clear_refs')
    alive = run()
    figures = {'baseline': baseline, 'peak': status_kilobytes('VmHWM') * KILOBYTE - baseline,
               'end': status_kilobytes('VmRSS') * KILOBYTE - baseline}
    del alive
    return figures


def measure(kind: str, num_episodes: int, steps: int) -> dict[str, float]:
    """Run one child process and return its figures."""
    completed = subprocess.run(
        [sys.executable, __file__, '--child', kind, '--steps', str(steps),
         '--batch-sizes', str(num_episodes)], capture_output=True, text=True, check=True)
    return json.loads(completed.stdout.strip().splitlines()[-1])


def per_episode_and_fixed(one: float, many: float, num_many: int) -> tuple[float, float]:
    """Return the line through (1, one) and (num_many, many): (per episode, fixed)."""
    slope = (many - one) / (num_many - 1)
    return slope, one - slope


def report(kind: str, results: dict[int, dict[str, float]]) -> None:
    """Print one kind's table and its per-episode and fixed costs, in MB."""
    sizes = sorted(results)
    for size in sizes:
        row = results[size]
        print(f'{kind:>11} {size:>4} {row["peak"] / MEGABYTE:>9.2f} {row["end"] / MEGABYTE:>9.2f}'
              f' {row["baseline"] / MEGABYTE:>14.1f}')
    largest = sizes[-1]
    for figure in ('peak', 'end'):
        slope, fixed = per_episode_and_fixed(results[1][figure], results[largest][figure],
                                             largest)
        checks = ', '.join(
            f'B={size}: line {(fixed + slope * size) / MEGABYTE:.2f} vs '
            f'measured {results[size][figure] / MEGABYTE:.2f}' for size in sizes[1:-1])
        print(f'{"":>11} {figure}: per episode {slope / MEGABYTE:.3f} MB, fixed '
              f'{fixed / MEGABYTE:.2f} MB{"; " + checks if checks else ""}')


def main() -> None:
    """Run the children one after the other and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=50)
    parser.add_argument('--batch-sizes', type=int, nargs='+', default=list(DEFAULT_BATCH_SIZES))
    parser.add_argument('--kinds', choices=KINDS, nargs='+', default=list(KINDS))
    parser.add_argument('--child', choices=KINDS, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(child(args.child, args.batch_sizes[0], args.steps)))
        return
    if sorted(args.batch_sizes)[0] != 1 or len(args.batch_sizes) < 2:
        raise SystemExit('--batch-sizes needs 1 and at least one larger size')
    print(f'foraging, 20 robots, Chocolate PFSM, {args.steps} steps; one fresh process per '
          'row; MB = 2**20 bytes, after the imports')
    print(f'{"kind":>11} {"B":>4} {"peak MB":>9} {"end MB":>9} {"imports RSS MB":>14}')
    for kind in args.kinds:
        report(kind, {size: measure(kind, size, args.steps) for size in args.batch_sizes})


if __name__ == '__main__':
    main()
