"""Mission loading: the shipped missions' facts, and every user mistake naming file and field."""

from __future__ import annotations

import math

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import pytest
import yaml

from maple_sim.arena.geometry import Disc, HalfPlane
from maple_sim.arena.mission import (
    load_mission,
    MissionError,
    parse_mission,
    shipped_missions,
)

SHIPPED = ('aggregation', 'aggregation-wide', 'foraging')


def test_the_three_missions_are_shipped():
    assert shipped_missions() == tuple(sorted(SHIPPED))


@pytest.mark.parametrize('name', SHIPPED)
def test_every_shipped_mission_loads_with_the_reference_arena_and_swarm(name):
    mission = load_mission(name)
    assert mission.name == name
    assert (mission.arena.sides, mission.arena.side_length_m) == (12, 0.66)
    assert mission.arena.wall_thickness_m == 0.01
    assert mission.arena.boundary.area_m2 == pytest.approx(4.88, abs=0.01)
    assert mission.num_robots == 20
    assert mission.placement_disc == Disc((0.0, 0.0), 1.2)
    assert (mission.duration_s, mission.duration_steps) == (120.0, 1200)
    assert mission.objective.name == name.split('-')[0]


@pytest.mark.parametrize('name, x', [('aggregation', 0.5), ('aggregation-wide', 0.55)])
def test_aggregation_has_two_black_spots_of_0_3_and_no_light(name, x):
    mission = load_mission(name)
    spots = (Disc((-x, 0.0), 0.3), Disc((x, 0.0), 0.3))
    assert tuple(region.shape for region in mission.floor.regions) == spots
    assert mission.objective.param('spots') == spots
    assert mission.lights == ()


def test_foraging_has_sources_a_nest_and_the_light_behind_the_south_wall():
    mission = load_mission('foraging')
    sources = (Disc((-0.75, 0.0), 0.15), Disc((0.75, 0.0), 0.15))
    nest = HalfPlane((0.0, -0.6), (0.0, -1.0))
    assert tuple(region.shape for region in mission.floor.regions) == (*sources, nest)
    assert mission.objective.param('sources') == sources
    assert mission.objective.param('nest') == nest
    (light,) = mission.lights
    assert (light.position_m, light.intensity) == ((0.0, -1.25, 0.75), 5.0)


def test_a_mission_is_a_hashable_value():
    assert load_mission('foraging') == load_mission('foraging')
    assert len({load_mission('foraging'), load_mission('foraging')}) == 1


def test_a_user_file_loads_like_a_shipped_one(tmp_path, shipped_document):
    path = tmp_path / 'spread.yaml'
    path.write_text(yaml.safe_dump(shipped_document('foraging')))
    mission = load_mission(path)
    assert (mission.name, mission.source) == ('spread', str(path))
    assert mission.floor == load_mission('foraging').floor
    assert load_mission(str(path)) == mission


def test_a_missing_objective_parameter_names_the_ones_there_are():
    with pytest.raises(KeyError, match='sources'):
        load_mission('foraging').objective.param('source')


def set_at(document, path, value):
    *parents, last = path
    for key in parents:
        document = document[key]
    if value is DELETE:
        del document[last]
    else:
        document[last] = value


