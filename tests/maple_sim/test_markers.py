"""The arena drawn as markers covers exactly the walls, floor regions and lights of a mission."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maple_controller.contract.markers import MarkerShape
from maple_sim.arena.geometry import HalfPlane, Polygon
from maple_sim.arena.markers import (
    arena_markers,
    clip_to_half_plane,
    floor_markers,
    triangulate,
    wall_markers,
)
from maple_sim.arena.mission import load_mission, shipped_missions


def triangle_area(triangles: np.ndarray) -> float:
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    assert (cross > 0).all(), 'every triangle is counter-clockwise and not degenerate'
    return float(0.5 * cross.sum())


def test_the_dodecagon_has_twelve_wall_boxes_at_the_apothem():
    walls = wall_markers(load_mission('aggregation'))
    assert len(walls) == 12 and {w.shape for w in walls} == {MarkerShape.CUBE}
    for wall in walls:
        assert math.hypot(*wall.position_m[:2]) == pytest.approx(1.231, abs=1e-3)
        assert wall.scale_m[1] == pytest.approx(0.66)


def test_the_floor_is_the_default_colour_then_each_region_above_the_last():
    mission = load_mission('foraging')
    floor = floor_markers(mission)
    assert len(floor) == 1 + len(mission.floor.regions)
    heights = [m.points_m[0][2] if m.points_m else m.position_m[2] for m in floor]
    assert heights == sorted(heights) and len(set(heights)) == len(heights)
    area = triangle_area(np.array(floor[0].points_m)[:, :2].reshape(-1, 3, 2))
    assert area == pytest.approx(mission.arena.inner_boundary.area_m2, rel=1e-9)
    sources = [m for m in floor if m.shape is MarkerShape.CYLINDER]
    assert [m.scale_m[0] for m in sources] == [0.3, 0.3]
    assert floor[1].rgba[:3] == (0.0, 0.0, 0.0)  # black sources
    nest = floor[3]
    assert nest.rgba[:3] == (1.0, 1.0, 1.0)
    corners = np.array(nest.points_m)[:, :2]
    assert corners[:, 1].max() == pytest.approx(-0.6)


def test_the_clipped_nest_lies_in_the_arena_below_its_line():
    mission = load_mission('foraging')
    inner = mission.arena.inner_boundary.vertices_m()
    nest = clip_to_half_plane(inner, HalfPlane((0.0, -0.6), (0.0, -1.0)))
    assert (nest[:, 1] <= -0.6 + 1e-12).all()
    assert mission.arena.boundary.contains(nest).all()


def test_a_concave_polygon_is_triangulated_without_overlap():
    l_shape = np.array([(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)], dtype=float)
    triangles = triangulate(l_shape)
    assert len(triangles) <= 4
    assert triangle_area(triangles) == pytest.approx(Polygon(tuple(map(tuple, l_shape))).area_m2)
    centroids = triangles.mean(axis=1)
    assert Polygon(tuple(map(tuple, l_shape))).contains(centroids).all()


def test_collinear_vertices_are_dropped():
    square = np.array([(0, 0), (1, 0), (2, 0), (2, 2), (0, 2)], dtype=float)
    assert triangle_area(triangulate(square)) == pytest.approx(4.0)


@pytest.mark.parametrize('mission', shipped_missions())
def test_every_shipped_mission_has_its_lights_and_unique_marker_ids(mission):
    loaded = load_mission(mission)
    markers = arena_markers(loaded)
    assert len([m for m in markers if m.namespace == 'lights']) == len(loaded.lights)
    keys = [(m.namespace, m.marker_id) for m in markers]
    assert len(keys) == len(set(keys))
