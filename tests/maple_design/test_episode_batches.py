"""Episodes grouped into batches: a batch shares mission, profile, sub-steps, Chipmunk settings."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
import pytest

from maple_design.episodes import batch_runner
from maple_design.episodes.batch_runner import EpisodeError, run_batch
from maple_design.episodes.process_pool import balanced_batch_size, batches, run_episodes
from maple_design.episodes.spec import EpisodeSpec
from maple_sim.physics.chipmunk import ChipmunkSettings, REFERENCE_CHIPMUNK

EXPLORATION = '--fsm-config --nstates 1 --s0 0 --rwm0 50'


def test_episodes_of_different_sub_steps_never_share_a_batch():
    specs = [EpisodeSpec('foraging', seed, EXPLORATION, 'automode', substeps)
             for seed in range(4) for substeps in (2, 10)]
    grouped = list(batches(specs, batch_size=16))
    assert sorted(sorted(group) for group in grouped) == [[0, 2, 4, 6], [1, 3, 5, 7]]


def test_a_batch_mixing_sub_steps_is_refused():
    specs = [EpisodeSpec('foraging', 1, EXPLORATION, 'automode', substeps) for substeps in (2, 10)]
    with pytest.raises(EpisodeError, match='sub-steps'):
        run_batch(specs)


def test_a_sub_step_count_below_one_is_a_user_error():
    with pytest.raises(EpisodeError, match='substeps must be an integer >= 1'):
        run_batch([EpisodeSpec('foraging', 1, EXPLORATION, 'automode', 0)])


FEWER_ITERATIONS = ChipmunkSettings(iterations=2)


def test_the_reference_chipmunk_settings_are_a_specs_default():
    assert EpisodeSpec('foraging', 1, EXPLORATION).chipmunk == REFERENCE_CHIPMUNK


def test_a_spec_refuses_chipmunk_settings_that_are_not_settings():
    with pytest.raises(TypeError, match='EpisodeSpec.chipmunk must be a ChipmunkSettings'):
        EpisodeSpec('foraging', 1, EXPLORATION, chipmunk={'iterations': 2})


def test_episodes_of_different_chipmunk_settings_never_share_a_batch():
    specs = [EpisodeSpec('foraging', seed, EXPLORATION, 'automode', 2, chipmunk)
             for seed in range(3) for chipmunk in (REFERENCE_CHIPMUNK, FEWER_ITERATIONS)]
    grouped = list(batches(specs, batch_size=16))
    assert sorted(sorted(group) for group in grouped) == [[0, 2, 4], [1, 3, 5]]


def test_a_batch_mixing_chipmunk_settings_is_refused():
    specs = [EpisodeSpec('foraging', 1, EXPLORATION, 'automode', 2, chipmunk)
             for chipmunk in (REFERENCE_CHIPMUNK, FEWER_ITERATIONS)]
    with pytest.raises(EpisodeError, match='Chipmunk settings'):
        run_batch(specs)


def test_a_batchs_chipmunk_settings_reach_its_simulation(monkeypatch):
    made = []

    class Spy(batch_runner.BatchSimulation):
        def __init__(self, **options):
            made.append(options)
            super().__init__(**options)

    monkeypatch.setattr(batch_runner, 'BatchSimulation', Spy)
    specs = [EpisodeSpec('foraging', seed, EXPLORATION, 'automode', 2, FEWER_ITERATIONS)
             for seed in (1, 2)]
    results = run_episodes(specs, jobs=1)
    assert made == [{'substeps': 2, 'chipmunk': FEWER_ITERATIONS}]
    assert [result.spec for result in results] == specs


@given(count=st.integers(1, 3000), jobs=st.integers(1, 8), limit=st.integers(1, 64))
def test_batches_are_equal_within_one_and_as_few_per_worker_as_the_limit_allows(count, jobs,
                                                                                 limit):
    size = balanced_batch_size(count, jobs, limit)
    fewest_rounds = -(-count // (jobs * limit))
    assert 1 <= size <= limit
    assert -(-count // size) <= jobs * fewest_rounds


def test_a_call_of_55_episodes_on_2_workers_is_cut_in_two_batches_each():
    specs = [EpisodeSpec('foraging', seed, '--fsm-config --nstates 1 --s0 0 --rwm0 5')
             for seed in range(55)]
    size = balanced_batch_size(len(specs), 2, 16)
    assert size == 14
    assert [len(batch) for batch in batches(specs, size)] == [14, 14, 14, 13]


def test_a_graph_episode_refuses_settings_other_than_the_references():
    from maple_design.ros.graph_runner import run_graph_episode  # noqa: PLC0415 (rclpy)

    spec = EpisodeSpec('foraging', 1, EXPLORATION, 'automode', 10, FEWER_ITERATIONS)
    with pytest.raises(ValueError, match='reference Chipmunk settings only'):
        run_graph_episode(spec)
