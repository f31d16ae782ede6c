"""The four RM1.1 sensors as a plain per-robot Python loop: the reference the suite is checked on.

The test-only oracle of `maple_sim.sensors` (tests/maple_sim/test_sensor_loop.py and the
sensor tests check the compiled suite against it; bench/bench_sensor_loop.py times the suite
against it). What a straightforward implementation of SPEC section 1 does, robot by robot, in
Python floats, without the compiled kernels of `maple_sim.sensors`:

- proximity: for each of the 8 rays, the nearest wall face and peer body it meets within
  0.05 m of the ring, then the polynomial response (walls and peers farther than a ray can
  reach are skipped first, as anyone would);
- light: for each light, the distance, whether a peer (or, for a light outside the arena, a
  wall) stands on the line of sight low enough to hide it, then the angular weights;
- ground: the 3 points ahead, the floor's colour at each (the regions tested one point at a
  time, drawn in order);
- range-and-bearing: for each peer within 0.7 m, the loss draw, the line of sight past every
  third robot, the range (cm, minus 7) and the bearing in the receiver frame.

Noise and loss are the suite's keyed draws, `randomness.uniform(seed, stream, robot, step,
draw)` with one small numpy call per robot and stream, so the readings equal
`BatchSensing.sense`'s. The ray casts are the arena's own (`geometry.ray_segment_distance_m`
and `ray_circle_distance_m`, which the kernels compile), run here as plain Python. To be equal
bit for bit the loop also computes as the compiled code does: the same expressions in the
same order; a robot pair's line of sight is traced from the lower index to the higher, as
the suite traces it once per unordered pair; and hypot, exp and atan2 are numpy's scalar
ufuncs (`NUMPY_SCALARS`), because `math.hypot` (its own algorithm) and numpy's SIMD exp and
arctan2 differ from each other in the last place for some arguments (cos, sin and sqrt
agree). `MATH_MODULE` runs the loop on `math` instead:
faster, equal to within a few ulps. `proximity_hits(..., every=True)` casts every wall and
peer, the brute force the kernels' pre-selection is checked against.

Only the reference robot model (RM1.1) is implemented; another model is refused.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from maple_controller.randomness import Stream, uniform
from maple_controller.reference_model import (
    GROUND_SENSOR_OFFSETS_M,
    LABEL_ANGLES_RAD,
    NUM_GROUND,
    NUM_LIGHT,
    NUM_PROXIMITY,
    RAB_MAX_RANGE_M,
    RAB_RANGE_OFFSET_CM,
    SENSOR_RING_RADIUS_M,
    SensorReadings,
)
from maple_sim.arena.floor import Floor, GRAYSCALE_LEVELS
from maple_sim.arena.geometry import (
    Disc,
    HalfPlane,
    NO_HIT,
    ray_circle_distance_m,
    ray_segment_distance_m,
    Region,
)
from maple_sim.arena.mission import Mission
from maple_sim.physics.epuck import EPUCK_RADIUS_M
from maple_sim.sensors.light import (
    EPUCK_HEIGHT_M,
    LIGHT_DECAY,
    LIGHT_MAX_SCALED_DISTANCE,
    LIGHT_SENSOR_HEIGHT_M,
    WALL_HEIGHT_M,
)
from maple_sim.sensors.noise import SENSOR_NOISE_LEVEL
from maple_sim.sensors.proximity import (
    PROXIMITY_RANGE_M,
    PROXIMITY_RAY_OFFSET_RAD,
    PROXIMITY_RAY_SPACING_RAD,
    PROXIMITY_RESPONSE,
)
from maple_sim.sensors.range_and_bearing import CENTIMETRES_PER_METRE, RAB_LOSS_PROBABILITY
from maple_sim.sensors.suite import trusted_readings

FloatArray = NDArray[np.float64]
Hit = tuple[float, float]
Message = tuple[int, float, float]

RAY_ANGLES_RAD = tuple(PROXIMITY_RAY_OFFSET_RAD + PROXIMITY_RAY_SPACING_RAD * k
                       for k in range(NUM_PROXIMITY))
RADIUS_SQUARED_M2 = EPUCK_RADIUS_M * EPUCK_RADIUS_M
RAY_REACH_M = SENSOR_RING_RADIUS_M + PROXIMITY_RANGE_M + 1e-9
"""No ray point lies farther than this from its robot's centre (with a rounding margin)."""

