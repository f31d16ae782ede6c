"""Arena geometry: the dodecagon's known numbers, point-in-shape, and the ray casts."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_sim.arena.geometry import (
    Arena,
    Disc,
    GeometryError,
    HalfPlane,
    NO_HIT,
    Polygon,
    ray_circle_distance_m,
    ray_segment_distance_m,
    RegularPolygon,
)

DODECAGON = RegularPolygon(12, 0.66)
ARENA = Arena(12, 0.66, 0.01)

# facts section f: wall centres (x, y) and box yaw in degrees
REFERENCE_WALLS = [
    ((-1.231, 0.0), 0), ((1.231, 0.0), 0), ((0.0, -1.231), 90), ((0.0, 1.231), 90),
    ((-0.615, -1.066), 60), ((-1.066, -0.615), 30), ((0.615, 1.066), 60), ((1.066, 0.615), 30),
    ((-0.615, 1.066), -60), ((-1.066, 0.615), -30), ((0.615, -1.066), -60),
    ((1.066, -0.615), -30),
]

angles = st.floats(0.0, 2.0 * math.pi)
coordinates = st.floats(-2.0, 2.0)


def unit(angle):
    return np.array([math.cos(angle), math.sin(angle)])


def segment_distance(origin, direction, segment):
    (ax, ay), (bx, by) = np.asarray(segment, dtype=np.float64).tolist()
    return ray_segment_distance_m(*map(float, origin), *map(float, direction), ax, ay,
                                  bx - ax, by - ay)


def wall_distances(origin, direction):
    return np.array([segment_distance(origin, direction, wall)
                     for wall in ARENA.wall_segments_m()])


def circle_distance(origin, direction, centre, radius):
    return ray_circle_distance_m(*map(float, origin), *map(float, direction),
                                 *map(float, centre), radius * radius)


def test_the_dodecagon_has_the_reference_apothem_and_area():
    assert DODECAGON.apothem_m == pytest.approx(1.231, abs=1e-3)
    assert DODECAGON.area_m2 == pytest.approx(4.88, abs=0.01)
    assert DODECAGON.circumradius_m == pytest.approx(0.66 / (2 * math.sin(math.pi / 12)))


def test_the_walls_are_the_reference_boxes():
    boxes = ARENA.wall_boxes()
    assert len(boxes) == 12
    for (x, y), yaw_deg in REFERENCE_WALLS:
        box = min(boxes, key=lambda b: math.dist(b.center_m, (x, y)))
        assert math.dist(box.center_m, (x, y)) < 1e-3
        difference = (math.degrees(box.yaw_rad) - yaw_deg) % 180.0
        assert min(difference, 180.0 - difference) == pytest.approx(0.0, abs=1e-9)
        assert (box.length_m, box.thickness_m) == (0.66, 0.01)


def test_every_edge_has_the_side_length_and_joins_the_next():
    edges = DODECAGON.edges_m()
    lengths = np.linalg.norm(edges[:, 1] - edges[:, 0], axis=-1)
    np.testing.assert_allclose(lengths, 0.66)
    np.testing.assert_array_equal(edges[:, 1], np.roll(edges[:, 0], -1, axis=0))


def test_the_inner_faces_are_half_a_wall_thickness_in():
    assert ARENA.inner_boundary.apothem_m == pytest.approx(DODECAGON.apothem_m - 0.005)
    segments = ARENA.wall_segments_m()
    assert segments.shape == (12, 2, 2)
    midpoints = segments.mean(axis=1)
    np.testing.assert_allclose(np.linalg.norm(midpoints, axis=-1), DODECAGON.apothem_m - 0.005)


def test_the_polygon_contains_its_centre_and_not_beyond_a_vertex():
    points = np.array([[0.0, 0.0], [1.231, 0.0], [1.232, 0.0], [0.0, -1.25]])
    np.testing.assert_array_equal(DODECAGON.contains(points), [True, True, False, False])


@given(coordinates, coordinates)
def test_the_regular_polygon_and_the_polygon_of_its_vertices_agree(x, y):
    as_polygon = Polygon(tuple(map(tuple, DODECAGON.vertices_m())))
    distances = DODECAGON.signed_distances_m((x, y))
    if np.abs(distances).min() > 1e-9:  # away from the border, where either answer is fine
        assert bool(DODECAGON.contains((x, y))) == bool(as_polygon.contains((x, y)))


def test_a_disc_contains_its_border_and_not_beyond():
    disc = Disc((0.5, 0.0), 0.3)
    points = np.array([[0.5, 0.0], [0.5, 0.3], [0.5, 0.3001], [0.0, 0.0]])
    np.testing.assert_array_equal(disc.contains(points), [True, True, False, False])


def test_the_nest_half_plane_is_the_closed_side_its_normal_points_to():
    nest = HalfPlane((0.0, -0.6), (0.0, -2.0))
    assert nest.normal == (0.0, -1.0)
    points = np.array([[0.0, -0.7], [1.0, -0.6], [0.0, -0.59]])
    np.testing.assert_array_equal(nest.contains(points), [True, True, False])


def test_a_concave_polygon_contains_its_notch_correctly():
    ell = Polygon(((0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)))
    points = np.array([[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.5, 1.5], [3.0, 0.5]])
    np.testing.assert_array_equal(ell.contains(points), [True, True, True, False, False])
    assert ell.area_m2 == 3.0


def test_point_queries_keep_the_batch_shape():
    points = np.zeros((4, 20, 3, 2))
    for shape in (Disc((0, 0), 1.0), HalfPlane((0, 0), (1, 0)), Polygon(((0, 0), (1, 0), (0, 1))),
                  DODECAGON):
        assert shape.contains(points).shape == (4, 20, 3)


@pytest.mark.parametrize('build, message', [
    (lambda: Disc((0, 0), -0.3), 'radius'),
    (lambda: Disc((0, 0), 0.0), 'radius'),
    (lambda: Disc((math.nan, 0), 0.3), 'center'),
    (lambda: HalfPlane((0, 0), (0, 0)), 'normal'),
    (lambda: Polygon(((0, 0), (1, 1))), '3 vertices'),
    (lambda: Polygon(((0, 0), (1, 1), (2, 2))), 'no area'),
    (lambda: RegularPolygon(2, 1.0), 'sides'),
    (lambda: RegularPolygon(12, -0.66), 'side length'),
    (lambda: Arena(12, 0.66, 5.0), 'wall thickness'),
])
def test_impossible_shapes_are_rejected(build, message):
    with pytest.raises(GeometryError, match=message):
        build()


def test_the_polygon_holds_regions_inside_it():
    assert DODECAGON.holds(Disc((0.5, 0.0), 0.3))
    assert not DODECAGON.holds(Disc((1.0, 0.0), 0.3))
    assert DODECAGON.holds(HalfPlane((0.0, -0.6), (0.0, -1.0)))
    assert not DODECAGON.holds(HalfPlane((0.0, -1.3), (0.0, -1.0)))
    assert DODECAGON.holds(Polygon(((0, 0), (1, 0), (0, 1))))
    assert not DODECAGON.holds(Polygon(((0, 0), (2, 0), (0, 1))))


def test_a_ray_along_x_hits_the_east_wall_face_at_the_inner_apothem():
    distances = wall_distances([0.0, 0.0], [1.0, 0.0])
    assert distances.shape == (12,)
    assert distances.min() == pytest.approx(DODECAGON.apothem_m - 0.005)
    assert np.isfinite(distances).sum() == 1


def test_a_ray_misses_a_segment_behind_it_or_parallel_to_it():
    segment = np.array([[1.0, -1.0], [1.0, 1.0]])
    assert segment_distance([0, 0], [1, 0], segment) == 1.0
    assert segment_distance([0, 0], [-1, 0], segment) == NO_HIT
    assert segment_distance([0, 0], [0, 1], segment) == NO_HIT
    assert segment_distance([1, -2], [0, 1], segment) == NO_HIT  # collinear
    assert segment_distance([0, 1.5], [1, 0], segment) == NO_HIT  # passes beyond its end


def test_a_ray_starting_on_a_segment_hits_it_at_zero():
    segment = np.array([[1.0, -1.0], [1.0, 1.0]])
    assert segment_distance([1, 0], [1, 0], segment) == 0.0


@settings(max_examples=200)
@given(angles)
def test_every_ray_from_the_centre_hits_the_walls_between_apothem_and_circumradius(angle):
    inner = ARENA.inner_boundary
    distance = wall_distances([0.0, 0.0], unit(angle)).min()
    assert inner.apothem_m - 1e-12 <= distance <= inner.circumradius_m + 1e-12


def test_a_ray_enters_a_disc_at_its_near_side():
    assert circle_distance([0, 0], [1, 0], [1.0, 0.0], 0.25) == pytest.approx(0.75)
    assert circle_distance([0, 0], [-1, 0], [1.0, 0.0], 0.25) == NO_HIT
    assert circle_distance([0, 0], [0, 1], [1.0, 0.0], 0.25) == NO_HIT
    assert circle_distance([0, 0], [1, 0], [1.0, 0.25], 0.25) == pytest.approx(1.0)


def test_a_ray_starting_inside_a_disc_does_not_see_it():
    assert circle_distance([1.0, 0.0], [1, 0], [1.0, 0.0], 0.25) == NO_HIT
    assert circle_distance([1.0, 0.1], [0, -1], [1.0, 0.0], 0.25) == NO_HIT


@given(coordinates, coordinates, angles, st.floats(0.01, 1.0), coordinates, coordinates)
def test_a_ray_circle_hit_lies_on_the_circle(ox, oy, angle, radius, cx, cy):
    distance = circle_distance([ox, oy], unit(angle), [cx, cy], radius)
    if distance != NO_HIT:
        hit = np.array([ox, oy]) + distance * unit(angle)
        assert math.dist(hit, (cx, cy)) == pytest.approx(radius, abs=1e-9)
        assert distance >= 0.0


@given(coordinates, coordinates, angles, coordinates, coordinates, coordinates, coordinates)
def test_a_ray_segment_hit_lies_on_the_segment(ox, oy, angle, ax, ay, bx, by):
    segment = np.array([[ax, ay], [bx, by]])
    distance = segment_distance([ox, oy], unit(angle), segment)
    if distance != NO_HIT:
        hit = np.array([ox, oy]) + distance * unit(angle)
        length = math.dist((ax, ay), (bx, by))
        assert math.dist(hit, (ax, ay)) + math.dist(hit, (bx, by)) == pytest.approx(
            length, abs=1e-7)
