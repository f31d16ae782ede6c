"""The journaled evaluator: foreseen runs top up small batches and change nothing journaled."""

from __future__ import annotations

import zlib

from maple_design.design.evaluation import EpisodeSetup, Evaluee, JournaledEvaluator
from maple_design.design.journal import Journal
from maple_design.episodes.spec import EpisodeResult
from maple_design.race.candidates import Task

IDENTITY = {'method': 'maple', 'mission': 'foraging', 'budget': '100', 'seed': '1'}
A, B, C = (Evaluee(k, 1, f'--fsm-config --nstates 1 --s0 {k}') for k in range(3))
TASKS = tuple(Task(k, 0, 100 + k) for k in range(6))


class CountingPool:
    """A backend whose score is a pure function of (software, seed); records each call."""

    def __init__(self) -> None:
        self.calls: list[list[tuple[str, int]]] = []

    def run(self, specs, batch_size=16, progress=None, record_dir=None):
        self.calls.append([(spec.software, spec.seed) for spec in specs])
        return [EpisodeResult(spec, float(zlib.crc32(f'{spec.software}/{spec.seed}'.encode())
                                          % 97)) for spec in specs]


def evaluator(tmp_path, name: str, lookahead: int) -> tuple[JournaledEvaluator, CountingPool]:
    pool = CountingPool()
    journal = Journal(tmp_path / f'{name}.sqlite', IDENTITY)
    return JournaledEvaluator(journal, EpisodeSetup('foraging', 'automode', 16, 2, lookahead),
                              pool), pool


def rows(evaluator: JournaledEvaluator) -> list[tuple]:
    return [(e.candidate, e.task, e.seed, e.software, e.score)
            for e in evaluator.journal.entries()]


def test_a_small_call_runs_the_expected_runs_in_its_batch_and_later_calls_use_them(tmp_path):
    seeing, pool = evaluator(tmp_path, 'seeing', lookahead=4)
    seeing.expect([(A, TASKS[1]), (B, TASKS[1]), (A, TASKS[2]), (B, TASKS[2]), (C, TASKS[2])])
    first = seeing.scores([A], TASKS[:1])
    assert [len(call) for call in pool.calls] == [4], 'topped up to the lookahead, no more'
    assert [(r[0], r[1]) for r in rows(seeing)] == [(0, 0)], 'foreseen runs are not journaled'
    later = seeing.scores([A, B], TASKS[1:2])
    assert len(pool.calls) == 1, 'answered from the foreseen runs'
    assert [(r[0], r[1]) for r in rows(seeing)] == [(0, 0), (0, 1), (1, 1)]
    assert seeing.scores([A, C], TASKS[2:3]).shape == (2, 1)
    assert pool.calls[1] == [(C.software, TASKS[2].seed)], 'only what was not foreseen runs'
    assert (seeing.simulated, seeing.foreseen, seeing.foreseen_used) == (5, 3, 3)
    blind, _ = evaluator(tmp_path, 'blind', lookahead=0)
    assert (blind.scores([A], TASKS[:1]) == first).all()
    assert (blind.scores([A, B], TASKS[1:2]) == later).all()


def test_the_journal_is_the_same_with_or_without_lookahead(tmp_path):
    calls = [([A, B, C], 0), ([A, B], 1), ([B], 2), ([A, B], 3), ([B], 4), ([B], 5)]
    journals = []
    for lookahead in (0, 3, 16):
        run, pool = evaluator(tmp_path, f'look{lookahead}', lookahead)
        for k, (evaluees, task) in enumerate(calls):
            run.expect((e, TASKS[t]) for later, t in calls[k + 1:] for e in later)
            run.scores(evaluees, TASKS[task:task + 1])
        journals.append((rows(run), len(pool.calls)))
    assert journals[0][0] == journals[1][0] == journals[2][0]
    assert [count for _, count in journals] == [6, 4, 1]  # 3: calls 0, 1, 3 and 5 run


def test_a_call_as_big_as_the_lookahead_is_not_topped_up(tmp_path):
    run, pool = evaluator(tmp_path, 'big', lookahead=2)
    run.expect([(C, TASKS[0]), (A, TASKS[1])])
    run.scores([A, B], TASKS[:1])
    assert pool.calls == [[(A.software, 100), (B.software, 100)]]
    run.scores([A], TASKS[1:2])
    assert len(pool.calls) == 2, 'an expectation lasts for the next call only'


def test_journaled_runs_are_never_run_ahead_again(tmp_path):
    first, _ = evaluator(tmp_path, 'resumed', lookahead=4)
    first.scores([A, B], TASKS[1:2])
    first.journal.close()
    run, pool = evaluator(tmp_path, 'resumed', lookahead=4)  # a resumed run's journal
    run.expect([(A, TASKS[1]), (B, TASKS[1]), (A, TASKS[2])])
    run.scores([C], TASKS[1:2])
    assert pool.calls == [[(C.software, 101), (A.software, 102)]]