SENSOR_DRAWS = ((Stream.PROXIMITY_NOISE, NUM_PROXIMITY), (Stream.LIGHT_NOISE, NUM_LIGHT),
                (Stream.GROUND_NOISE, NUM_GROUND))
"""Each noisy sensor's stream and count; sensor k of a stream draws k."""

PEER_REACH_SQUARED_M2 = (RAY_REACH_M + EPUCK_RADIUS_M) ** 2
RAB_REACH_SQUARED_M2 = (RAB_MAX_RANGE_M * (1.0 + 1e-9)) ** 2
TWO_PI = 2.0 * math.pi
HALF_PI = math.pi / 2.0


class Maths(NamedTuple):
    """The three functions whose last bit depends on the library computing them."""

    hypot: Callable[[float, float], float]
    exp: Callable[[float], float]
    atan2: Callable[[float, float], float]


def _numpy_hypot(x: float, y: float) -> float:
    """Return numpy's hypot of two floats (the vectorised suite's distances)."""
    return float(np.hypot(x, y))


def _numpy_exp(x: float) -> float:
    """Return numpy's exp of a float (the vectorised light sensor's)."""
    return float(np.exp(x))


def _numpy_atan2(y: float, x: float) -> float:
    """Return numpy's arctan2 of two floats (the vectorised bearings')."""
    return float(np.arctan2(y, x))


NUMPY_SCALARS = Maths(_numpy_hypot, _numpy_exp, _numpy_atan2)
"""Bit for bit the vectorised suite's numbers."""

MATH_MODULE = Maths(math.hypot, math.exp, math.atan2)
"""The plain `math` functions: faster, a few ulps from `NUMPY_SCALARS` at most."""


# --- the world of one mission, as plain floats -------------------------------------------------

@dataclass(frozen=True)
class Wall:
    """One wall's inner face: start point, edge vector and outward normal."""

    start_x: float
    start_y: float
    edge_x: float
    edge_y: float
    normal_x: float
    normal_y: float


@dataclass(frozen=True)
class Lamp:
    """One light: position, intensity, and whether it lies outside the walls."""

    x: float
    y: float
    z: float
    intensity: float
    outside: bool


@dataclass(frozen=True)
class World:
    """What the sensors of one mission see besides the robots: walls, lights and floor."""

    walls: tuple[Wall, ...]
    apothem_m: float
    lamps: tuple[Lamp, ...]
    floor: Floor

    @classmethod
    def of(cls, mission: Mission) -> World:
        """Return the world of a mission with the reference robot model.

        Raises:
            ValueError: if the mission's robot model is not RM1.1.
        """
        if not mission.robot_model.is_reference:
            raise ValueError(f'the loop implements RM1.1 only, not {mission.robot_model.name}')
        polygon = mission.arena.inner_boundary
        angles = polygon.normal_angles_rad()
        walls = tuple(
            Wall(start[0], start[1], end[0] - start[0], end[1] - start[1], normal_x, normal_y)
            for (start, end), normal_x, normal_y in zip(
                mission.arena.wall_segments_m().tolist(), np.cos(angles).tolist(),
                np.sin(angles).tolist(), strict=True))
        lamps = tuple(
            Lamp(*light.position_m, light.intensity,
                 not bool(polygon.contains(light.position_m[:2])))
            for light in mission.lights)
        return cls(walls, polygon.apothem_m, lamps, mission.floor)


class Swarm(NamedTuple):
    """The robots of one episode as lists of floats, robot i at index i."""

    x: list[float]
    y: list[float]
    yaw: list[float]
    cos: list[float]
    sin: list[float]


def swarm_of(position_m: FloatArray, yaw_rad: FloatArray) -> Swarm:
    """Return one episode's (N, 2) centres and (N,) headings as a Swarm."""
    yaws = yaw_rad.tolist()
    return Swarm(position_m[:, 0].tolist(), position_m[:, 1].tolist(), yaws,
                 [math.cos(yaw) for yaw in yaws], [math.sin(yaw) for yaw in yaws])


# --- ray casts ---------------------------------------------------------------------------------

def ray_wall_m(origin_x: float, origin_y: float, dx: float, dy: float, wall: Wall) -> float:
    """Return the distance along a ray (unit direction) to a wall face, NO_HIT if it misses."""
    return ray_segment_distance_m(origin_x, origin_y, dx, dy, wall.start_x, wall.start_y,
                                  wall.edge_x, wall.edge_y)


