"""One elitist race on scripted costs, checked task by task against irace-facts section 1."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from maple_design.race.candidates import Candidate, Task
from maple_design.race.parameter_space import Configuration
from maple_design.race.race import RaceError, RaceStop, run_race
from maple_design.race.settings import Settings


def candidates(ids):
    return tuple(Candidate(i, Configuration(('v',), (i,)), None, 1) for i in ids)


def tasks(count, first=0):
    return tuple(Task(i, i, 1000 + i) for i in range(first, first + count))


class Scripted:
    """Costs from a function of (candidate id, task index); records every call."""

    def __init__(self, cost):
        self.cost, self.calls = cost, []

    def __call__(self, cands, task_list):
        self.calls.append(([c.id for c in cands], [t.index for t in task_list]))
        return np.array([[self.cost(c.id, t.index) for t in task_list] for c in cands], float)


SETTINGS = Settings(max_experiments=10_000)


def test_no_test_before_first_test_then_the_critical_difference_eliminates():
    # ten candidates, same order on every task: rank sums 5, 10, ..., 50; n A - sum R^2 = 0, so
    # CD = 0 and after task 5 only the best survives; alive 1 <= N_min stops before task 6.
    evaluate = Scripted(lambda c, t: float(c))
    race = run_race(candidates(range(1, 11)), tasks(20), {}, 1000, 2, SETTINGS, evaluate, 1)
    assert [len(ids) for ids, _ in evaluate.calls] == [10] * 5
    assert [ts for _, ts in evaluate.calls] == [[0], [1], [2], [3], [4]]  # one task per call
    assert race.stop is RaceStop.MIN_SURVIVORS and race.tasks_visited == 5
    assert [c.id for c in race.ranked] == [1] and race.used == 50


def elite_race(min_survivors: int):
    """Elite 99 has results on old tasks 0..4 and is worst everywhere; the race visits new
    task 5 first, then the old tasks 0..4, then unseen 6, 7, ..."""
    old = {(99, t): 100.0 for t in range(5)}
    evaluate = Scripted(lambda c, t: 100.0 if c == 99 else float(c))
    order = tasks(1, 5) + tasks(5) + tasks(10, 6)
    race = run_race(candidates([99, 1, 2, 3, 4, 5]), order, old, 1000, min_survivors, SETTINGS,
                    evaluate, 2)
    # position 1 (task 5): everyone runs, the elite included
    assert evaluate.calls[0] == ([99, 1, 2, 3, 4, 5], [5])
    # then the old tasks: only new candidates run; 99 reuses its results
    assert all(99 not in ids for ids, _ in evaluate.calls[1:])
    assert race.results[(99, 0)] == 100.0
    return race, evaluate


def test_elites_reuse_their_results_and_are_protected_until_their_last_old_task():
    # N_min = 1. The test at position 5 (CD = 0) drops 2..5 and would drop 99, but 99 still has
    # task 4 ahead; the test at position 6 drops 99 (its protection is over, it is dominated).
    race, evaluate = elite_race(min_survivors=1)
    assert [ts for _, ts in evaluate.calls[1:6]] == [[0], [1], [2], [3], [4]]
    assert evaluate.calls[5] == ([1], [4])
    assert [c.id for c in race.ranked] == [1]
    assert race.stop is RaceStop.MIN_SURVIVORS and race.tasks_visited == 6
    assert race.used == 6 + 5 * 4 + 1


def test_a_race_may_stop_among_the_old_tasks_once_alive_elites_cover_them():
    # N_min = 2. After the test at position 5 the alive are 1 and the protected elite 99,
    # whose results cover old task 4: irace 3.5 stops there (alive <= N_min and every seen
    # task has a result of an alive configuration), without running task 4.
    race, evaluate = elite_race(min_survivors=2)
    assert [ts for _, ts in evaluate.calls[1:]] == [[0], [1], [2], [3]]
    assert race.stop is RaceStop.MIN_SURVIVORS and race.tasks_visited == 5
    assert [c.id for c in race.ranked] == [1, 99]  # same counts on the 5 visited: rank sums
    assert race.used == 6 + 5 * 4


def test_elitist_limit_stops_after_two_tests_without_elimination():
    # all costs tied: never significant. Tests at 5 (not counted: t = firstTest), 6 and 7
    # (counted); before task 8 the counter is 2 = elitistLimit.
    evaluate = Scripted(lambda c, t: 1.0)
    race = run_race(candidates(range(1, 6)), tasks(30), {}, 1000, 2, SETTINGS, evaluate, 1)
    assert race.stop is RaceStop.ELITIST_LIMIT and race.tasks_visited == 7
    assert race.used == 35 and len(race.ranked) == 5
    unlimited = Settings(max_experiments=10_000, elitist_limit=0)
    race = run_race(candidates(range(1, 6)), tasks(12), {}, 1000, 2, unlimited,
                    Scripted(lambda c, t: 1.0), 1)
    assert race.stop is RaceStop.TASKS_EXHAUSTED and race.tasks_visited == 12


def test_the_race_stops_when_the_budget_cannot_reach_the_next_test():
    # 5 candidates, B_j = 27: 25 used after 5 tasks, 25 + 5 * eachTest > 27 before task 6
    race = run_race(candidates(range(1, 6)), tasks(30), {}, 27, 2, SETTINGS,
                    Scripted(lambda c, t: 1.0), 1)
    assert race.stop is RaceStop.BUDGET and race.used == 25 and race.tasks_visited == 5


def test_infinite_costs_reject_a_candidate_at_once():
    evaluate = Scripted(lambda c, t: np.inf if c == 2 else 1.0)
    race = run_race(candidates(range(1, 6)), tasks(6), {}, 1000, 2,
                    Settings(max_experiments=10_000, elitist_limit=0), evaluate, 1)
    assert [c.id for c in race.rejected] == [2]
    assert all(2 not in ids for ids, _ in evaluate.calls[1:])
    assert 2 not in [c.id for c in race.ranked]


def test_a_wrong_shape_or_nan_from_evaluate_is_an_error():
    with pytest.raises(RaceError, match='expected'):
        run_race(candidates([1, 2]), tasks(5), {}, 100, 1, SETTINGS,
                 lambda cands, ts: np.zeros((1, 1)), 1)
    with pytest.raises(RaceError, match='NaN'):
        run_race(candidates([1, 2]), tasks(5), {}, 100, 1, SETTINGS,
                 lambda cands, ts: np.full((len(cands), 1), np.nan), 1)


def test_final_ranking_puts_more_results_first_then_rank_sums():
    # candidate 3 was rejected after task 0; 1 and 2 tie on count, 2 has the lower costs
    evaluate = Scripted(lambda c, t: {1: 2.0, 2: 1.0, 3: np.inf}[c])
    race = run_race(candidates([1, 2, 3]), tasks(3), {}, 100, 1,
                    Settings(max_experiments=10_000, first_test=5), evaluate, 1)
    assert [c.id for c in race.ranked] == [2, 1]
    assert race.stop is RaceStop.TASKS_EXHAUSTED


def test_a_race_is_a_pure_function_of_its_inputs():
    rng_costs = np.random.default_rng(0).normal(size=(20, 40))
    args = (candidates(range(1, 21)), tasks(40), {}, 400, 3, SETTINGS)
    first = run_race(*args, Scripted(lambda c, t: rng_costs[c - 1, t]), 1)
    again = run_race(*args, Scripted(lambda c, t: rng_costs[c - 1, t]), 1)
    assert first == again


class Foreseen:
    """Records what the race foresees before each call (the first `limit` runs of each)."""

    def __init__(self, limit):
        self.limit, self.calls = limit, []

    def __call__(self, runs):
        self.calls.append([(c.id, t.index) for c, t in itertools.islice(runs, self.limit)])


def test_the_race_foresees_the_runs_it_would_ask_next_if_nobody_were_eliminated():
    # elite 99 has results on old tasks 0..1; order: new task 5, old 0, 1, then unseen 6..
    old = {(99, t): 9.0 for t in range(2)}
    order = tasks(1, 5) + tasks(2) + tasks(5, 6)
    evaluate, foresee = Scripted(lambda c, t: float(c)), Foreseen(7)
    run_race(candidates([99, 1, 2]), order, old, 1000, 1, SETTINGS, evaluate, 2, foresee)
    assert evaluate.calls[0] == ([99, 1, 2], [5])
    # before task 5: 1 and 2 on the old tasks (99 has them), then all three on task 6...
    assert foresee.calls[0] == [(1, 0), (2, 0), (1, 1), (2, 1), (99, 6), (1, 6), (2, 6)]
    assert foresee.calls[1][:4] == [(1, 1), (2, 1), (99, 6), (1, 6)]  # before old task 0
    assert len(foresee.calls) == len(evaluate.calls)


def test_the_race_foresees_no_more_runs_than_its_budget_has_left():
    evaluate, foresee = Scripted(lambda c, t: float(c)), Foreseen(1000)
    run_race(candidates(range(1, 5)), tasks(20), {}, 14, 1, SETTINGS, evaluate, 1, foresee)
    # 4 candidates, budget 14: after the first task's 4 runs, 10 are left
    assert foresee.calls[0] == [(c, t) for t in (1, 2) for c in (1, 2, 3, 4)] + [(1, 3), (2, 3)]
    assert [len(ahead) for ahead in foresee.calls] == [10, 6, 2]  # then no budget for task 3


def test_foresight_changes_nothing_the_race_does():
    rng_costs = np.random.default_rng(3).normal(size=(20, 40))
    args = (candidates(range(1, 21)), tasks(40), {}, 400, 3, SETTINGS)
    blind = Scripted(lambda c, t: rng_costs[c - 1, t])
    seeing = Scripted(lambda c, t: rng_costs[c - 1, t])
    assert run_race(*args, blind, 1) == run_race(*args, seeing, 1, Foreseen(50))
    assert blind.calls == seeing.calls
