"""Evaluate several arenas in one pymunk Space: is each episode bit-identical, and is it faster?

Run: `ros2_ws/enter python bench/bench_shared_space.py [--steps 300] [--episodes 8]`.

The answer that made `BatchSimulation` keep one Space per episode (ros2-pypi-notes, pymunk
section, left the question open). Three layouts of B foraging episodes are stepped with the
same keyed random wheel speeds and compared, pose for pose, with each episode alone in its
own Space:

1. arenas side by side, 8 m apart (arbitrary offsets);
2. arenas 4096 m apart (a power of two, so the translation itself is exact), poses read
   relative to each arena's origin;
3. every arena at the origin, kept apart by collision filters (one category per episode).

Then the bare stepping time per episode of each layout, with every robot driving straight
(the swarm piles up against the walls, the costliest case), against one Space per episode.
Uses `physics.space`'s builders (`wall_shape`, `add_robot`) so the bodies are built exactly as
EpisodeSpace builds them.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pymunk

from maple_controller.randomness import Stream, uniform
from maple_sim.arena.geometry import WallBox
from maple_sim.arena.mission import load_mission, Mission
from maple_sim.physics.epuck import body_velocity
from maple_sim.physics.space import add_robot, wall_shape
from maple_sim.placement import initial_poses

SUBSTEPS = 10


class Arena:
    """One episode's walls and robots in a (possibly shared) Space, at an origin offset."""

    def __init__(self, space: pymunk.Space, mission: Mission, seed: int,
                 origin_m: tuple[float, float], category: int | None) -> None:
        self.origin = np.asarray(origin_m, dtype=np.float64)
        self.seed = seed
        shapes_before = set(space.shapes)
        for box in mission.arena.wall_boxes():
            moved = WallBox((box.center_m[0] + origin_m[0], box.center_m[1] + origin_m[1]),
                            box.yaw_rad, box.length_m, box.thickness_m)
            space.add(wall_shape(space.static_body, moved))
        placed = initial_poses(mission, [seed])
        self.robots = [add_robot(space, position + self.origin, float(yaw))
                       for position, yaw in zip(placed.position_m[0], placed.yaw_rad[0],
                                                strict=True)]
        if category is not None:
            only_own = pymunk.ShapeFilter(categories=1 << category, mask=1 << category)
            for shape in set(space.shapes) - shapes_before:
                shape.filter = only_own

    def drive(self, wheel_speeds_m_s: np.ndarray) -> None:
        """Set the control bodies' velocities from (N, 2) wheel speeds (per-body loop)."""
        yaw = np.remainder(np.array([body.angle for body, _ in self.robots]) + np.pi,
                           2.0 * np.pi) - np.pi
        linear, angular = body_velocity(wheel_speeds_m_s, yaw)
        for (_, control), velocity, turn in zip(self.robots, linear, angular, strict=True):
            control.velocity = float(velocity[0]), float(velocity[1])
            control.angular_velocity = float(turn)

    def poses(self) -> np.ndarray:
        """Return (N, 3) x, y relative to the arena's origin, and angle."""
        return np.array([[body.position.x - self.origin[0], body.position.y - self.origin[1],
                          body.angle] for body, _ in self.robots])


def random_speeds(seed: int, step: int, num_robots: int) -> np.ndarray:
    """Return (N, 2) keyed random wheel speeds, held for 7 steps."""
    draw = uniform(np.uint64(seed), Stream.EVOLUTION, np.arange(num_robots)[:, None],
                   step // 7, np.arange(2)[None, :])
    return 0.12 * (2.0 * draw - 1.0)


def play(mission: Mission, seeds: list[int], origins: list[tuple[float, float]],
         filtered: bool, steps: int, straight: bool = False) -> tuple[list, float]:
    """Return per step the (B, N, 3) poses and the seconds spent in Space.step."""
    space = pymunk.Space()
    arenas = [Arena(space, mission, seed, origin, b if filtered else None)
              for b, (seed, origin) in enumerate(zip(seeds, origins, strict=True))]
    trace, stepping = [], 0.0
    for step in range(steps):
        for arena in arenas:
            arena.drive(np.full((mission.num_robots, 2), 0.12) if straight
                        else random_speeds(arena.seed, step, mission.num_robots))
        start = time.perf_counter()
        for _ in range(SUBSTEPS):
            space.step(0.1 / SUBSTEPS)
        stepping += time.perf_counter() - start
        trace.append([arena.poses() for arena in arenas])
    return trace, stepping


def first_divergence(shared: list, alone: list[list], episode: int) -> int | None:
    """Return the first step where the shared layout's episode differs from it alone."""
    for step, (together, single) in enumerate(zip(shared, alone, strict=True)):
        if together[episode].tobytes() != single[0].tobytes():
            return step
    return None


def main() -> None:
    """Print, per layout, the first divergent step of each episode and the stepping time."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--steps', type=int, default=300)
    parser.add_argument('--episodes', type=int, default=8)
    args = parser.parse_args()
    mission, seeds = load_mission('foraging'), list(range(1, args.episodes + 1))
    layouts = {
        '8 m apart': ([(8.0 * (b % 8), 8.0 * (b // 8)) for b in seeds], False),
        '4096 m apart': ([(4096.0 * (b % 8), 4096.0 * (b // 8)) for b in seeds], False),
        'origin + filters': ([(0.0, 0.0)] * len(seeds), True),
    }
    alone = [play(mission, [seed], [(0.0, 0.0)], False, args.steps) for seed in seeds]
    alone_time = sum(play(mission, [seed], [(0.0, 0.0)], False, args.steps, True)[1]
                     for seed in seeds) / len(seeds) * 1200 / args.steps
    print(f'{len(seeds)} foraging episodes, {args.steps} steps, {SUBSTEPS} sub-steps')
    print(f'one Space per episode: {alone_time:.4f} s of Space.step per 1200-step episode')
    for name, (origins, filtered) in layouts.items():
        shared, _ = play(mission, seeds, origins, filtered, args.steps)
        _, seconds = play(mission, seeds, origins, filtered, args.steps, True)
        diverged = [first_divergence(shared, alone[b][0], b) for b in range(len(seeds))]
        per_episode = seconds / len(seeds) * 1200 / args.steps
        print(f'{name:>17}: first divergent step per episode {diverged}; '
              f'{per_episode:.4f} s/episode ({per_episode / alone_time:.2f}x one per Space)')


if __name__ == '__main__':
    main()
