"""Evaluates candidates on tasks by running episodes, answering from the journal when it can.

This is the race's `evaluate` callable: candidates become control software, tasks become
episode seeds (common random numbers: every candidate of a call plays the same seeds), the
cost is minus the score, and every new evaluation is journaled before it is returned.

Late in a race a call asks for a few episodes only, and a small batch costs nearly as much
per step as a full one. So the evaluator may be told which runs are likely next (`expect`):
a call that must simulate fewer than `EpisodeSetup.lookahead` episodes runs some of those in
the same batch and keeps their scores aside. A later call that asks for one of them is
answered from there and journals it then, so the journal holds the same evaluations, in the
same order, as without lookahead; a foreseen run nobody asks for is never journaled.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
import itertools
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
    """How tasks become episodes: the mission, module profile, batch size and physics sub-steps.

    `lookahead`: a call simulating fewer episodes is topped up to this many with expected
    runs (0: never).
    """

    mission: str
    profile: str
    batch_size: int = 16
    substeps: int = DEFAULT_SUBSTEPS
    lookahead: int = 0


def _key(evaluee: Evaluee, task: object) -> tuple[int, int]:
    """The journal's key of a run: (candidate id, task index)."""
    return evaluee.id, task.index


class JournaledEvaluator:
    """Scores evaluees on tasks through episodes and the journal.

    Attributes:
        simulated: episodes actually run (not answered from the journal), foreseen ones too.
        foreseen: episodes run ahead because they were expected.
        foreseen_used: those of them a later call asked for.
    """

    def __init__(self, journal: Journal, setup: EpisodeSetup, pool: Backend,
                 on_evaluated: Callable[[int], None] | None = None) -> None:
        """Evaluate with episodes of `setup` on `pool`, journaling into `journal`.

        `on_evaluated` is told how many evaluations each call answered (journaled or run).
        """
        self.journal, self.setup, self.pool = journal, setup, pool
        self._on_evaluated = on_evaluated
        self.simulated = self.foreseen = self.foreseen_used = 0
        self._expected: list[tuple[Evaluee, object]] = []
        self._ahead: dict[tuple[int, int], JournalEntry] = {}

    def expect(self, runs: Iterable[tuple[Evaluee, object]]) -> None:
        """Note the runs (evaluee, task) likely to be asked for next, most likely first.

        Only the next call of `scores` may use them, and only to top up a batch it runs.
        Runs kept aside already are skipped, so at most `lookahead` more than those are read.
        """
        self._expected = []
        for evaluee, task in runs:
            if len(self._expected) >= self.setup.lookahead:
                break
            if _key(evaluee, task) not in self._ahead:
                self._expected.append((evaluee, task))

    def scores(self, evaluees: Sequence[Evaluee], tasks: Sequence[object]) -> NDArray[np.float64]:
        """Return (len(evaluees), len(tasks)) scores; tasks have .index, .instance and .seed."""
        expected, self._expected = self._expected, []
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
            runs = [(evaluees[i], tasks[j]) for i, j in missing]
            entries = self._answer(runs, expected)
            for (i, j), entry in zip(missing, entries, strict=True):
                scores[i, j] = entry.score
            self.journal.record(entries)
        if self._on_evaluated is not None:
            self._on_evaluated(scores.size)
        return scores

    def _answer(self, runs: list[tuple[Evaluee, object]],
                expected: list[tuple[Evaluee, object]]) -> list[JournalEntry]:
        """Return the entries of `runs`: foreseen ones kept aside, the others simulated now."""
        entries: dict[tuple[int, int], JournalEntry] = {}
        to_run = []
        for evaluee, task in runs:
            kept = self._ahead.pop(_key(evaluee, task), None)
            if kept is not None and (kept.software, kept.seed) == (evaluee.software, task.seed):
                entries[_key(evaluee, task)] = kept
            else:
                to_run.append((evaluee, task))
        self.foreseen_used += len(entries)
        if to_run:
            asked = {_key(evaluee, task) for evaluee, task in runs}
            room = max(0, self.setup.lookahead - len(to_run))
            extra = list(itertools.islice(
                (run for run in expected if _key(*run) not in asked
                 and self.journal.lookup(*_key(*run)) is None), room))
            simulated = self._simulate(to_run + extra)
            entries.update(zip([_key(*run) for run in to_run], simulated[:len(to_run)],
                               strict=True))
            self._ahead.update(zip([_key(*run) for run in extra], simulated[len(to_run):],
                                   strict=True))
            self.foreseen += len(extra)
        return [entries[_key(evaluee, task)] for evaluee, task in runs]

    def _simulate(self, runs: list[tuple[Evaluee, object]]) -> list[JournalEntry]:
        """Run the episodes of `runs` in one call of the pool; return their entries."""
        specs = [EpisodeSpec(self.setup.mission, task.seed, evaluee.software,
                             self.setup.profile, self.setup.substeps) for evaluee, task in runs]
        started = time.monotonic()
        results = self.pool.run(specs, batch_size=self.setup.batch_size)
        per_episode = (time.monotonic() - started) / len(specs)
        self.simulated += len(specs)
        return [JournalEntry(evaluee.id, task.index, task.instance, task.seed,
                             evaluee.iteration, evaluee.software, result.score, per_episode)
                for (evaluee, task), result in zip(runs, results, strict=True)]
