"""One elitist F-race (irace 3.5 `elitist_race`), pure given an `evaluate` callable.

As irace 3.5 races (docs/reference-model.md, "The race", which sums it up): tasks are
visited in the given order; at each task every alive candidate without a result on it is run
(elites reuse their stored results). After task t, if t >= firstTest and t % eachTest == 0, the
elimination test (`statistics.elimination_test`) runs on tasks 1..t and the alive candidates;
elites stay alive while they still have stored results ahead in the task list. Before a task,
once the list has passed every task some candidate already had a result on, and at multiples of
eachTest, the race stops at N_min survivors, when the budget cannot reach the next test, or after
elitistLimit consecutive tests without elimination.

A race may also `foresee`: before each call of `evaluate`, it names the runs it would ask next
if nobody were eliminated, so that an evaluator can run some of them in the same batch and
answer later calls from them. The race itself never sees a result before it asks for it, so
what it does is the same with or without foresight.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
import enum
import math
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from maple_design.race.candidates import Candidate, Task
from maple_design.race.settings import Settings
from maple_design.race.statistics import elimination_test, friedman_ranks

Evaluate = Callable[[Sequence[Candidate], Sequence[Task]], NDArray[np.float64]]
Results = Mapping[tuple[int, int], float]
Foresee = Callable[[Iterator[tuple[Candidate, Task]]], None]
"""Told, before a call of `evaluate`, the runs that may come next (see `upcoming_runs`)."""


class RaceError(RuntimeError):
    """`evaluate` returned costs of the wrong shape or NaN."""


@enum.unique
class RaceStop(enum.Enum):
    """Why a race ended."""

    MIN_SURVIVORS = 'alive <= minimum survivors'
    BUDGET = 'no budget to reach the next test'
    ELITIST_LIMIT = 'elitistLimit tests in a row without elimination'
    TASKS_EXHAUSTED = 'all tasks used'


@dataclass(frozen=True)
class Evaluation:
    """One target run requested by a race.

    Attributes:
        iteration: j. candidate: candidate id. task: the (instance, seed) task. cost: minimised.
    """

    iteration: int
    candidate: int
    task: Task
    cost: float


@dataclass(frozen=True)
class RaceResult:
    """What a race leaves behind.

    Attributes:
        ranked: the alive candidates in irace's `.RANK.` order, best first.
        results: all results, earlier ones included: (candidate id, task index) -> cost.
        evaluations: the runs of this race, in the order they were requested.
        used: target runs of this race.
        tasks_visited: how many tasks of the list the race went through.
        stop: why it ended.
        rejected: candidates dropped for an infinite cost.
    """

    ranked: tuple[Candidate, ...]
    results: Results
    evaluations: tuple[Evaluation, ...]
    used: int
    tasks_visited: int
    stop: RaceStop
    rejected: tuple[Candidate, ...]


@dataclass
class _State:
    """The mutable state of one race, local to `run_race`."""

    candidates: tuple[Candidate, ...]
    results: dict[tuple[int, int], float]
    alive: list[bool]
    protection: list[int]
    seen_through: int
    used: int = 0
    no_elimination: int = 0
    evaluations: list[Evaluation] = field(default_factory=list)
    rejected: list[Candidate] = field(default_factory=list)

    def alive_indices(self) -> list[int]:
        return [i for i, a in enumerate(self.alive) if a]

    def seen_tasks_covered(self, seen: Sequence[Task], each_test: int) -> bool:
        """Whether every seen task has a result of an alive candidate, in whole test blocks.

        irace's `all_elite_instances_evaluated`: the race may stop only then. Alive elites
        cover the tasks of earlier races, so a race can stop before it has gone through them.
        """
        alive = self.alive_indices()
        has = np.array([[(self.candidates[i].id, t.index) in self.results for i in alive]
                        for t in seen], dtype=bool).reshape(len(seen), len(alive))
        return bool(has.any(axis=1).all() and (has.sum(axis=0) % each_test == 0).all())

    def pending(self, task: Task) -> list[int]:
        return [i for i in self.alive_indices()
                if (self.candidates[i].id, task.index) not in self.results]


def _start(candidates: Sequence[Candidate], tasks: Sequence[Task], results: Results) -> _State:
    has = [[(c.id, t.index) in results for t in tasks] for c in candidates]
    seen_positions = [p + 1 for p in range(len(tasks)) if any(row[p] for row in has)]
    return _State(tuple(candidates), dict(results), [True] * len(candidates),
                  [sum(row) for row in has], max(seen_positions, default=0))


def _stop_before(state: _State, tasks: Sequence[Task], position: int, budget: int,
                 min_survivors: int, settings: Settings) -> RaceStop | None:
    """The checks before running the task at `position` (1-based); None: go on."""
    seen = tasks[:max(state.seen_through, position - 1)]
    if (position - 1) % settings.each_test or not state.seen_tasks_covered(
            seen, settings.each_test):
        return None
    task = tasks[position - 1]
    if len(state.alive_indices()) <= min_survivors:
        return RaceStop.MIN_SURVIVORS
    if state.used + len(state.pending(task)) * settings.each_test > budget:
        return RaceStop.BUDGET
    limited = settings.elitist and settings.elitist_limit != 0
    if limited and state.no_elimination >= settings.elitist_limit:
        return RaceStop.ELITIST_LIMIT
    return None


def upcoming_runs(state: _State, ahead: Sequence[Task], left: int
                  ) -> Iterator[tuple[Candidate, Task]]:
    """Yield the runs on the tasks `ahead` that the race asks for if nobody is eliminated.

    In the race's order: task by task, the alive candidates without a result on it; never
    more than `left`, the budget left once the current task has run. Read during the call.
    """
    for task in ahead:
        for i in state.pending(task):
            if left <= 0:
                return
            left -= 1
            yield state.candidates[i], task


def _run_task(state: _State, task: Task, pending: list[int], evaluate: Evaluate,
              iteration: int) -> None:
    for i in range(len(state.candidates)):
        if (state.candidates[i].id, task.index) in state.results and state.protection[i] > 0:
            state.protection[i] -= 1
    if not pending:
        return
    chosen = [state.candidates[i] for i in pending]
    costs = np.asarray(evaluate(chosen, (task,)), dtype=np.float64)
    if costs.shape != (len(chosen), 1) or np.isnan(costs).any():
        raise RaceError(f'evaluate returned costs of shape {costs.shape} (NaN: '
                        f'{bool(np.isnan(costs).any())}); expected ({len(chosen)}, 1), no NaN')
    state.used += len(chosen)
    for i, candidate, cost in zip(pending, chosen, costs[:, 0], strict=True):
        state.results[(candidate.id, task.index)] = float(cost)
        state.evaluations.append(Evaluation(iteration, candidate.id, task, float(cost)))
        if math.isinf(cost):
            state.alive[i] = False
            state.rejected.append(candidate)


def _cost_matrix(state: _State, indices: Sequence[int], tasks: Sequence[Task]
                 ) -> NDArray[np.float64]:
    """(len(tasks), len(indices)) float64 costs; NaN where a result is missing."""
    return np.array([[state.results.get((state.candidates[i].id, t.index), math.nan)
                      for i in indices] for t in tasks], dtype=np.float64).reshape(
                          len(tasks), len(indices))


def _test(state: _State, tasks: Sequence[Task], position: int, settings: Settings) -> None:
    before = state.alive_indices()
    outcome = elimination_test(_cost_matrix(state, before, tasks[:position]), settings.alpha)
    for i, survives in zip(before, outcome.alive, strict=True):
        state.alive[i] = bool(survives) or state.protection[i] > 0
    if len(state.alive_indices()) < len(before):
        state.no_elimination = 0
    elif position > settings.first_test and not any(state.protection):
        state.no_elimination += 1


def _test_due(state: _State, position: int, settings: Settings) -> bool:
    return (position >= settings.first_test and position % settings.each_test == 0
            and len(state.alive_indices()) > 1)


def overall_ranking(state: _State, tasks: Sequence[Task]) -> tuple[Candidate, ...]:
    """Alive candidates, most results first, then by Friedman rank sum on complete rows."""
    alive = state.alive_indices()
    counts = {i: sum((state.candidates[i].id, t.index) in state.results for t in tasks)
              for i in alive}
    keys = {}
    for count in set(counts.values()):
        group = [i for i in alive if counts[i] == count]
        costs = _cost_matrix(state, group, tasks)
        complete = costs[~np.isnan(costs).any(axis=1)]
        sums = friedman_ranks(complete).sum(axis=0) if len(complete) else np.zeros(len(group))
        keys.update({i: (-count, float(s), i) for i, s in zip(group, sums, strict=True)})
    return tuple(state.candidates[i] for i in sorted(alive, key=keys.__getitem__))


def run_race(candidates: Sequence[Candidate], tasks: Sequence[Task], results: Results,
             budget: int, min_survivors: int, settings: Settings, evaluate: Evaluate,
             iteration: int, foresee: Foresee | None = None) -> RaceResult:
    """Race `candidates` over `tasks` (irace 3.5 elitist race).

    Args:
        candidates: elites first (best first), then the new candidates.
        tasks: the race's task order (for j >= 2: new tasks, old ones, then further unseen).
        results: stored results, (candidate id, task index) -> cost; elites reuse theirs.
        budget: B_j, target runs this race may use.
        min_survivors: N_min.
        settings: firstTest, eachTest, confidence, elitist, elitistLimit.
        evaluate: `evaluate(candidates, tasks)` -> (len(candidates), len(tasks)) costs; called
            with one task at a time and every candidate that needs it (common random numbers).
        iteration: j, recorded with every evaluation.
        foresee: if given, called before each call of `evaluate` with `upcoming_runs`.

    Returns:
        The race result.

    Raises:
        RaceError: if `evaluate` returns the wrong shape or NaN.
    """
    state = _start(candidates, tasks, results)
    stop, visited = RaceStop.TASKS_EXHAUSTED, len(tasks)
    for position, task in enumerate(tasks, start=1):
        reason = _stop_before(state, tasks, position, budget, min_survivors, settings)
        if reason is not None:
            stop, visited = reason, position - 1
            break
        pending = state.pending(task)
        if foresee is not None and pending:
            foresee(upcoming_runs(state, tasks[position:], budget - state.used - len(pending)))
        _run_task(state, task, pending, evaluate, iteration)
        if _test_due(state, position, settings):
            _test(state, tasks, position, settings)
    return RaceResult(overall_ranking(state, tasks[:visited]), MappingProxyType(state.results),
                      tuple(state.evaluations), state.used, visited, stop,
                      tuple(state.rejected))
