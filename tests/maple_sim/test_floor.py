"""The floor query: colours of the shipped missions, drawing order, shapes and grayscale."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from maple_sim.arena.floor import floor_colour_at, floor_grayscale_at, FloorColour
from maple_sim.arena.mission import load_mission, parse_mission

BLACK, GRAY, WHITE = FloorColour.BLACK, FloorColour.GRAY, FloorColour.WHITE


GROUND_BLACK, GROUND_GRAY, GROUND_WHITE = 0.0, 127.0 / 255.0, 1.0  # RM1.1 ground readings


def test_the_colours_read_as_the_reference_ground_sensor():
    assert BLACK.grayscale == GROUND_BLACK
    assert GRAY.grayscale == GROUND_GRAY == pytest.approx(0.498, abs=5e-4)
    assert WHITE.grayscale == GROUND_WHITE


@pytest.mark.parametrize('point, color', [
    ((0.5, 0.0), BLACK), ((-0.5, 0.0), BLACK), ((0.5, 0.3), BLACK),  # border of a spot
    ((0.0, 0.0), GRAY), ((0.5, 0.31), GRAY), ((0.0, -1.0), GRAY),
])
def test_aggregation_has_two_black_spots_on_gray(point, color):
    assert floor_colour_at(np.array(point), load_mission('aggregation')) == color


@pytest.mark.parametrize('point, color', [
    ((0.55, 0.0), BLACK), ((0.2, 0.0), GRAY), ((-0.85, 0.0), BLACK),
])
def test_aggregation_wide_has_its_spots_at_0_55(point, color):
    assert floor_colour_at(np.array(point), load_mission('aggregation-wide')) == color


@pytest.mark.parametrize('point, color', [
    ((0.75, 0.0), BLACK), ((-0.75, 0.1), BLACK), ((0.5, 0.0), GRAY),
    ((0.0, -0.7), WHITE), ((0.9, -0.6), WHITE), ((0.0, -0.59), GRAY), ((0.0, 0.9), GRAY),
])
def test_foraging_has_black_sources_and_a_white_nest(point, color):
    assert floor_colour_at(np.array(point), load_mission('foraging')) == color


def test_a_later_region_is_drawn_over_an_earlier_one(shipped_document):
    document = shipped_document('foraging')
    document['floor']['regions'].append(
        {'shape': 'disc', 'center': [0.0, -0.7], 'radius': 0.05, 'color': 'black'})
    reordered = copy.deepcopy(document)
    reordered['floor']['regions'].insert(0, reordered['floor']['regions'].pop())
    on_top = parse_mission(document, 'test', 'test')
    below = parse_mission(reordered, 'test', 'test')
    assert floor_colour_at(np.array([0.0, -0.7]), on_top) == BLACK
    assert floor_colour_at(np.array([0.0, -0.7]), below) == WHITE


def test_the_query_keeps_the_batch_shape_and_gives_grayscale():
    points = np.zeros((4, 20, 3, 2))
    points[1, 2, 0] = (0.0, -1.0)
    mission = load_mission('foraging')
    colors = floor_colour_at(points, mission)
    assert colors.shape == (4, 20, 3) and colors.dtype == np.uint8
    grayscale = floor_grayscale_at(points, mission)
    assert grayscale[0, 0, 0] == GROUND_GRAY
    assert grayscale[1, 2, 0] == GROUND_WHITE