def ray_body_m(origin_x: float, origin_y: float, dx: float, dy: float, centre_x: float,
               centre_y: float) -> float:
    """Return the distance along a ray to where it enters a robot body, NO_HIT otherwise.

    A ray starting inside the body does not see it (as Chipmunk's segment query).
    """
    return ray_circle_distance_m(origin_x, origin_y, dx, dy, centre_x, centre_y,
                                 RADIUS_SQUARED_M2)


# --- proximity ---------------------------------------------------------------------------------

def proximity_hits(world: World, swarm: Swarm, robot: int, every: bool = False) -> list[Hit]:
    """Return, for each of the robot's 8 rays, the distance to the nearest wall and peer.

    Only the walls and peers within a ray's reach are cast, unless `every` is set.
    """
    x, y = swarm.x[robot], swarm.y[robot]
    walls = [wall for wall in world.walls
             if every or world.apothem_m - (x * wall.normal_x + y * wall.normal_y) <= RAY_REACH_M]
    peers = [(swarm.x[peer], swarm.y[peer]) for peer in range(len(swarm.x))
             if peer != robot and (every or (swarm.x[peer] - x) ** 2 + (swarm.y[peer] - y) ** 2
                                   <= PEER_REACH_SQUARED_M2)]
    hits = []
    for ray_angle in RAY_ANGLES_RAD:
        angle = swarm.yaw[robot] + ray_angle
        dx, dy = math.cos(angle), math.sin(angle)
        origin_x, origin_y = x + SENSOR_RING_RADIUS_M * dx, y + SENSOR_RING_RADIUS_M * dy
        wall_m = min((ray_wall_m(origin_x, origin_y, dx, dy, wall) for wall in walls),
                     default=NO_HIT)
        peer_m = min((ray_body_m(origin_x, origin_y, dx, dy, px, py) for px, py in peers),
                     default=NO_HIT)
        hits.append((wall_m, peer_m))
    return hits


def proximity_response(distance_m: float) -> float:
    """Return the noise-free reading of a hit at `distance_m` from the ring (0 beyond 5 cm)."""
    if not distance_m <= PROXIMITY_RANGE_M:
        return 0.0
    square, linear, constant = PROXIMITY_RESPONSE
    return clamp((square * distance_m + linear) * distance_m + constant)


def proximity_of(world: World, swarm: Swarm, robot: int) -> list[float]:
    """Return the robot's 8 noise-free proximity readings."""
    return [proximity_response(min(hit)) for hit in proximity_hits(world, swarm, robot)]


# --- light -------------------------------------------------------------------------------------

class Sight(NamedTuple):
    """A robot's line of sight to a light, projected on the floor."""

    offset_x: float
    offset_y: float
    horizontal_m: float
    dx: float
    dy: float
    climb: float


def sight_of(swarm: Swarm, robot: int, lamp: Lamp, maths: Maths) -> Sight:
    """Return the robot's line of sight to the lamp."""
    offset_x, offset_y = lamp.x - swarm.x[robot], lamp.y - swarm.y[robot]
    horizontal = maths.hypot(offset_x, offset_y)
    if horizontal > 0.0:
        return Sight(offset_x, offset_y, horizontal, offset_x / horizontal,
                     offset_y / horizontal, (lamp.z - LIGHT_SENSOR_HEIGHT_M) / horizontal)
    return Sight(offset_x, offset_y, horizontal, 1.0, 0.0, lamp.z - LIGHT_SENSOR_HEIGHT_M)


def hides(entry_m: float, sight: Sight, height_m: float) -> bool:
    """Return whether an obstacle of `height_m`, entered at `entry_m`, hides the light."""
    return (entry_m <= sight.horizontal_m
            and LIGHT_SENSOR_HEIGHT_M + sight.climb * entry_m <= height_m)


def light_blocker(world: World, swarm: Swarm, robot: int, lamp: Lamp, sight: Sight
                  ) -> str | None:
    """Return 'robot' or 'wall' if one hides the lamp from the robot along `sight`, else None."""
    x, y = swarm.x[robot], swarm.y[robot]
    for peer in range(len(swarm.x)):
        if peer != robot and hides(ray_body_m(x, y, sight.dx, sight.dy, swarm.x[peer],
                                              swarm.y[peer]), sight, EPUCK_HEIGHT_M):
            return 'robot'
    if lamp.outside:
        for wall in world.walls:
            if hides(ray_wall_m(x, y, sight.dx, sight.dy, wall), sight, WALL_HEIGHT_M):
                return 'wall'
    return None


