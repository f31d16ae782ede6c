"""The benches behind the pool's batch limit and the race's lookahead: the design runs they
compare are read as BATCH:LOOKAHEAD pairs with a clear error, and cutting the same sampled
episodes into different batches keeps their scores."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from maple_design.design.design_run import default_lookahead
from maple_design.design.run_folder import RunConfig
from maple_design.episodes.process_pool import DEFAULT_BATCH_SIZE
from support.bench_modules import bench_module


def test_the_design_runs_are_race_s_defaults_unless_given_as_pairs():
    with bench_module('bench_race_overhead') as bench:
        assert bench.parse_designs(None, 2) == [(DEFAULT_BATCH_SIZE, default_lookahead(2)),
                                                (DEFAULT_BATCH_SIZE, 0)]
        assert bench.parse_designs('64:64,16:32', 2) == [(64, 64), (16, 32)]
        with pytest.raises(SystemExit, match="BATCH:LOOKAHEAD pairs, got '64'"):
            bench.parse_designs('64', 2)


def test_the_default_lookahead_fills_each_worker_with_32_foreseen_runs():
    assert [default_lookahead(jobs) for jobs in (1, 2, 4)] == [32, 64, 128]


def test_cutting_sampled_episodes_differently_keeps_their_scores():
    with bench_module('bench_batch_limit', imports_siblings=True) as bench:
        specs = bench.sampled_specs('maple', 'foraging', 3, 1)
        assert len({spec.software for spec in specs}) == 3
        _, whole = bench.cut_cost(specs, 3)
        _, single = bench.cut_cost(specs, 1)
        assert whole == single


def test_a_timed_design_takes_race_s_lookahead_unless_given(monkeypatch, tmp_path):
    made = []

    class RecordedRun:
        def __init__(self, config, journal, pool, batch_size, progress, lookahead):
            made.append((batch_size, lookahead))
            self.evaluator = SimpleNamespace(foreseen=0)

        def run(self):
            return 'outcome'

    class TwoJobs:
        jobs = 2

    config = RunConfig('maple', 'foraging', 5000, 1, post_eval=0, record_count=0)
    with bench_module('bench_race_overhead') as bench:
        monkeypatch.setattr(bench, 'DesignRun', RecordedRun)
        for k, lookahead in enumerate((None, 7)):
            folder = tmp_path / str(k)
            folder.mkdir()
            outcome, journal, _ = bench.timed_design(config, TwoJobs(), folder, lookahead)
            journal.close()
            assert outcome == 'outcome'
    assert made == [(DEFAULT_BATCH_SIZE, default_lookahead(2)), (DEFAULT_BATCH_SIZE, 7)]
