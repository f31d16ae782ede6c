"""The only arena-frame geometry: shapes, batched point-in-shape and ray casting.

Everything that asks "where is this point" or "what does this ray hit" in the arena (floor,
placement, sensors, scoring, markers) goes through this module, so the answer is the same
everywhere. Positions are metres in the arena frame (x east, y north),
angles radians counter-clockwise from the x axis.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
Point2 = tuple[float, float]

NO_HIT = math.inf
"""Distance returned by the ray casts for a ray that hits nothing."""

_PARALLEL_TOLERANCE = 1e-15  # |cross(direction, edge)| below which a ray is parallel
_MIN_POLYGON_AREA_M2 = 1e-12  # below this a polygon is degenerate (collinear vertices)


class GeometryError(ValueError):
    """A shape that cannot exist (negative radius, zero normal, degenerate polygon...)."""


def _point(name: str, value: ArrayLike) -> Point2:
    """Return `value` as a finite (x, y) float tuple, or raise GeometryError naming `name`."""
    array = np.asarray(value, dtype=np.float64)
    if array.shape != (2,) or not np.isfinite(array).all():
        raise GeometryError(f'{name} must be 2 finite numbers [x, y], got {value!r}')
    return float(array[0]), float(array[1])


def _points(points: ArrayLike) -> FloatArray:
    """Return `points` as a float64 array (..., 2), or raise GeometryError."""
    array = np.asarray(points, dtype=np.float64)
    if array.ndim < 1 or array.shape[-1] != 2:
        raise GeometryError(f'points must be shaped (..., 2), got {array.shape}')
    return array


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Return the z component of the cross product of (..., 2) vectors."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@dataclass(frozen=True)
class Disc:
    """A closed disc.

    Attributes:
        center_m: (x, y) of the centre, metres.
        radius_m: radius, metres, > 0.

    Raises:
        GeometryError: on a non-finite centre or a radius that is not positive and finite.
    """

    center_m: Point2
    radius_m: float

    def __post_init__(self) -> None:
        """Check and normalise the numbers."""
        object.__setattr__(self, 'center_m', _point('center', self.center_m))
        radius = float(self.radius_m)
        if not (math.isfinite(radius) and radius > 0.0):
            raise GeometryError(f'radius must be a positive number of metres, got {radius}')
        object.__setattr__(self, 'radius_m', radius)

    def contains(self, points: ArrayLike) -> BoolArray:
        """Return whether each point lies in the disc (border included).

        Args:
            points: (..., 2) float64, metres.

        Returns:
            (...) bool.
        """
        offset = _points(points) - np.asarray(self.center_m)
        return np.einsum('...i,...i->...', offset, offset) <= self.radius_m ** 2


@dataclass(frozen=True)
class HalfPlane:
    """The closed half-plane on the side of a line that its normal points to.

    The foraging nest "y <= -0.6" is `HalfPlane(point_m=(0, -0.6), normal=(0, -1))`.

    Attributes:
        point_m: (x, y) of any point on the border line, metres.
        normal: direction into the region; stored normalised to length 1.

    Raises:
        GeometryError: on non-finite numbers or a zero normal.
    """

    point_m: Point2
    normal: Point2

    def __post_init__(self) -> None:
        """Check the numbers and normalise the normal."""
        object.__setattr__(self, 'point_m', _point('point', self.point_m))
        nx, ny = _point('normal', self.normal)
        length = math.hypot(nx, ny)
        if length == 0.0:
            raise GeometryError('normal must not be the zero vector')
        object.__setattr__(self, 'normal', (nx / length, ny / length))

    def signed_distances_m(self, points: ArrayLike) -> FloatArray:
        """Return (...) float64 metres from the border line, positive inside, for (..., 2)."""
        offset = _points(points) - np.asarray(self.point_m)
        return offset @ np.asarray(self.normal)

    def contains(self, points: ArrayLike) -> BoolArray:
        """Return whether each point lies in the half-plane (border included).

        Args:
            points: (..., 2) float64, metres.

        Returns:
            (...) bool.
        """
        return self.signed_distances_m(points) >= 0.0


@dataclass(frozen=True)
class Polygon:
    """A simple polygon given by its vertices in order (either orientation).

    Attributes:
        vertices_m: (x, y) of each vertex, metres; at least 3, enclosing a positive area.

    Raises:
        GeometryError: on fewer than 3 vertices, a non-finite vertex or a zero area.
    """

    vertices_m: tuple[Point2, ...]

    def __post_init__(self) -> None:
        """Check and normalise the vertices."""
        vertices = tuple(
            _point(f'vertices[{i}]', vertex) for i, vertex in enumerate(self.vertices_m))
        if len(vertices) < 3:
            raise GeometryError(f'a polygon needs at least 3 vertices, got {len(vertices)}')
        object.__setattr__(self, 'vertices_m', vertices)
        if self.area_m2 <= _MIN_POLYGON_AREA_M2:
            raise GeometryError('the polygon encloses no area (collinear vertices)')

    def vertex_array(self) -> FloatArray:
        """Return the vertices as (V, 2) float64, metres."""
        return np.asarray(self.vertices_m, dtype=np.float64)

    @property
    def area_m2(self) -> float:
        """The enclosed area in square metres (shoelace formula)."""
        vertices = self.vertex_array()
        return abs(float(_cross(vertices, np.roll(vertices, -1, axis=0)).sum())) / 2.0

    def contains(self, points: ArrayLike) -> BoolArray:
        """Return whether each point lies in the polygon (even-odd rule).

        Points exactly on an edge may fall either side; floor regions are drawn in order, so
        a border point takes one of the two adjacent colours.

        Args:
            points: (..., 2) float64, metres.

        Returns:
            (...) bool.
        """
        array = _points(points)
        px, py = array[..., 0], array[..., 1]
        inside = np.zeros(array.shape[:-1], dtype=np.bool_)
        vertices = self.vertex_array()
        for (ax, ay), (bx, by) in zip(vertices, np.roll(vertices, -1, axis=0), strict=True):
            straddles = (ay > py) != (by > py)
            with np.errstate(divide='ignore', invalid='ignore'):
                crossing_x = ax + (py - ay) * (bx - ax) / (by - ay)
            inside ^= straddles & (px < crossing_x)
        return inside


Region = Disc | HalfPlane | Polygon
"""A floor or objective region."""


@dataclass(frozen=True)
class RegularPolygon:
    """A regular polygon centred at the origin with edge 0 facing the +x axis.

    Edge k has its outward normal at angle 2*pi*k/sides, so the dodecagon's first wall is
    centred on (apothem, 0) as in the reference arena.

    Attributes:
        sides: number of edges, >= 3.
        side_length_m: length of each edge, metres, > 0.

    Raises:
        GeometryError: on fewer than 3 sides or a non-positive side length.
    """

    sides: int
    side_length_m: float

    def __post_init__(self) -> None:
        """Check and normalise the numbers."""
        if isinstance(self.sides, bool) or int(self.sides) != self.sides or self.sides < 3:
            raise GeometryError(f'sides must be an integer >= 3, got {self.sides!r}')
        length = float(self.side_length_m)
        if not (math.isfinite(length) and length > 0.0):
            raise GeometryError(f'side length must be a positive number of metres, got {length}')
        object.__setattr__(self, 'sides', int(self.sides))
        object.__setattr__(self, 'side_length_m', length)

    @property
    def apothem_m(self) -> float:
        """Distance from the centre to each edge's midpoint, metres."""
        return self.side_length_m / (2.0 * math.tan(math.pi / self.sides))

    @property
    def circumradius_m(self) -> float:
        """Distance from the centre to each vertex, metres."""
        return self.side_length_m / (2.0 * math.sin(math.pi / self.sides))

    @property
    def area_m2(self) -> float:
        """The enclosed area, square metres."""
        return self.sides * self.side_length_m * self.apothem_m / 2.0

    def normal_angles_rad(self) -> FloatArray:
        """Return (sides,) float64, the angle of each edge's outward normal, radians."""
        return 2.0 * np.pi * np.arange(self.sides) / self.sides

    def outward_normals(self) -> FloatArray:
        """Return (sides, 2) float64 unit outward normals of the edges."""
        angles = self.normal_angles_rad()
        return np.stack([np.cos(angles), np.sin(angles)], axis=-1)

    def edge_midpoints_m(self) -> FloatArray:
        """Return (sides, 2) float64, the midpoint of each edge, metres."""
        return self.apothem_m * self.outward_normals()

    def vertices_m(self) -> FloatArray:
        """Return (sides, 2) float64 vertices counter-clockwise; edge k runs from k to k+1."""
        angles = self.normal_angles_rad() - np.pi / self.sides
        return self.circumradius_m * np.stack([np.cos(angles), np.sin(angles)], axis=-1)

    def edges_m(self) -> FloatArray:
        """Return (sides, 2, 2) float64 segments [start, end] of the edges, metres."""
        vertices = self.vertices_m()
        return np.stack([vertices, np.roll(vertices, -1, axis=0)], axis=1)

    def signed_distances_m(self, points: ArrayLike) -> FloatArray:
        """Return (..., sides) float64 distances of (..., 2) points to each edge line.

        Positive on the inner side. A point is inside when all are >= 0, and a disc of
        radius r centred there fits when all are >= r.
        """
        return self.apothem_m - _points(points) @ self.outward_normals().T

    def contains(self, points: ArrayLike) -> BoolArray:
        """Return whether each point lies in the polygon (border included).

        Args:
            points: (..., 2) float64, metres.

        Returns:
            (...) bool.
        """
        return (self.signed_distances_m(points) >= 0.0).all(axis=-1)

    def inset(self, distance_m: float) -> RegularPolygon:
        """Return the polygon whose edges are `distance_m` further in, same orientation."""
        apothem = self.apothem_m - distance_m
        return RegularPolygon(self.sides, 2.0 * apothem * math.tan(math.pi / self.sides))

    def holds(self, region: Region) -> bool:
        """Return whether a floor region belongs to this polygon.

        A disc or a polygon must lie entirely inside; a half-plane, which is unbounded, must
        cover part of the interior (the foraging nest is the part of the arena beyond a line).
        """
        if isinstance(region, Disc):
            return bool(self.signed_distances_m(region.center_m).min() >= region.radius_m)
        if isinstance(region, Polygon):
            return bool(self.contains(region.vertex_array()).all())
        return bool((region.signed_distances_m(self.vertices_m()) > 0.0).any())


