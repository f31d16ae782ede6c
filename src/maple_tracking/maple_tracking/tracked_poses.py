"""Poses from a lab's tracker: the latest pose of each robot, and whether it is still tracked.

Motion capture (`vrpn_mocap`: one `PoseStamped` per rigid body at /vrpn_mocap/<name>/pose,
about 100 Hz) and marker trackers (one `PoseArray` of every marker, with a map from marker
to robot) both end here as (robot, x, y, yaw, arrival time). Once per control step the lab's
tracking node takes a snapshot: every robot's latest pose, and which robots were seen within
two control periods. Poses are taken in the tracker's frame, which must be the arena's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
import math
from pathlib import Path

from maple_controller.reference_model import CONTROL_PERIOD_S
from maple_controller.user_input import InputError, load_yaml, read_text_file

LOST_AFTER_S = 2 * CONTROL_PERIOD_S
"""A robot not seen for two control periods is lost: its wheels stop until it is seen again."""


class MarkerMapError(ValueError):
    """A marker-to-robot map that cannot be used: names the file and the entry."""


def vrpn_topic(name: str) -> str:
    """The topic `vrpn_mocap` publishes rigid body `name`'s pose on."""
    return f'/vrpn_mocap/{name}/pose'


def yaw_of_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Return the heading (rotation about the vertical axis, rad) of a unit quaternion."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@dataclass(frozen=True)
class Snapshot:
    """Every robot's pose at one control step.

    Attributes:
        position_m: (x, y) of each robot, the last seen (0, 0 for a robot never seen).
        yaw_rad: heading of each robot, the last seen.
        tracked: whether each robot was seen within `LOST_AFTER_S`.
    """

    position_m: tuple[tuple[float, float], ...]
    yaw_rad: tuple[float, ...]
    tracked: tuple[bool, ...]


class PoseBoard:
    """The latest pose of each of `num_robots` robots, with when it was seen."""

    def __init__(self, num_robots: int) -> None:
        self.num_robots = num_robots
        self._poses: dict[int, tuple[float, float, float]] = {}
        self._seen: dict[int, float] = {}

    def update(self, robot: int, x: float, y: float, yaw: float, now_s: float) -> None:
        """Keep robot `robot`'s pose seen at `now_s` (a pose that is not finite is ignored)."""
        if not 0 <= robot < self.num_robots:
            raise ValueError(f'robot {robot} is not one of the {self.num_robots} tracked')
        if all(math.isfinite(v) for v in (x, y, yaw)):
            self._poses[robot], self._seen[robot] = (x, y, yaw), now_s

    def all_seen(self) -> bool:
        """True once every robot has been seen at least once."""
        return len(self._poses) == self.num_robots

    def snapshot(self, now_s: float) -> Snapshot:
        """Return every robot's latest pose and whether it is still tracked at `now_s`."""
        poses = [self._poses.get(r, (0.0, 0.0, 0.0)) for r in range(self.num_robots)]
        return Snapshot(
            position_m=tuple((x, y) for x, y, _ in poses),
            yaw_rad=tuple(yaw for _, _, yaw in poses),
            tracked=tuple(r in self._seen and now_s - self._seen[r] <= LOST_AFTER_S
                          for r in range(self.num_robots)))


def marker_map_from_document(document: object, robots: Sequence[str], source: str
                             ) -> dict[int, int]:
    """Return {position in the PoseArray: robot index} of a map {robot name: marker index}.

    Raises:
        MarkerMapError: naming `source` and the entry: an unknown robot, a robot left out,
            a marker index that is not a non-negative integer or is given twice.
    """
    if not isinstance(document, Mapping):
        raise MarkerMapError(f'{source}: expected a mapping of robot name to marker index')
    unknown = [str(name) for name in document if name not in robots]
    missing = [name for name in robots if name not in document]
    if unknown or missing:
        raise MarkerMapError(f'{source}: ' + (f'robot {unknown[0]} is not in the trial'
                                              if unknown else f'robot {missing[0]} has no marker'))
    markers: dict[int, int] = {}
    for name, marker in document.items():
        if isinstance(marker, bool) or not isinstance(marker, int) or marker < 0:
            raise MarkerMapError(f'{source}: robot {name}: expected a marker index >= 0, '
                                 f'got {marker!r}')
        if marker in markers:
            raise MarkerMapError(f'{source}: marker {marker} is given to two robots')
        markers[marker] = robots.index(name)
    return markers


def load_marker_map(path: str | Path, robots: Sequence[str]) -> dict[int, int]:
    """Return the marker map in the YAML file `path` (see `marker_map_from_document`)."""
    try:
        document = load_yaml(read_text_file(path), str(path))
    except InputError as error:
        raise MarkerMapError(str(error)) from None
    return marker_map_from_document(document, list(robots), str(path))
