"""The pool's batch limit: an episode's CPU cost when the same episodes are cut differently.

Issue 6, `process_pool.DEFAULT_BATCH_SIZE`.

Run: `ros2_ws/enter python bench/bench_batch_limit.py [--method maple] [--mission foraging]
[--episodes 128] [--sizes 16,32,64,128] [--substeps 2] [--repeats 1]`.

Measured side by side in one run, in this process's CPU time: `--episodes` episodes whose
control software is sampled uniformly from the method's grammar (what a race's first iteration
evaluates), seeds 100 onwards, at the design runs' sub-steps, run by `run_batch` cut into
consecutive batches of each size, the sizes taking turns `--repeats` times. A batch's step
has a cost of its own beside each episode's, so larger batches cost less per episode; the
scores must not depend on the cut. Prints the CPU seconds per episode of each size, and each
size's cost relative to the first.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import sys
import time

from bench_mixed_controller import sampled_software

from maple_controller.allocator import keep_freed_memory
from maple_controller.software.automode_string import format_software
from maple_design.design.run_folder import DESIGN_SUBSTEPS
from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.spec import EpisodeSpec

FIRST_SEED = 100


def sampled_specs(method: str, mission: str, count: int, substeps: int) -> list[EpisodeSpec]:
    """`count` episodes of software sampled from `method`'s grammar, one seed each."""
    software = [format_software(s) for s in sampled_software(method, count, 5)]
    return [EpisodeSpec(mission, FIRST_SEED + k, text, 'automode', substeps)
            for k, text in enumerate(software)]


def cut_cost(specs: Sequence[EpisodeSpec], size: int) -> tuple[float, list[float]]:
    """Run `specs` in consecutive batches of `size`; return CPU seconds per episode, scores."""
    start = time.process_time()
    scores = [result.score for k in range(0, len(specs), size)
              for result in run_batch(specs[k:k + size])]
    return (time.process_time() - start) / len(specs), scores


def main(argv: list[str] | None = None) -> int:
    """Print the CPU cost per episode of each batch size."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--method', default='maple')
    parser.add_argument('--mission', default='foraging')
    parser.add_argument('--episodes', type=int, default=128)
    parser.add_argument('--sizes', default='16,32,64,128')
    parser.add_argument('--substeps', type=int, default=DESIGN_SUBSTEPS)
    parser.add_argument('--repeats', type=int, default=1)
    args = parser.parse_args(argv)
    sizes = [int(size) for size in args.sizes.split(',')]
    keep_freed_memory()  # as the pool's workers do
    specs = sampled_specs(args.method, args.mission, args.episodes, args.substeps)
    run_batch(specs[:2])  # compiles the sensor kernels, fills the caches
    costs: dict[int, list[float]] = {size: [] for size in sizes}
    reference: list[float] | None = None
    for _ in range(args.repeats):
        for size in sizes:
            cost, scores = cut_cost(specs, size)
            if reference is not None and scores != reference:
                raise SystemExit(f'bench_batch_limit: batches of {size} changed the scores')
            reference = scores
            costs[size].append(cost)
    print(f'{args.method} on {args.mission}, {args.episodes} sampled episodes, '
          f'{args.substeps} sub-steps, CPU seconds per episode (best of {args.repeats}):')
    first = min(costs[sizes[0]])
    for size in sizes:
        print(f'  batches of {size}: {min(costs[size]):.4f} s '
              f'({min(costs[size]) / first:.2f} of batches of {sizes[0]})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