@dataclass(frozen=True)
class WallBox:
    """One wall as the box the reference arena declares.

    Attributes:
        center_m: (x, y) of the box centre, metres.
        yaw_rad: rotation of the box; its thin side (thickness) lies along this angle.
        length_m: extent along the wall, metres.
        thickness_m: extent across the wall, metres.
    """

    center_m: Point2
    yaw_rad: float
    length_m: float
    thickness_m: float


@dataclass(frozen=True)
class Arena:
    """The walled arena: a regular polygon of walls of a given thickness.

    The walls' centre lines form `boundary`; robots touch and sensors see their inner faces,
    which form `inner_boundary`.

    Attributes:
        sides: number of walls (12 for the reference dodecagon).
        side_length_m: length of each wall, metres (0.66).
        wall_thickness_m: thickness of each wall, metres (0.01), >= 0.

    Raises:
        GeometryError: on an impossible polygon or a thickness that leaves no interior.
    """

    sides: int
    side_length_m: float
    wall_thickness_m: float

    def __post_init__(self) -> None:
        """Check that the walls leave an interior."""
        thickness = float(self.wall_thickness_m)
        if not (math.isfinite(thickness) and 0.0 <= thickness < 2.0 * self.boundary.apothem_m):
            raise GeometryError(
                f'wall thickness must be in [0, {2.0 * self.boundary.apothem_m:.3f}) m, '
                f'got {thickness}')
        object.__setattr__(self, 'wall_thickness_m', thickness)

    @property
    def boundary(self) -> RegularPolygon:
        """The polygon of the walls' centre lines."""
        return RegularPolygon(self.sides, self.side_length_m)

    @property
    def inner_boundary(self) -> RegularPolygon:
        """The polygon of the walls' inner faces: the free floor."""
        return self.boundary.inset(self.wall_thickness_m / 2.0)

    def wall_segments_m(self) -> FloatArray:
        """Return (sides, 2, 2) float64 [start, end] of the walls' inner faces, metres."""
        return self.inner_boundary.edges_m()

    def wall_boxes(self) -> tuple[WallBox, ...]:
        """Return the walls as boxes, in edge order (for physics and markers)."""
        centres = self.boundary.edge_midpoints_m()
        yaws = self.boundary.normal_angles_rad()
        return tuple(
            WallBox((float(x), float(y)), float(yaw), self.side_length_m, self.wall_thickness_m)
            for (x, y), yaw in zip(centres, yaws, strict=True))


