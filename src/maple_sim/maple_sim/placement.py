"""Initial poses of the swarm: uniform in the mission's placement disc, no overlap.

The scheme is the reference's (docs/reference-model.md, "Missions").

The rejection scheme, a pure function of the episode seed:

- Robots are placed one after another, robot 0 first.
- Attempt a (a = 0, 1, 2, ...) for robot k takes u = uniform(seed, PLACEMENT_POSITION,
  robot=k, step=0, draw=2a) and v = the same with draw=2a + 1, and proposes the centre
  c + R * sqrt(u) * (cos 2 pi v, sin 2 pi v), uniform in the disc (c, R).
- The first attempt whose body (radius 0.035 m) touches neither a wall's inner face nor an
  already placed robot is kept. After `MAX_ATTEMPTS` failures the placement fails, as the
  reference's `MoveRobots` does after 1000 tries.
- The heading of robot k is 2 pi * uniform(seed, PLACEMENT_HEADING, robot=k, step=0) - pi.

An episode's poses depend only on its seed and mission: attempts are tried in chunks across a
batch, but the kept attempt is always the first valid one, so a batch of B equals B runs of 1.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from maple_controller.randomness import check_seed, Stream, uniform
from maple_sim.arena.mission import Mission
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.poses import RobotPoses

MAX_ATTEMPTS = 1000
"""Proposals per robot before the placement is declared impossible (the reference's limit)."""

_ATTEMPTS_PER_ROUND = 16  # proposals evaluated at once; changes speed, never the result


class PlacementError(RuntimeError):
    """No free position was found for a robot within `MAX_ATTEMPTS` proposals."""


def initial_poses(mission: Mission, seeds: Sequence[int] | NDArray[np.integer]) -> RobotPoses:
    """Return the initial pose of every robot of every episode.

    Args:
        mission: gives the number of robots N, the placement disc and the walls.
        seeds: (B,) episode seeds, integers in [0, 2**64 - 1].

    Returns:
        Poses with position_m (B, N, 2) float64 metres and yaw_rad (B, N) in [-pi, pi).

    Raises:
        SeedError: on a seed that is not a non-negative 64-bit integer.
        PlacementError: if a robot finds no free position (a too crowded mission).
    """
    seed_array = np.array([check_seed(seed, f'seeds[{i}]') for i, seed in enumerate(seeds)],
                          dtype=np.uint64)
    num_episodes = seed_array.shape[0]
    positions = np.zeros((num_episodes, mission.num_robots, 2))
    for robot in range(mission.num_robots):
        positions[:, robot] = _place_robot(mission, seed_array, robot, positions[:, :robot])
    robots = np.arange(mission.num_robots)
    heading_u = uniform(seed_array[:, None], Stream.PLACEMENT_HEADING, robots[None, :], 0)
    return RobotPoses(position_m=positions, yaw_rad=2.0 * np.pi * heading_u - np.pi)


def _place_robot(mission: Mission, seeds: NDArray[np.uint64], robot: int,
                 placed: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return (B, 2) the first free proposal for `robot` in each episode."""
    result = np.zeros((seeds.shape[0], 2))
    pending = np.arange(seeds.shape[0])
    for first in range(0, MAX_ATTEMPTS, _ATTEMPTS_PER_ROUND):
        attempts = np.arange(first, min(first + _ATTEMPTS_PER_ROUND, MAX_ATTEMPTS))
        candidates = proposals(mission, seeds[pending], robot, attempts)
        free = _is_free(mission, candidates, placed[pending])
        found = free.any(axis=1)
        chosen = free.argmax(axis=1)
        result[pending[found]] = candidates[found, chosen[found]]
        pending = pending[~found]
        if pending.size == 0:
            return result
    raise PlacementError(
        f'mission {mission.name!r}: no free position for robot {robot} after {MAX_ATTEMPTS} '
        f'attempts (seed {int(seeds[pending[0]])}); the placement disc is too crowded')


def proposals(mission: Mission, seeds: NDArray[np.uint64], robot: int,
              attempts: NDArray[np.int64]) -> NDArray[np.float64]:
    """Return the proposed centres of attempts `attempts` of `robot` (see the module doc).

    Args:
        mission: gives the placement disc.
        seeds: (B,) uint64 episode seeds.
        robot: robot index k.
        attempts: (A,) attempt indices a >= 0.

    Returns:
        (B, A, 2) float64 positions, metres, uniform in the placement disc.
    """
    disc = mission.placement_disc
    radius_u = uniform(seeds[:, None], Stream.PLACEMENT_POSITION, robot, 0, 2 * attempts[None])
    angle_u = uniform(seeds[:, None], Stream.PLACEMENT_POSITION, robot, 0,
                      2 * attempts[None] + 1)
    radius = disc.radius_m * np.sqrt(radius_u)
    angle = 2.0 * np.pi * angle_u
    offsets = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=-1)
    return np.asarray(disc.center_m) + offsets


def _is_free(mission: Mission, candidates: NDArray[np.float64],
             placed: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Return (B, A) whether each (B, A, 2) candidate clears the walls and the (B, k, 2) placed."""
    wall_clearance = mission.arena.inner_boundary.signed_distances_m(candidates).min(axis=-1)
    free = wall_clearance >= EPUCK_RADIUS_M
    if placed.shape[1] > 0:
        gaps = candidates[:, :, None, :] - placed[:, None, :, :]
        squared = np.einsum('bakj,bakj->bak', gaps, gaps)
        free &= (squared >= (2.0 * EPUCK_RADIUS_M) ** 2).all(axis=-1)
    return free
