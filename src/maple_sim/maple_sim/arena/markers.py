"""The arena drawn as markers (walls, floor regions, lights), for Foxglove, RViz and recordings.

Pure: the simulator node and the MCAP recorder publish the same `ArenaMarker` values through
the same conversion, so a live run and its recording draw the same arena. Floor regions are
drawn in file order, each slightly above the previous one, as the floor paints them.
"""

from __future__ import annotations

import numpy as np

from maple_controller.contract.markers import ArenaMarker, MarkerShape
from maple_sim.arena.floor import FloorColour
from maple_sim.arena.geometry import Disc, HalfPlane, Polygon, Region
from maple_sim.arena.mission import Mission

WALL_HEIGHT_M = 0.08
FLOOR_LAYER_M = 0.0005
"""Height between two painted floor layers, so later regions are drawn on top."""
LIGHT_DIAMETER_M = 0.05
_WALL_RGBA = (0.55, 0.55, 0.6, 1.0)
_LIGHT_RGBA = (1.0, 0.9, 0.1, 1.0)
_MIN_TRIANGLE_AREA_M2 = 1e-10


def arena_markers(mission: Mission) -> tuple[ArenaMarker, ...]:
    """Return every marker of `mission`'s arena: walls, floor (default, then regions), lights."""
    return (*wall_markers(mission), *floor_markers(mission), *light_markers(mission))


def wall_markers(mission: Mission) -> tuple[ArenaMarker, ...]:
    """Return one box per wall, as the reference declares them."""
    return tuple(
        ArenaMarker('walls', index, MarkerShape.CUBE, (*box.center_m, WALL_HEIGHT_M / 2.0),
                    box.yaw_rad, (max(box.thickness_m, 1e-3), box.length_m, WALL_HEIGHT_M),
                    _WALL_RGBA)
        for index, box in enumerate(mission.arena.wall_boxes()))


def _rgba(colour: FloorColour) -> tuple[float, float, float, float]:
    level = colour.grayscale
    return (level, level, level, 1.0)


def floor_markers(mission: Mission) -> tuple[ArenaMarker, ...]:
    """Return the floor: the default colour over the whole arena, then each region."""
    floor = Polygon(tuple(map(tuple, mission.arena.inner_boundary.vertices_m())))
    markers = [_polygon_marker(0, floor.vertex_array(), 0.0, _rgba(mission.floor.default_colour))]
    for index, region in enumerate(mission.floor.regions, start=1):
        markers.append(_region_marker(index, region.shape, index * FLOOR_LAYER_M,
                                      _rgba(region.colour), floor))
    return tuple(markers)


def _region_marker(marker_id: int, shape: Region, height_m: float,
                   rgba: tuple[float, float, float, float], floor: Polygon) -> ArenaMarker:
    if isinstance(shape, Disc):
        diameter = 2.0 * shape.radius_m
        return ArenaMarker('floor', marker_id, MarkerShape.CYLINDER, (*shape.center_m, height_m),
                           0.0, (diameter, diameter, FLOOR_LAYER_M), rgba)
    if isinstance(shape, HalfPlane):
        return _polygon_marker(marker_id, clip_to_half_plane(floor.vertex_array(), shape),
                               height_m, rgba)
    return _polygon_marker(marker_id, shape.vertex_array(), height_m, rgba)


def _polygon_marker(marker_id: int, vertices: np.ndarray, height_m: float,
                    rgba: tuple[float, float, float, float]) -> ArenaMarker:
    points = tuple((float(x), float(y), height_m) for x, y in triangulate(vertices).reshape(-1, 2))
    return ArenaMarker('floor', marker_id, MarkerShape.TRIANGLE_LIST, (0.0, 0.0, 0.0), 0.0,
                       (1.0, 1.0, 1.0), rgba, points)


def light_markers(mission: Mission) -> tuple[ArenaMarker, ...]:
    """Return one sphere per light source."""
    size = (LIGHT_DIAMETER_M,) * 3
    return tuple(ArenaMarker('lights', index, MarkerShape.SPHERE, light.position_m, 0.0, size,
                             _LIGHT_RGBA) for index, light in enumerate(mission.lights))


def clip_to_half_plane(vertices: np.ndarray, half_plane: HalfPlane) -> np.ndarray:
    """Return the convex polygon (K, 2) of `vertices` (M, 2) that lies in `half_plane`."""
    distances = half_plane.signed_distances_m(vertices)
    clipped = []
    for index in range(len(vertices)):
        here, after = index, (index + 1) % len(vertices)
        if distances[here] >= 0.0:
            clipped.append(vertices[here])
        if (distances[here] >= 0.0) != (distances[after] >= 0.0):
            fraction = distances[here] / (distances[here] - distances[after])
            clipped.append(vertices[here] + fraction * (vertices[after] - vertices[here]))
    return np.array(clipped)


def triangulate(vertices: np.ndarray) -> np.ndarray:
    """Return (T, 3, 2) triangles covering the simple polygon `vertices` (M, 2) (ear clipping)."""
    ring = _without_collinear(list(vertices if _signed_area(vertices) > 0 else vertices[::-1]))
    triangles = []
    while len(ring) > 3:
        ear = next(i for i in range(len(ring)) if _is_ear(ring, i))
        triangles.append([ring[ear - 1], ring[ear], ring[(ear + 1) % len(ring)]])
        del ring[ear]
        ring = _without_collinear(ring)
    triangles.append(ring)
    return np.array(triangles, dtype=np.float64)


def _signed_area(vertices: np.ndarray) -> float:
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _corners(ring: list[np.ndarray], index: int) -> tuple[int, int, int]:
    return (index - 1) % len(ring), index, (index + 1) % len(ring)


def _without_collinear(ring: list[np.ndarray]) -> list[np.ndarray]:
    """Drop vertices that lie on the line through their neighbours (zero-area corners)."""
    index = 0
    while len(ring) > 3 and index < len(ring):
        corner = np.array([ring[k] for k in _corners(ring, index)])
        if abs(_signed_area(corner)) < _MIN_TRIANGLE_AREA_M2:
            del ring[index]
            index = 0
        else:
            index += 1
    return ring


def _is_ear(ring: list[np.ndarray], index: int) -> bool:
    corners = _corners(ring, index)
    triangle = np.array([ring[k] for k in corners])
    if _signed_area(triangle) < _MIN_TRIANGLE_AREA_M2:
        return False
    others = [ring[k] for k in range(len(ring)) if k not in corners]
    return not Polygon(tuple(map(tuple, triangle))).contains(np.array(others)).any()