DELETE = object()
BAD_CASES = [
    # (keys to the edited value, new value, field named in the error, words of the error)
    (('colour',), 'gray', 'colour', 'unknown key'),
    (('floor', 'regions', 1, 'radious'), 0.3, 'floor.regions[1].radious', 'unknown key'),
    (('duration_s',), DELETE, 'duration_s', 'missing'),
    (('floor', 'regions', 0, 'color'), DELETE, 'floor.regions[0].color', 'missing'),
    (('robots', 'count'), '20', 'robots.count', 'expected an integer'),
    (('robots', 'count'), 20.5, 'robots.count', 'expected an integer'),
    (('arena', 'side_length'), True, 'arena.side_length', 'expected a number'),
    (('arena', 'sides'), 2, 'arena.sides', 'in 3-64'),
    (('arena', 'wall_thickness'), -0.01, 'arena.wall_thickness', '>= 0'),
    (('floor', 'regions', 1, 'radius'), -0.3, 'floor.regions[1].radius', '> 0'),
    (('floor', 'regions', 1, 'radius'), 0.0, 'floor.regions[1].radius', '> 0'),
    (('floor', 'regions', 1, 'center'), [0.5], 'floor.regions[1].center', '2 numbers'),
    (('floor', 'regions', 1, 'center'), [1.2, 0.0], 'floor.regions[1]', 'outside the arena'),
    (('floor', 'regions', 1, 'shape'), 'circle', 'floor.regions[1].shape', "'disc'"),
    (('floor', 'regions', 1, 'color'), 'grey', 'floor.regions[1].color', "'gray'"),
    (('floor', 'regions', 1), {'shape': 'half_plane', 'point': [0, -1.4], 'normal': [0, -1],
                               'color': 'white'}, 'floor.regions[1]', 'outside the arena'),
    (('floor', 'regions', 1), {'shape': 'half_plane', 'point': [0, 0], 'normal': [0, 0],
                               'color': 'white'}, 'floor.regions[1].normal', 'non-zero'),
    (('floor', 'regions', 1), {'shape': 'polygon', 'vertices': [[0, 0], [1, 1], [0.5, 0.5]],
                               'color': 'white'}, 'floor.regions[1].vertices', 'no area'),
    (('floor', 'regions', 1), {'shape': 'polygon', 'vertices': [[0, 0], [1.5, 0], [0, 1]],
                               'color': 'white'}, 'floor.regions[1]', 'outside the arena'),
    (('floor', 'regions'), {'shape': 'disc'}, 'floor.regions', 'expected a list'),
    (('floor', 'default'), 'red', 'floor.default', "['black', 'gray', 'white']"),
    (('robots', 'count'), 1000, 'robots.count', 'do not fit'),
    (('robots', 'placement_disc', 'radius'), 1.3, 'robots.placement_disc', 'inside the walls'),
    (('duration_s',), 120.05, 'duration_s', 'whole number'),
    (('duration_s',), 0, 'duration_s', '> 0'),
    (('lights',), [{'position': [0, 0, -1], 'intensity': 1}], 'lights[0].position', 'z >= 0'),
    (('lights',), [{'position': [0, 0, 1], 'intensity': 0}], 'lights[0].intensity', '> 0'),
    (('lights',), [{'position': [0, 0], 'intensity': 1}], 'lights[0].position', '3 numbers'),
    (('objective', 'name'), '', 'objective.name', 'non-empty string'),
    (('objective', 'params', 'spots'), 'left', 'objective.params.spots', 'a region'),
    (('objective', 'params', 'spots', 0, 'radius'), -1, 'objective.params.spots[0].radius',
     '> 0'),
    (('objective', 'params'), [], 'objective.params', 'mapping'),
]


@pytest.mark.parametrize('keys, value, field, words', BAD_CASES,
                         ids=[f'{case[2]}-{case[3]}' for case in BAD_CASES])
def test_a_bad_mission_file_is_an_error_naming_the_file_and_the_field(
        tmp_path, shipped_document, keys, value, field, words):
    document = shipped_document('aggregation')
    set_at(document, keys, value)
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump(document))
    with pytest.raises(MissionError) as caught:
        load_mission(path)
    assert caught.value.source == str(path)
    assert caught.value.field == field
    assert words in caught.value.expected
    assert str(caught.value).startswith(f'{path}: {field}: ')


@pytest.mark.parametrize('text, field, words', [
    ('arena: [1, 2\n', 'line 2', 'not valid YAML'),
    ('duration_s: 120\nduration_s: 60\n', 'line 2', 'duplicate key'),
    ('- 1\n- 2\n', '(document)', 'expected a mapping'),
    ('', '(document)', 'expected a mapping'),
])
def test_a_file_that_is_not_a_mission_mapping_is_an_error_naming_the_file(
        tmp_path, text, field, words):
    path = tmp_path / 'broken.yaml'
    path.write_text(text)
    with pytest.raises(MissionError) as caught:
        load_mission(path)
    assert (caught.value.source, caught.value.field) == (str(path), field)
    assert words in caught.value.expected


def test_an_unknown_mission_name_lists_the_shipped_ones():
    with pytest.raises(MissionError, match='aggregation-wide'):
        load_mission('foragin')


def test_a_missing_file_is_a_mission_error(tmp_path):
    with pytest.raises(MissionError, match='cannot read'):
        load_mission(tmp_path / 'absent.yaml')


yaml_values = st.recursive(
    st.none() | st.booleans() | st.integers(-5, 5000) | st.floats(allow_nan=True)
    | st.text(max_size=8),
    lambda children: st.lists(children, max_size=3)
    | st.dictionaries(st.text(max_size=8), children, max_size=3),
    max_leaves=8)


def leaf_paths(document, prefix=()):
    if isinstance(document, dict):
        items = document.items()
    elif isinstance(document, list):
        items = enumerate(document)
    else:
        return [prefix]
    paths = [prefix] if prefix else []
    for key, value in items:
        paths += leaf_paths(value, (*prefix, key))
    return paths


@settings(max_examples=150, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_edit_of_a_mission_either_loads_or_is_a_mission_error(shipped_document, data):
    document = shipped_document('foraging')
    path = data.draw(st.sampled_from(leaf_paths(document)))
    set_at(document, path, data.draw(yaml_values))
    try:
        mission = parse_mission(document, 'fuzz.yaml', 'fuzz')
    except MissionError as error:
        assert str(error).startswith('fuzz.yaml: ')
    else:
        assert mission.duration_steps >= 1 and math.isfinite(mission.duration_s)
