"""Swarm size: the full stack's CPU per robot-step for 10, 20, 40 and 80 robots.

Run: `ros2_ws/enter python bench/bench_swarm_size.py [--robots 10,20,40,80] [--episodes 16]
[--substeps 10] [--steps 1200] [--mission foraging] [--repeats 1]`.

Measured side by side in one run, in this process's CPU time: `--episodes` episodes of the
exploration-only PFSM (every robot random-walks, so the swarm spreads over the arena and
meets the walls and its neighbours), seeds 1 onwards, in one batch (`run_batch`), for each
swarm size in turn (`--repeats` rounds). The missions are the shipped one with another robot
count and duration, written to a temporary folder. Prints the CPU microseconds per robot-step
of each size and its ratio to the 20-robot figure (the reference simulator's grows 4.3x from
20 to 80 robots; issue 23 asks for no growth).
"""

from __future__ import annotations

import argparse
import importlib.resources
from pathlib import Path
import sys
import tempfile
import time

from maple_controller.reference_model import CONTROL_PERIOD_S
from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.spec import EpisodeSpec
from maple_sim.arena.mission import load_mission

EXPLORATION = '--fsm-config --nstates 1 --s0 0 --rwm0 50'
"""One state, exploration: the swarm random-walks for the whole episode."""

REFERENCE_ROBOTS = 20


def mission_file(folder: Path, mission: str, robots: int, steps: int) -> Path:
    """Write the shipped `mission` with `robots` robots and `steps` control steps."""
    text = (importlib.resources.files('maple_sim') / 'missions' / f'{mission}.yaml').read_text()
    shipped = load_mission(mission)
    count = f'count: {shipped.num_robots}'
    duration = f'duration_s: {shipped.duration_s:g}'
    if count not in text or duration not in text:
        raise SystemExit(f'bench_swarm_size: cannot find "{count}" and "{duration}" in {mission}')
    text = text.replace(count, f'count: {robots}')
    text = text.replace(duration, f'duration_s: {round(steps * CONTROL_PERIOD_S, 6):g}')
    path = folder / f'{mission}-{robots}.yaml'
    path.write_text(text)
    return path


def robot_step_us(path: Path, robots: int, episodes: int, substeps: int, steps: int) -> float:
    """Return the CPU microseconds per robot-step of one batch of `episodes` episodes."""
    specs = [EpisodeSpec(str(path), seed, EXPLORATION, 'automode', substeps)
             for seed in range(1, episodes + 1)]
    started = time.process_time()
    run_batch(specs)
    return (time.process_time() - started) * 1e6 / (episodes * robots * steps)


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Read the command line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--robots', default='10,20,40,80',
                        help='swarm sizes, comma-separated (default: 10,20,40,80)')
    parser.add_argument('--episodes', type=int, default=16, help='episodes per batch (16)')
    parser.add_argument('--substeps', type=int, default=10, help='physics sub-steps (10)')
    parser.add_argument('--steps', type=int, default=1200, help='control steps (1200)')
    parser.add_argument('--mission', default='foraging', help='shipped mission (foraging)')
    parser.add_argument('--repeats', type=int, default=1, help='rounds over the sizes (1)')
    return parser.parse_args(argv)


def main(argv: list[str]) -> None:
    """Run the bench and print one line per swarm size."""
    args = parse_args(argv)
    sizes = [int(size) for size in args.robots.split(',')]
    figures: dict[int, list[float]] = {size: [] for size in sizes}
    with tempfile.TemporaryDirectory() as folder:
        paths = {size: mission_file(Path(folder), args.mission, size, args.steps)
                 for size in sizes}
        for _ in range(args.repeats):
            for size in sizes:
                figures[size].append(robot_step_us(paths[size], size, args.episodes,
                                                   args.substeps, args.steps))
    reference = min(figures.get(REFERENCE_ROBOTS, figures[sizes[0]]))
    print(f'{args.mission}, exploration, B = {args.episodes}, {args.substeps} sub-steps, '
          f'{args.steps} steps; best of {args.repeats} round(s), CPU time')
    for size in sizes:
        best = min(figures[size])
        print(f'{size:4d} robots: {best:7.2f} us per robot-step, '
              f'{best / reference:5.2f}x the {REFERENCE_ROBOTS}-robot figure')


if __name__ == '__main__':
    main(sys.argv[1:])
