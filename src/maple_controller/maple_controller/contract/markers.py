"""The value an /arena/markers message carries: drawn elements of the arena, in the arena frame.

The world (`maple_sim.arena.markers`) decides what to draw; this is only the contract's
payload type, a `visualization_msgs/Marker` as a value, kept with the contract so that its
conversion to a message payload and back (`payloads`) needs nothing above this package.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
import math

from maple_controller.validation import ReadingsError


class MarkerShape(enum.IntEnum):
    """The marker shapes the arena is drawn with (values of visualization_msgs/Marker.type)."""

    CUBE = 1
    SPHERE = 2
    CYLINDER = 3
    LINE_STRIP = 4
    TRIANGLE_LIST = 11


Point3 = tuple[float, float, float]


@dataclass(frozen=True)
class ArenaMarker:
    """One drawn element of the arena (a wall, a floor region, a light), in the arena frame.

    Attributes:
        namespace: groups markers ('walls', 'floor', 'lights').
        marker_id: unique within its namespace.
        shape: how it is drawn.
        position_m: centre (x, y, z).
        yaw_rad: rotation about z.
        scale_m: size along x, y, z (for TRIANGLE_LIST and LINE_STRIP, 1 and the line width).
        rgba: colour, each channel in [0, 1].
        points_m: vertices, for LINE_STRIP and TRIANGLE_LIST.

    Raises:
        ReadingsError: on a non-positive scale, a colour channel outside [0, 1] or a
            non-finite number, naming the field and the marker.
    """

    namespace: str
    marker_id: int
    shape: MarkerShape
    position_m: Point3
    yaw_rad: float
    scale_m: Point3
    rgba: tuple[float, float, float, float]
    points_m: tuple[Point3, ...] = ()

    def __post_init__(self) -> None:
        """Check the numbers and normalise them to float tuples."""
        where = f'marker {self.namespace}/{self.marker_id}'
        object.__setattr__(self, 'shape', MarkerShape(self.shape))
        numbers = [*self.position_m, self.yaw_rad, *self.scale_m, *self.rgba]
        numbers += [c for point in self.points_m for c in point]
        if not all(math.isfinite(value) for value in numbers):
            raise ReadingsError(f'{where}: every number must be finite')
        if min(self.scale_m) <= 0.0:
            raise ReadingsError(f'{where}: scale_m must be positive, got {self.scale_m}')
        if not all(0.0 <= channel <= 1.0 for channel in self.rgba):
            raise ReadingsError(f'{where}: rgba channels must be in [0, 1], got {self.rgba}')
        for field, size in (('position_m', 3), ('scale_m', 3), ('rgba', 4)):
            value = tuple(float(v) for v in getattr(self, field))
            if len(value) != size:
                raise ReadingsError(f'{where}: {field} needs {size} numbers, got {len(value)}')
            object.__setattr__(self, field, value)
        object.__setattr__(self, 'yaw_rad', float(self.yaw_rad))
        object.__setattr__(
            self, 'points_m', tuple(tuple(float(c) for c in p) for p in self.points_m))
