"""What an episode is (mission, seed, control software, profile) and what it yields, as values."""

from __future__ import annotations

from dataclasses import dataclass

from maple_sim.physics.chipmunk import ChipmunkSettings, REFERENCE_CHIPMUNK
from maple_sim.physics.space import DEFAULT_SUBSTEPS


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode to run: a small value that can be shipped to another process or machine.

    Attributes:
        mission: a shipped mission name or a mission file path.
        seed: the episode seed (placement, noise, the control software's own draws).
        software: the control software as its AutoMoDe string.
        profile: the module profile ('automode' or 'automode-bt-2018').
        substeps: physics sub-steps per control step (10, the reference's, by default).
        chipmunk: Chipmunk's solver iterations, collision slop and spatial index (the
            reference's by default); the batch path plays it, the graph path only the
            reference's.

    Raises:
        TypeError: on `chipmunk` that is not a `ChipmunkSettings` (whose own values are
            checked when it is made).
    """

    mission: str
    seed: int
    software: str
    profile: str = 'automode'
    substeps: int = DEFAULT_SUBSTEPS
    chipmunk: ChipmunkSettings = REFERENCE_CHIPMUNK

    def __post_init__(self) -> None:
        if not isinstance(self.chipmunk, ChipmunkSettings):
            raise TypeError(f'EpisodeSpec.chipmunk must be a ChipmunkSettings, got '
                            f'{self.chipmunk!r}')


@dataclass(frozen=True)
class EpisodeResult:
    """The outcome of one episode.

    Attributes:
        spec: the episode.
        score: the mission's objective after the last step.
    """

    spec: EpisodeSpec
    score: float
