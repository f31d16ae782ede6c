"""Evaluates candidates on tasks by running episodes, answering from the journal when it can.

This is the race's `evaluate` callable: candidates become control software, tasks become
episode seeds (common random numbers: every candidate of a call plays the same seeds), the
cost is minus the score, and every new evaluation is journaled before it is returned.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
import time

import numpy as np
from numpy.typing import NDArray

from maple_design.backends.backend import Backend
from maple_design.design.journal import Journal, JournalEntry, JournalError
from maple_design.episodes.spec import EpisodeSpec
from maple_sim.physics.space import DEFAULT_SUBSTEPS


@dataclass(frozen=True)
class Evaluee:
    """Something to evaluate: its id in the run, the iteration asking, and its software."""

    id: int
    iteration: int
    software: str


@dataclass(frozen=True)
class EpisodeSetup:
    """How tasks become episodes: the mission, module profile, batch size and physics sub-steps."""

    mission: str
    profile: str
    batch_size: int = 16
    substeps: int = DEFAULT_SUBSTEPS


class JournaledEvaluator:
    """Scores evaluees on tasks through episodes and the journal.

    Attributes:
        simulated: episodes actually run (not answered from the journal).
    """

    def __init__(self, journal: Journal, setup: EpisodeSetup, pool: Backend,
                 on_evaluated: Callable[[int], None] | None = None) -> None:
        """Evaluate with episodes of `setup` on `pool`, journaling into `journal`.

        `on_evaluated` is told how many evaluations each call answered (journaled or run).
        """
        self.journal, self.setup, self.pool = journal, setup, pool
        self._on_evaluated = on_evaluated
        self.simulated = 0

    def scores(self, evaluees: Sequence[Evaluee], tasks: Sequence[object]) -> NDArray[np.float64]:
        """Return (len(evaluees), len(tasks)) scores; tasks have .index, .instance and .seed."""
        scores = np.full((len(evaluees), len(tasks)), np.nan)
        missing = []
        for i, evaluee in enumerate(evaluees):
            for j, task in enumerate(tasks):
                entry = self.journal.lookup(evaluee.id, task.index)
                if entry is None:
                    missing.append((i, j))
                    continue
                if entry.software != evaluee.software or entry.seed != task.seed:
                    raise JournalError(f'{self.journal.path}: candidate {evaluee.id} on task '
                                       f'{task.index} differs from the journaled evaluation')
                scores[i, j] = entry.score
        if missing:
            self._simulate(evaluees, tasks, missing, scores)
        if self._on_evaluated is not None:
            self._on_evaluated(scores.size)
        return scores

    def _simulate(self, evaluees: Sequence[Evaluee], tasks: Sequence[object],
                  missing: list[tuple[int, int]], scores: NDArray[np.float64]) -> None:
        specs = [EpisodeSpec(self.setup.mission, tasks[j].seed, evaluees[i].software,
                             self.setup.profile, self.setup.substeps) for i, j in missing]
        started = time.monotonic()
        results = self.pool.run(specs, batch_size=self.setup.batch_size)
        per_episode = (time.monotonic() - started) / len(specs)
        entries = []
        for (i, j), result in zip(missing, results, strict=True):
            scores[i, j] = result.score
            evaluee, task = evaluees[i], tasks[j]
            entries.append(JournalEntry(evaluee.id, task.index, task.instance, task.seed,
                                        evaluee.iteration, evaluee.software, result.score,
                                        per_episode))
        self.journal.record(entries)
        self.simulated += len(specs)
