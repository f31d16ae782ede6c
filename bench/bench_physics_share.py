"""The full stack against the physics floor: an episode's CPU beside pymunk's bare stepping.

Issue 23's first figure. Run: `ros2_ws/enter python bench/bench_physics_share.py [--method
maple] [--mission foraging] [--episodes 64] [--substeps 2] [--repeats 1]`.

Measured side by side in one run, in this process's CPU time:

1. `run_batch` of `--episodes` episodes whose control software is sampled from the method's
   grammar (one batch, as the design default cuts them), the whole stack: sensing, control
   software, physics, scoring. The physics' compiled calls (`maple_sim.physics.native.drive`:
   velocity write, Chipmunk's sub-steps, read) are timed on their own and their inputs kept.
2. The same episodes' spaces, built anew from the same seeds, stepped by a plain pymunk
   program with the velocities of run 1: each control body's velocity set through its
   attributes (not timed), then a `Space.step` per sub-step (timed: bare pymunk stepping of
   the same spaces at the same settings). The final poses must equal run 1's bit for bit.

Prints CPU seconds per episode of each and the full stack's ratio to bare stepping
(target 1.5 in issue 23).
"""

from __future__ import annotations

import argparse
import sys
import time

from bench_batch_limit import sampled_specs
from bench_simulation import bare_stepping, plain_poses, set_velocities
import numpy as np

from maple_design.design.run_folder import DESIGN_SUBSTEPS
from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.spec import EpisodeSpec
from maple_sim.physics import native
from maple_sim.physics.space import EpisodeSpace
from maple_sim.placement import initial_poses

TARGET_RATIO = 1.5


class RecordedPhysics:
    """Wraps `native.drive` to time its calls and keep each call's velocities and result."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.velocities: list[tuple[np.ndarray, np.ndarray]] = []
        self.last: tuple[np.ndarray, np.ndarray] | None = None
        self._drive = native.drive

    def __enter__(self) -> RecordedPhysics:
        native.drive = self._timed  # type: ignore[assignment]
        return self

    def __exit__(self, *exception: object) -> None:
        native.drive = self._drive  # type: ignore[assignment]

    def _timed(self, spaces: np.ndarray, controls: np.ndarray, bodies: np.ndarray,
               linear: np.ndarray, angular: np.ndarray, substeps: int, dt: float
               ) -> tuple[np.ndarray, np.ndarray]:
        start = time.process_time()
        result = self._drive(spaces, controls, bodies, linear, angular, substeps, dt)
        self.seconds += time.process_time() - start
        self.velocities.append((np.array(linear), np.array(angular)))
        self.last = result
        return result


def full_stack(specs: list[EpisodeSpec]) -> tuple[float, RecordedPhysics]:
    """Return run 1's CPU seconds and what it recorded of its physics."""
    with RecordedPhysics() as physics:
        start = time.process_time()
        run_batch(specs)
        seconds = time.process_time() - start
    return seconds, physics


def replayed_stepping(specs: list[EpisodeSpec], physics: RecordedPhysics) -> float:
    """Return run 2's CPU seconds of `Space.step`, checking it ends where run 1 ended."""
    episodes = []
    for spec in specs:
        mission = cached_mission(spec.mission)
        placed = initial_poses(mission, [spec.seed])
        episodes.append(EpisodeSpace(mission.arena, placed.position_m[0], placed.yaw_rad[0],
                                     spec.substeps))
    seconds = 0.0
    for linear, angular in physics.velocities:
        set_velocities(episodes, linear, angular)
        seconds += bare_stepping(episodes)
    final, _ = plain_poses(episodes)
    assert physics.last is not None
    if final.tobytes() != physics.last[0].tobytes():
        raise SystemExit('the plain pymunk replay ended elsewhere than the full stack')
    return seconds


def main(argv: list[str] | None = None) -> int:
    """Print the side-by-side figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--method', default='maple')
    parser.add_argument('--mission', default='foraging')
    parser.add_argument('--episodes', type=int, default=64)
    parser.add_argument('--substeps', type=int, default=DESIGN_SUBSTEPS)
    parser.add_argument('--repeats', type=int, default=1)
    args = parser.parse_args(argv)
    specs = sampled_specs(args.method, args.mission, args.episodes, args.substeps)
    run_batch(specs[:2])  # load the kernels before timing
    print(f'{args.method} on {args.mission}, {args.episodes} sampled episodes in one batch, '
          f'{args.substeps} sub-steps, CPU seconds per episode')
    print(f'{"full stack":>11} {"physics calls":>14} {"bare pymunk":>12} {"ratio":>6}')
    for _ in range(args.repeats):
        total, physics = full_stack(specs)
        bare = replayed_stepping(specs, physics)
        count = len(specs)
        print(f'{total / count:>11.4f} {physics.seconds / count:>14.4f} {bare / count:>12.4f} '
              f'{total / bare:>6.2f}')
    print(f'target: full stack / bare pymunk <= {TARGET_RATIO}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
