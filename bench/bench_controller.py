"""Benchmark the vectorised controller against a per-robot loop over the scalar interpreters.

Run: `ros2_ws/enter python bench/bench_controller.py [--steps 40]`.

Measured side by side in one run, for a Maple tree and a Chocolate PFSM, at B = 1 and
B = 32 episodes of N = 20 robots, on the same pre-generated synthetic readings:

1. `make_controller(...).step` (input processing plus the vectorised executor);
2. the same work robot by robot (`oracles.scalar_controller.run_scalar`): the same batched
   input processing, then for every robot `oracles.tree_tick.tick` (the scalar reference
   interpreter) with leaves decided and behaviours run by the same module functions on that
   robot alone, or a scalar PFSM step that tests transitions lazily in the keyed order.

Both paths must give the same wheel speeds bit for bit; the script checks it and prints
robot-steps per second of each path and their ratio.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from functools import partial
import time

import _oracle_path  # noqa: F401 (puts tests/ on the path for oracles)
import numpy as np

from maple_controller.execution.controller import make_controller
from maple_controller.reference_model import SensorReadings
from maple_controller.software import ControlSoftware
from maple_controller.software.automode_string import parse_software
from maple_controller.validation import FloatArray
from oracles.scalar_controller import PROFILE, run_scalar, synthetic_readings

MAPLE_TREE = (
    '--nroot 3 --nchildroot 4 '
    '--n0 0 --nchild0 2 --n00 6 --c00 0 --p00 0.6 --n01 5 --a01 0 --rwm01 20 --p01 0 '
    '--n1 0 --nchild1 2 --n10 6 --c10 3 --p10 3 --w10 5 --n11 5 --a11 4 --att11 3 --p11 0 '
    '--n2 0 --nchild2 2 --n20 6 --c20 5 --p20 0.3 --n21 5 --a21 2 --p21 0 '
    '--n3 0 --nchild3 2 --n30 6 --c30 2 --p30 0.8 --n31 5 --a31 5 --rep31 2 --p31 0')
CHOCOLATE_PFSM = (
    '--nstates 4 --s0 0 --rwm0 30 --n0 2 --n0x0 0 --c0x0 0 --p0x0 0.5 '
    '--n0x1 1 --c0x1 3 --p0x1 2 --w0x1 4 '
    '--s1 4 --att1 3 --n1 2 --n1x0 0 --c1x0 5 --p1x0 0.1 --n1x1 2 --c1x1 1 --p1x1 0.4 '
    '--s2 2 --n2 1 --n2x0 0 --c2x0 2 --p2x0 0.7 '
    '--s3 5 --rep3 2 --n3 2 --n3x0 1 --c3x0 4 --p3x0 2 --w3x0 3 --n3x1 2 --c3x1 5 --p3x1 0.2')
BATCH_SIZES = (1, 32)
NUM_ROBOTS = 20


def run_vectorised(software: list[ControlSoftware], seeds: list[int],
                   sequence: list[SensorReadings]) -> FloatArray:
    """Return (steps, B, N, 2) wheel speeds from the vectorised controller."""
    controller = make_controller(software, PROFILE, num_robots=sequence[0].num_robots)
    controller.reset(seeds)
    return np.stack([controller.step(readings, step).wheel_speeds()
                     for step, readings in enumerate(sequence)])


def timed(function: Callable[[], FloatArray], repeats: int) -> tuple[float, FloatArray]:
    """Return the best wall time over `repeats` calls, and the last result."""
    best, result = float('inf'), np.zeros(0)
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def main() -> None:
    """Print robot-steps per second of both paths, side by side."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=40)
    steps = parser.parse_args().steps
    print(f'N = {NUM_ROBOTS} robots, {steps} steps, profile {PROFILE}; robot-steps/s (best of '
          f'3 for vectorised, 1 for scalar)')
    print(f'{"software":<16}{"B":>4}{"vectorised":>14}{"scalar loop":>14}{"ratio":>9}  equal')
    for name, text in (('Maple tree', MAPLE_TREE), ('Chocolate PFSM', CHOCOLATE_PFSM)):
        for num_episodes in BATCH_SIZES:
            software = [parse_software(text)] * num_episodes
            seeds = list(range(1, num_episodes + 1))
            sequence = synthetic_readings(7, num_episodes, NUM_ROBOTS, steps)
            work = num_episodes * NUM_ROBOTS * steps
            fast, fast_out = timed(partial(run_vectorised, software, seeds, sequence), 3)
            slow, slow_out = timed(partial(run_scalar, software, seeds, sequence), 1)
            equal = fast_out.tobytes() == slow_out.tobytes()
            print(f'{name:<16}{num_episodes:>4}{work / fast:>14,.0f}{work / slow:>14,.0f}'
                  f'{slow / fast:>8.1f}x  {equal}')


if __name__ == '__main__':
    main()