def ray_segment_distance_m(origin_x: float, origin_y: float, dx: float, dy: float,
                           start_x: float, start_y: float, edge_x: float, edge_y: float
                           ) -> float:
    """Return the distance along a ray to a segment, `NO_HIT` where it misses.

    The arena's one ray-segment cast, on plain floats in code numba compiles too, so the
    sensors' kernels (`maple_sim.sensors.kernels`) cast with this very function. The ray
    starts at (origin_x, origin_y), metres, along the unit vector (dx, dy); the segment runs
    from (start_x, start_y) to that point plus (edge_x, edge_y), metres. A ray parallel to
    the segment misses it; a ray starting on the segment hits it at 0.

    Returns:
        Metres (>= 0) or `NO_HIT`.
    """
    denominator = dx * edge_y - dy * edge_x
    if abs(denominator) <= _PARALLEL_TOLERANCE:
        return NO_HIT
    to_x, to_y = start_x - origin_x, start_y - origin_y
    distance = (to_x * edge_y - to_y * edge_x) / denominator
    along = (to_x * dy - to_y * dx) / denominator
    if distance >= 0.0 and along >= 0.0 and along <= 1.0:
        return distance
    return NO_HIT


def ray_circle_distance_m(origin_x: float, origin_y: float, dx: float, dy: float,
                          centre_x: float, centre_y: float, radius_squared_m2: float) -> float:
    """Return the distance along a ray to where it enters a circle, `NO_HIT` otherwise.

    The arena's one ray-circle cast, compiled by the kernels as `ray_segment_distance_m` is,
    for a ray given as there and a circle centred on (centre_x, centre_y), metres, of squared
    radius `radius_squared_m2`. As Chipmunk's segment query (which the reference simulator's
    ray casts use), a ray that starts inside a circle does not see it, so a robot's own body
    never occludes its rays.

    Returns:
        Metres (>= 0) or `NO_HIT`.
    """
    offset_x, offset_y = origin_x - centre_x, origin_y - centre_y
    half_b = offset_x * dx + offset_y * dy
    discriminant = half_b * half_b - ((offset_x * offset_x + offset_y * offset_y)
                                      - radius_squared_m2)
    if discriminant < 0.0:
        return NO_HIT
    entry = -half_b - math.sqrt(discriminant)
    return entry if entry >= 0.0 else NO_HIT
