"""Episodes grouped into batches: a batch shares mission, profile and physics sub-steps."""

from __future__ import annotations

import pytest

from maple_design.episodes.batch_runner import EpisodeError, run_batch
from maple_design.episodes.process_pool import batches
from maple_design.episodes.spec import EpisodeSpec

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
