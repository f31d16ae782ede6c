"""FORAGING: items carried from the sources to the nest (docs/reference-model.md, "Missions").

Every step (the reference's `PostStep`): a robot whose centre is in a source becomes loaded;
a robot whose centre is in the nest delivers its load (0 or 1) and becomes unloaded. The score
is the number of items delivered; trips are unlimited.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from maple_sim.arena.geometry import Region
from maple_tracking.objectives.base import empty_state, inside_any, ObjectiveState


def foraging_step(sources: tuple[Region, ...], nest: Region, state: ObjectiveState,
                  position_m: NDArray[np.float64]) -> ObjectiveState:
    """Return the state after one step of pick-ups and deliveries.

    Args:
        sources: the item sources.
        nest: where items are delivered.
        state: loads and items delivered so far, (B, N) and (B,).
        position_m: (B, N, 2) robot centres, metres.
    """
    loaded = state.loaded | inside_any(sources, position_m)
    delivering = loaded & nest.contains(position_m)
    return ObjectiveState(score=state.score + delivering.sum(axis=-1),
                          loaded=loaded & ~delivering)


@dataclass(frozen=True)
class Foraging:
    """The foraging objective with its sources and nest."""

    sources: tuple[Region, ...]
    nest: Region
    name: str = 'foraging'

    def initial_state(self, num_episodes: int, num_robots: int) -> ObjectiveState:
        """Return no items delivered and every robot unloaded."""
        return empty_state(num_episodes, num_robots)

    def update(self, state: ObjectiveState, position_m: NDArray[np.float64]) -> ObjectiveState:
        """Return the state after this step's pick-ups and deliveries."""
        return foraging_step(self.sources, self.nest, state, position_m)