def angular_weight(difference_rad: float) -> float:
    """Return the share a sensor reads of a light `difference_rad` from its label angle."""
    gap = abs((difference_rad + math.pi) % TWO_PI - math.pi)
    return 1.0 - 2.0 * gap / math.pi if gap < HALF_PI else 0.0


def light_of(world: World, swarm: Swarm, robot: int, maths: Maths) -> list[float]:
    """Return the robot's 8 noise-free light readings, summed over the lamps."""
    total = [0.0] * NUM_LIGHT
    cos, sin = swarm.cos[robot], swarm.sin[robot]
    for lamp in world.lamps:
        sight = sight_of(swarm, robot, lamp, maths)
        scaled = maths.hypot(sight.horizontal_m, lamp.z - LIGHT_SENSOR_HEIGHT_M) / lamp.intensity
        base = maths.exp(-LIGHT_DECAY * scaled) if scaled <= LIGHT_MAX_SCALED_DISTANCE else 0.0
        if light_blocker(world, swarm, robot, lamp, sight) is not None:
            base = 0.0
        bearing = maths.atan2(cos * sight.offset_y - sin * sight.offset_x,
                              cos * sight.offset_x + sin * sight.offset_y)
        for k, label in enumerate(LABEL_ANGLES_RAD):
            total[k] = total[k] + base * angular_weight(bearing - label)
    return total


# --- ground ------------------------------------------------------------------------------------

