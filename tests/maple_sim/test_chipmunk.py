"""Chipmunk's settings: pymunk's defaults by default, checked fields, and they reach the Space."""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pytest

from maple_controller.reference_model import WheelCommand
from maple_sim.arena.mission import load_mission
from maple_sim.physics.chipmunk import ChipmunkSettings, REFERENCE_CHIPMUNK
from maple_sim.physics.space import EpisodeSpace
from maple_sim.simulation import BatchSimulation

FORAGING = load_mission('foraging')
ORIGIN = (np.array([[0.0, 0.0]]), np.array([0.0]))


def test_the_defaults_are_what_a_fresh_pymunk_space_has():
    fresh = pymunk.Space()
    assert REFERENCE_CHIPMUNK == ChipmunkSettings()
    assert REFERENCE_CHIPMUNK.iterations == fresh.iterations == 10
    assert REFERENCE_CHIPMUNK.collision_slop_m == fresh.collision_slop  # bit for bit
    assert REFERENCE_CHIPMUNK.spatial_hash_cell_m is None


def test_the_default_settings_leave_a_space_as_pymunk_made_it():
    fresh, configured = pymunk.Space(), pymunk.Space()
    REFERENCE_CHIPMUNK.configure(configured)
    for name in ('iterations', 'collision_slop', 'collision_bias', 'collision_persistence',
                 'damping', 'idle_speed_threshold', 'sleep_time_threshold'):
        assert getattr(configured, name) == getattr(fresh, name), name


@pytest.mark.parametrize(('field', 'value'), [
    ('iterations', 0), ('iterations', 1001), ('iterations', 2.0), ('iterations', True),
    ('iterations', '10'), ('collision_slop_m', -0.01), ('collision_slop_m', math.nan),
    ('collision_slop_m', math.inf), ('collision_slop_m', None), ('collision_slop_m', False),
    ('spatial_hash_cell_m', 0.0), ('spatial_hash_cell_m', -0.07),
    ('spatial_hash_cell_m', math.inf), ('spatial_hash_cell_m', '0.07'),
    ('spatial_hash_count', 0), ('spatial_hash_count', 10_000_001), ('spatial_hash_count', 1.5),
])
def test_a_bad_setting_is_refused_naming_its_field(field, value):
    with pytest.raises(ValueError, match=rf'ChipmunkSettings\.{field} must be'):
        ChipmunkSettings(**{field: value})


def test_numpy_numbers_are_taken_as_python_numbers():
    settings = ChipmunkSettings(iterations=np.int64(3), collision_slop_m=np.float64(0.01),
                                spatial_hash_cell_m=np.float32(0.5),
                                spatial_hash_count=np.int32(200))
    assert settings == ChipmunkSettings(3, 0.01, 0.5, 200)
    assert hash(settings) == hash(ChipmunkSettings(3, 0.01, 0.5, 200))
    assert type(settings.iterations) is int and type(settings.spatial_hash_cell_m) is float


def test_non_default_settings_reach_the_episode_space(monkeypatch):
    hashes = []
    original = pymunk.Space.use_spatial_hash
    monkeypatch.setattr(pymunk.Space, 'use_spatial_hash',
                        lambda space, dim, count: hashes.append((dim, count))
                        or original(space, dim, count))
    settings = ChipmunkSettings(iterations=3, collision_slop_m=0.01, spatial_hash_cell_m=0.07,
                                spatial_hash_count=500)
    space = EpisodeSpace(FORAGING.arena, *ORIGIN, substeps=2, chipmunk=settings)
    assert space.space.iterations == 3
    assert space.space.collision_slop == 0.01
    assert hashes == [(0.07, 500)]
    assert space.chipmunk is settings
    space.step(np.array([[0.1, 0.1]]))  # a Space with a spatial hash steps
    assert np.isfinite(space.poses()[0]).all()


def test_the_default_episode_space_uses_the_tree(monkeypatch):
    monkeypatch.setattr(pymunk.Space, 'use_spatial_hash',
                        lambda *_: pytest.fail('the reference uses the bounding-box tree'))
    space = EpisodeSpace(FORAGING.arena, *ORIGIN)
    assert space.space.iterations == 10


def test_something_other_than_settings_is_refused():
    with pytest.raises(TypeError, match='chipmunk must be a ChipmunkSettings'):
        EpisodeSpace(FORAGING.arena, *ORIGIN, chipmunk={'iterations': 3})
    with pytest.raises(TypeError, match='chipmunk must be a ChipmunkSettings'):
        BatchSimulation(chipmunk=3)


def poses_after(chipmunk, seeds=(3, 4), steps=60):
    """Return the final poses of a colliding run (robots spin and drive) with `chipmunk`."""
    simulation = BatchSimulation(substeps=2, chipmunk=chipmunk)
    simulation.reset(FORAGING, list(seeds))
    for step in range(steps):
        phase = np.arange(20)[None, :, None] + np.array([0.0, 1.7]) + 0.3 * step
        speeds = 0.12 * np.sin(phase) * np.ones((len(seeds), 1, 1))
        simulation.step(WheelCommand.from_wheel_speeds(speeds))
    poses = simulation.poses()
    return poses.position_m.tobytes() + poses.yaw_rad.tobytes()


def test_the_default_settings_keep_every_bit_and_others_change_the_physics():
    implicit = poses_after(REFERENCE_CHIPMUNK)
    assert poses_after(ChipmunkSettings()) == implicit
    assert poses_after(ChipmunkSettings(collision_slop_m=0.10000000149011612)) == implicit
    fewer = ChipmunkSettings(iterations=1)
    assert poses_after(fewer) != implicit  # the setting is played
    assert poses_after(fewer) == poses_after(fewer)  # and repeatably
