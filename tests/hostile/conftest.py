"""Shared pieces of the hostile-input tests: a small real recording, hostile files."""

from __future__ import annotations

from pathlib import Path

import pytest

from maple_design.episodes.process_pool import run_episodes
from maple_design.episodes.spec import EpisodeSpec
from maple_design.recording.episode_recording import recording_name
from support.design_runs import shortened_mission

CHOCOLATE = '--fsm-config --nstates 1 --s0 0 --rwm0 50'


@pytest.fixture(scope='session')
def small_recording(tmp_path_factory) -> Path:
    """A batch recording of the aggregation mission shortened to 1 s (a few kB)."""
    folder = tmp_path_factory.mktemp('recording')
    mission = shortened_mission(folder, 'aggregation', 1.0)
    spec = EpisodeSpec(str(mission), 7, CHOCOLATE, 'automode')
    run_episodes([spec], record_dir=folder)
    return folder / recording_name(spec)