def region_contains(shape: Region, x: float, y: float) -> bool:
    """Return whether the point (x, y) lies in a floor region (border included)."""
    if isinstance(shape, Disc):
        dx, dy = x - shape.center_m[0], y - shape.center_m[1]
        return dx * dx + dy * dy <= shape.radius_m ** 2
    if isinstance(shape, HalfPlane):
        return ((x - shape.point_m[0]) * shape.normal[0]
                + (y - shape.point_m[1]) * shape.normal[1]) >= 0.0
    inside = False  # a polygon, even-odd rule
    vertices = shape.vertices_m
    for (ax, ay), (bx, by) in zip(vertices, vertices[1:] + vertices[:1], strict=True):
        if (ay > y) != (by > y) and x < ax + (y - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return inside


def floor_level(floor: Floor, x: float, y: float) -> int:
    """Return the grayscale level (0, 127, 255) of the floor at (x, y), regions in order."""
    level = int(floor.default_colour)
    for region in floor.regions:
        if region_contains(region.shape, x, y):
            level = int(region.colour)
    return level


def ground_of(world: World, swarm: Swarm, robot: int) -> list[float]:
    """Return the robot's 3 noise-free ground readings."""
    x, y = swarm.x[robot], swarm.y[robot]
    cos, sin = swarm.cos[robot], swarm.sin[robot]
    return [floor_level(world.floor, x + cos * forward - sin * left,
                        y + sin * forward + cos * left) / GRAYSCALE_LEVELS
            for forward, left in GROUND_SENSOR_OFFSETS_M]


# --- range and bearing -------------------------------------------------------------------------

def line_of_sight(swarm: Swarm, first: int, second: int, maths: Maths) -> bool:
    """Return whether no third robot's body lies on the segment from `first` to `second`."""
    start_x, start_y = swarm.x[first], swarm.y[first]
    offset_x, offset_y = swarm.x[second] - start_x, swarm.y[second] - start_y
    distance = maths.hypot(offset_x, offset_y)
    scale = distance if distance > 0.0 else 1.0
    dx, dy = offset_x / scale, offset_y / scale
    for other in range(len(swarm.x)):
        if other not in (first, second) and ray_body_m(
                start_x, start_y, dx, dy, swarm.x[other], swarm.y[other]) <= distance:
            return False
    return True


def messages_of(swarm: Swarm, robot: int, loss_draws: list[float], maths: Maths
                ) -> list[Message]:
    """Return (sender, range_cm, bearing_rad) of each message the robot receives.

    `loss_draws[j]` is the robot's loss draw for sender j; the message is lost below 0.85.
    """
    x, y, cos, sin = swarm.x[robot], swarm.y[robot], swarm.cos[robot], swarm.sin[robot]
    messages = []
    for sender in range(len(swarm.x)):
        offset_x, offset_y = swarm.x[sender] - x, swarm.y[sender] - y
        if sender == robot or offset_x * offset_x + offset_y * offset_y > RAB_REACH_SQUARED_M2:
            continue
        distance = maths.hypot(offset_x, offset_y)
        if (distance < RAB_MAX_RANGE_M and loss_draws[sender] >= RAB_LOSS_PROBABILITY
                and line_of_sight(swarm, min(robot, sender), max(robot, sender), maths)):
            messages.append((sender, CENTIMETRES_PER_METRE * distance - RAB_RANGE_OFFSET_CM,
                             maths.atan2(cos * offset_y - sin * offset_x,
                                         cos * offset_x + sin * offset_y)))
    return messages


# --- noise and the whole suite -----------------------------------------------------------------

def clamp(value: float) -> float:
    """Return the value clamped to [0, 1]."""
    return 0.0 if value < 0.0 else 1.0 if value > 1.0 else value


def noisy(values: list[float], noise: list[float]) -> list[float]:
    """Return readings with their noise added, clamped to [0, 1]."""
    return [clamp(value + extra) for value, extra in zip(values, noise, strict=True)]


class RobotReadings(NamedTuple):
    """One robot's readings of one step."""

    proximity: list[float]
    light: list[float]
    ground: list[float]
    messages: list[Message]


class LoopSensing:
    """The sensor suite of B episodes, robot by robot (`BatchSensing`'s interface).

    Args:
        missions: (B,) the mission of each episode, all with N robots and the RM1.1 model.
        seeds: (B,) uint64 checked episode seeds.
        num_robots: N.
        maths: `NUMPY_SCALARS` (bit for bit the suite's readings) or `MATH_MODULE`.
    """

    def __init__(self, missions: Sequence[Mission], seeds: NDArray[np.uint64], num_robots: int,
                 maths: Maths = NUMPY_SCALARS) -> None:
        self._worlds = tuple(World.of(mission) for mission in missions)
        self._seeds = np.asarray(seeds, dtype=np.uint64)
        self._senders = np.arange(num_robots)
        self._maths = maths

    def robot(self, episode: int, swarm: Swarm, robot: int, step: int) -> RobotReadings:
        """Return one robot's readings of step `step`."""
        world, maths, seed = self._worlds[episode], self._maths, self._seeds[episode]
        noise = [SENSOR_NOISE_LEVEL * (2.0 * draw - 1.0)
                 for stream, count in SENSOR_DRAWS
                 for draw in uniform(seed, stream, robot, step, np.arange(count)).tolist()]
        loss_draws = uniform(seed, Stream.RAB_LOSS, robot, step, self._senders).tolist()
        return RobotReadings(
            proximity=noisy(proximity_of(world, swarm, robot), noise[:NUM_PROXIMITY]),
            light=noisy(light_of(world, swarm, robot, maths),
                        noise[NUM_PROXIMITY:NUM_PROXIMITY + NUM_LIGHT]),
            ground=noisy(ground_of(world, swarm, robot), noise[NUM_PROXIMITY + NUM_LIGHT:]),
            messages=messages_of(swarm, robot, loss_draws, maths))

    def sense(self, position_m: FloatArray, yaw_rad: FloatArray, step: int) -> SensorReadings:
        """Return the readings of step `step` of robots at (B, N, 2) metres and (B, N) rad."""
        num_episodes, num_robots = yaw_rad.shape
        swarms = [swarm_of(position_m[b], yaw_rad[b]) for b in range(num_episodes)]
        robots = [[self.robot(b, swarm, i, step) for i in range(num_robots)]
                  for b, swarm in enumerate(swarms)]
        return readings_of(robots, num_robots)


def readings_of(robots: list[list[RobotReadings]], num_robots: int) -> SensorReadings:
    """Return the batch's SensorReadings from every robot's own, [episode][robot]."""
    shape = (len(robots), num_robots, num_robots)
    received = np.zeros(shape, dtype=np.bool_)
    range_cm, bearing_rad = np.zeros(shape), np.zeros(shape)
    for b, episode in enumerate(robots):
        for i, robot in enumerate(episode):
            for sender, distance_cm, bearing in robot.messages:
                received[b, i, sender] = True
                range_cm[b, i, sender], bearing_rad[b, i, sender] = distance_cm, bearing
    return trusted_readings(
        proximity=np.array([[robot.proximity for robot in episode] for episode in robots]),
        light=np.array([[robot.light for robot in episode] for episode in robots]),
        ground=np.array([[robot.ground for robot in episode] for episode in robots]),
        rab_received=received, rab_range_cm=range_cm, rab_bearing_rad=bearing_rad)
