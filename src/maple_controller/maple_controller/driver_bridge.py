"""The bridge between one e-puck2's driver and the RM1.1 contract, without ROS.

The driver publishes every 64 ms; the controller reads once per 0.1 s control step. The
bridge keeps the latest value of each driver topic with the time it arrived (`DriverSample`),
turns them into RM1.1 readings with the robot's calibration when a control step starts, and
says when the wheels must stop (`stop_reason`): readings, commands or the trial's clock older
than two control periods.

Sensor order: the driver numbers its ring clockwise from the front right (ps0 at -15 deg ..
ps7 at 15 deg), RM1.1 counter-clockwise from the front left (17 deg .. 343 deg), so RM1.1's
reading k is the driver's sensor 7 - k; ground: the driver's gs0 is on the left
(y = +9 mm), RM1.1's 0 on the right, so RM1.1's k is gs(2 - k).

Names: the driver runs in the namespace /driver/<lab name> (`driver_namespace`), with its
absolute topics remapped into it when it is started (`driver_remappings`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

from maple_controller import calibration as cal
from maple_controller import epuck2_driver as driver
from maple_controller.reference_model import CONTROL_PERIOD_S

STALE_AFTER_S = 2 * CONTROL_PERIOD_S
"""Readings, commands and clock ticks older than two control periods stop the wheels."""

RING_ORDER = tuple(range(driver.NUM_PROXIMITY - 1, -1, -1))
"""RM1.1's proximity and light reading k is the driver's sensor RING_ORDER[k]."""
GROUND_ORDER = tuple(range(driver.NUM_GROUND - 1, -1, -1))
"""RM1.1's ground reading k is the driver's /gs GROUND_ORDER[k]."""


def driver_namespace(name: str) -> str:
    """The namespace a robot's driver runs in: '/driver/<name>'."""
    return f'/driver/{name}'


def driver_remappings(name: str) -> list[str]:
    """The remapping arguments that move the driver's absolute topics into its namespace."""
    namespace = driver_namespace(name)
    return [f'/gs{i}:={namespace}/gs{i}' for i in range(driver.NUM_GROUND)] + [
        f'/led{i}:={namespace}/led{i}' for i in range(8)]


@dataclass(frozen=True)
class Rm11Values:
    """One robot's RM1.1 proximity (8), light (8) and ground (3, or None) readings."""

    proximity: tuple[float, ...]
    light: tuple[float, ...]
    ground: tuple[float, ...] | None


class DriverSample:
    """The latest raw value of each driver sensor, with the time (s) it arrived.

    Args:
        ground_module: the robot carries the ground-sensor module (else no /gs is awaited).
    """

    def __init__(self, ground_module: bool = True) -> None:
        self.ground_module = ground_module
        self._values: dict[tuple[str, int], float] = {}
        self._arrived: dict[tuple[str, int], float] = {}

    def _keys(self) -> list[tuple[str, int]]:
        keys = [('ps', i) for i in range(driver.NUM_PROXIMITY)]
        keys += [('ls', i) for i in range(driver.NUM_LIGHT)]
        if self.ground_module:
            keys += [('gs', i) for i in range(driver.NUM_GROUND)]
        return keys

    def set_proximity(self, sensor: int, range_m: float, now_s: float) -> None:
        """Keep sensor `sensor`'s proximity `Range` (its intensity is recovered here)."""
        self._keep(('ps', sensor), driver.range_to_intensity(range_m), now_s)

    def set_light(self, sensor: int, illuminance: float, now_s: float) -> None:
        """Keep sensor `sensor`'s `Illuminance` (the raw light value)."""
        self._keep(('ls', sensor), driver.illuminance_to_light_raw(illuminance), now_s)

    def set_ground(self, sensor: int, range_m: float, now_s: float) -> None:
        """Keep ground sensor `sensor`'s `Range` (its raw value is recovered here)."""
        self._keep(('gs', sensor), driver.ground_range_to_raw(range_m), now_s)

    def _keep(self, key: tuple[str, int], raw: float, now_s: float) -> None:
        self._values[key], self._arrived[key] = raw, now_s

    def oldest_arrival(self) -> float | None:
        """The arrival time of the stalest value awaited, or None while one never came."""
        keys = self._keys()
        if any(k not in self._arrived for k in keys):
            return None
        return min(self._arrived[k] for k in keys)

    def fresh(self, now_s: float) -> bool:
        """True when every awaited value arrived within `STALE_AFTER_S` of `now_s`."""
        oldest = self.oldest_arrival()
        return oldest is not None and now_s - oldest <= STALE_AFTER_S

    def fresh_raw(self, kind: str, now_s: float) -> list[float] | None:
        """Return the raw values of 'ps', 'ls' or 'gs' while all are fresh, else None."""
        keys = [key for key in self._keys() if key[0] == kind]
        if not keys or any(now_s - self._arrived.get(key, -math.inf) > STALE_AFTER_S
                           for key in keys):
            return None
        return self.raw(kind)

    def raw(self, kind: str) -> list[float]:
        """The raw values of 'ps', 'ls' or 'gs' in the driver's order."""
        count = {'ps': driver.NUM_PROXIMITY, 'ls': driver.NUM_LIGHT, 'gs': driver.NUM_GROUND}
        return [self._values[(kind, i)] for i in range(count[kind])]

    def readings(self, calibration: cal.Calibration) -> Rm11Values:
        """Return the RM1.1 readings of the latest values (every awaited one must be in)."""
        proximity = cal.proximity_readings(calibration, self.raw('ps'))
        light = cal.light_readings(calibration, self.raw('ls'))
        ground = (tuple(reorder(cal.ground_readings(calibration, self.raw('gs')), GROUND_ORDER))
                  if self.ground_module else None)
        return Rm11Values(tuple(reorder(proximity, RING_ORDER)),
                          tuple(reorder(light, RING_ORDER)), ground)


def reorder(values: Sequence[float], order: Sequence[int]) -> list[float]:
    """Return values[order[0]], values[order[1]], ... (the orders here are their own inverse)."""
    return [values[i] for i in order]


def stop_reason(now_s: float, sample_fresh: bool, last_command_s: float | None,
                last_tick_s: float | None) -> str | None:
    """Say why the wheels must stop now, or None while everything is fresh.

    Args:
        now_s: the time now.
        sample_fresh: `DriverSample.fresh(now_s)`.
        last_command_s: when the controller's latest command arrived (None: never).
        last_tick_s: when the trial's latest control step began (None: not started).
    """
    if last_tick_s is None or now_s - last_tick_s > STALE_AFTER_S:
        return 'no control step is running'
    if not sample_fresh:
        return "the driver's readings are stale"
    if last_command_s is None or now_s - last_command_s > STALE_AFTER_S:
        return 'no command from the controller'
    return None
