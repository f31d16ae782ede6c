"""AGGREGATION: the fraction of the swarm on the most populated black spot.

The rules are in docs/reference-model.md, "Missions".

The reference scores only at the end (`PostExperiment`): max(N_left, N_right) / N, a robot
counting when its centre is within a spot. Each step's value is that fraction for the poses
of that step, so the value after the last step is the mission's score.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_sim.arena.geometry import Region
from maple_tracking.objectives.base import empty_state, ObjectiveState


def aggregation_score(spots: tuple[Region, ...],
                      position_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return (B,) float64: the largest fraction of the N robots inside one spot.

    Args:
        spots: the black spots (regions).
        position_m: (B, N, 2) robot centres, metres.
    """
    counts = np.stack([spot.contains(position_m).sum(axis=-1) for spot in spots])
    return counts.max(axis=0) / position_m.shape[-2]


@dataclass(frozen=True)
class Aggregation:
    """The aggregation objective over the given spots."""

    spots: tuple[Region, ...]
    name: str = 'aggregation'

    def initial_state(self, num_episodes: int, num_robots: int) -> ObjectiveState:
        """Return a zero score."""
        return empty_state(num_episodes, num_robots)

    def update(self, state: ObjectiveState, position_m: NDArray[np.float64]) -> ObjectiveState:
        """Return the fraction on the most populated spot at this step."""
        return ObjectiveState(score=aggregation_score(self.spots, position_m), loaded=state.loaded)
