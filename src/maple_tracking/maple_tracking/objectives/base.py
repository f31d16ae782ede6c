"""The objective protocol: a mission's score, computed from tracked poses, batched over episodes.

These are the reference's loop functions without the simulator: an objective sees only what
the overhead camera sees (robot centres), step after step, and keeps its memory in an explicit
state value that `update` returns.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from maple_sim.arena.geometry import Region


class ObjectiveError(ValueError):
    """A mission whose objective is unknown or badly parameterised. Names mission and field."""


@dataclass(frozen=True, eq=False)
class ObjectiveState:
    """What an objective remembers between steps.

    Attributes:
        score: (B,) float64, the objective so far (the final score after the last step).
        loaded: (B, N) bool, per-robot memory (foraging: carrying an item).
    """

    score: NDArray[np.float64]
    loaded: NDArray[np.bool_]


class Objective(Protocol):
    """A mission objective (docs/reference-model.md, "Missions")."""

    name: str

    def initial_state(self, num_episodes: int, num_robots: int) -> ObjectiveState:
        """Return the state before the first step: score 0, nothing remembered."""
        ...

    def update(self, state: ObjectiveState, position_m: NDArray[np.float64]) -> ObjectiveState:
        """Return the state after a control step whose robot centres are `position_m` (B, N, 2)."""
        ...


def empty_state(num_episodes: int, num_robots: int) -> ObjectiveState:
    """Return a zero score and no per-robot memory for B episodes of N robots."""
    return ObjectiveState(score=np.zeros(num_episodes),
                          loaded=np.zeros((num_episodes, num_robots), dtype=bool))


def inside_any(regions: tuple[Region, ...], position_m: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Return (B, N) bool: is each centre inside at least one of `regions`."""
    inside = np.zeros(position_m.shape[:-1], dtype=bool)
    for region in regions:
        inside |= region.contains(position_m)
    return inside
