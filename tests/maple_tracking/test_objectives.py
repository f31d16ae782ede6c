"""Objectives score hand-placed poses as the paper's overhead camera and referee would."""

from __future__ import annotations

import importlib.resources

import numpy as np
import pytest

from maple_sim.arena.mission import load_mission, shipped_missions
from maple_tracking.objectives import objective_for, ObjectiveError, REGISTRY
from maple_tracking.objectives.aggregation import Aggregation
from maple_tracking.objectives.foraging import Foraging


def positions(*robots: tuple[float, float]) -> np.ndarray:
    return np.array([robots], dtype=np.float64)


@pytest.mark.parametrize('mission', shipped_missions())
def test_every_shipped_mission_names_a_registered_objective_with_valid_params(mission):
    objective = objective_for(load_mission(mission))
    assert objective.name in REGISTRY


def test_aggregation_counts_the_most_populated_spot():
    objective = objective_for(load_mission('aggregation'))
    assert isinstance(objective, Aggregation)
    # 3 robots on the left spot, 1 on the right one, 1 between them: 3 / 5.
    poses = positions((-0.5, 0.0), (-0.7, 0.1), (-0.25, 0.0), (0.5, 0.2), (0.0, 0.0))
    state = objective.update(objective.initial_state(1, 5), poses)
    assert state.score.tolist() == [3 / 5]


def test_aggregation_scores_the_last_poses_only():
    objective = objective_for(load_mission('aggregation'))
    state = objective.initial_state(1, 2)
    state = objective.update(state, positions((-0.5, 0.0), (-0.5, 0.1)))
    state = objective.update(state, positions((0.0, 0.9), (0.5, 0.0)))
    assert state.score.tolist() == [0.5]


def test_the_wide_layout_moves_the_spots():
    narrow = objective_for(load_mission('aggregation'))
    wide = objective_for(load_mission('aggregation-wide'))
    poses = positions((0.82, 0.0))  # 0.32 from (0.5, 0), 0.27 from (0.55, 0)
    assert narrow.update(narrow.initial_state(1, 1), poses).score.tolist() == [0.0]
    assert wide.update(wide.initial_state(1, 1), poses).score.tolist() == [1.0]


def test_foraging_delivers_an_item_per_trip_from_a_source_to_the_nest():
    objective = objective_for(load_mission('foraging'))
    assert isinstance(objective, Foraging)
    state = objective.initial_state(1, 2)
    trip = [(-0.75, 0.0), (-0.5, -0.3), (-0.5, -0.7), (-0.5, -0.8), (0.75, 0.05), (0.2, -0.65)]
    idle = (0.0, 0.5)
    scores = []
    for place in trip:
        state = objective.update(state, positions(place, idle))
        scores.append(float(state.score[0]))
    # Loaded in the source, delivers on entering the nest (once), loads again, delivers again.
    assert scores == [0.0, 0.0, 1.0, 1.0, 1.0, 2.0]
    assert state.loaded.tolist() == [[False, False]]


def test_entering_the_nest_unloaded_delivers_nothing():
    objective = objective_for(load_mission('foraging'))
    state = objective.update(objective.initial_state(1, 1), positions((0.0, -0.9)))
    assert state.score.tolist() == [0.0]


def test_objectives_are_batched_over_episodes():
    objective = objective_for(load_mission('aggregation'))
    poses = np.array([[(-0.5, 0.0), (0.5, 0.0)], [(-0.5, 0.0), (-0.4, 0.0)]])
    state = objective.update(objective.initial_state(2, 2), poses)
    assert state.score.tolist() == [0.5, 1.0]


def mission_with_objective(tmp_path, objective_yaml: str):
    text = (importlib.resources.files('maple_sim') / 'missions' / 'aggregation.yaml').read_text()
    head, _, _ = text.partition('objective:')
    path = tmp_path / 'custom.yaml'
    path.write_text(head + objective_yaml)
    return load_mission(path)


def test_an_unknown_objective_is_an_error_naming_it_and_the_file(tmp_path):
    mission = mission_with_objective(tmp_path, 'objective:\n  name: herding\n  params: {}\n')
    with pytest.raises(ObjectiveError, match=r"custom.yaml: objective.name: unknown objective "
                                             r"'herding' \(known: aggregation, foraging\)"):
        objective_for(mission)


def test_a_missing_parameter_is_named(tmp_path):
    mission = mission_with_objective(tmp_path, 'objective:\n  name: foraging\n  params:\n'
                                               '    nest: {shape: half_plane, point: [0, -0.6],'
                                               ' normal: [0, -1]}\n')
    with pytest.raises(ObjectiveError, match="foraging needs 'sources'"):
        objective_for(mission)


def test_an_unknown_parameter_is_named(tmp_path):
    mission = mission_with_objective(tmp_path, 'objective:\n  name: aggregation\n  params:\n'
                                               '    spots: {shape: disc, center: [0, 0], '
                                               'radius: 0.3}\n    bonus: 2\n')
    with pytest.raises(ObjectiveError, match=r"unknown \['bonus'\] for aggregation"):
        objective_for(mission)
