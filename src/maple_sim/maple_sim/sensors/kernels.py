"""Compiled loops for the sensors: ray casts, lines of sight, robot pairs and noise draws.

Sensing a step is a few hundred small array operations when written in numpy, and at the
batch sizes a design race runs (a handful of episodes per call) their fixed cost, not the
arithmetic, is what a step costs. These loops do the same work robot by robot in machine
code (numba), one call per sensor and step.

They compute what the vectorised sensors computed, bit for bit: the same expressions in
the same order, in float64 with no fast-math, and every pre-selection they skip was only
ever a shortcut that cannot change a result (a wall or a peer out of a ray's reach). The
light kernel takes exp and atan2 from the C library, as numba compiles them; numpy's float64
exp and arctan2 are the C library's too where its AVX-512 loops are off, as `ros2_ws/env.sh`
sets for every process, so the readings did not move when that work left numpy. The golden
file of `tests/maple_sim/test_simulation_golden.py` holds every reading and pose bit of 300
steps.

The noise and loss draws finish the keyed hash of `maple_controller.randomness`, in its last
two rounds, by compiling randomness's own functions (`randomness.mix` and its rounds, plain
code numba compiles): one implementation of the hash, integer arithmetic, so the same bits
(`tests/maple_sim/test_kernels.py` checks them against `randomness` on arbitrary keys). The
controller, which must run on a robot's own small computer, does not depend on numba; only
this package compiles them. The ray casts are likewise `geometry`'s, compiled.

The kernels take plain arrays and write the readings into arrays their caller allocated;
only the lists of pairs and messages are allocated here. They are cached on disk under a stamp
of every source they read (`maple_sim.jit`), so editing geometry or randomness recompiles them.
"""

from __future__ import annotations

from collections.abc import Callable
import math

import numba
import numpy as np
from numpy.typing import NDArray

from maple_sim import jit
from maple_sim.arena import geometry
from maple_sim.arena.geometry import NO_HIT

FloatArray = NDArray[np.float64]

_compiled = jit.compiled
"""A helper the kernels call, compiled for the argument types it is called with."""


def _kernel(signature: numba.core.typing.Signature
            ) -> Callable[[Callable[..., object]], Callable[..., object]]:
    """Return the decorator compiling a kernel for `signature` once, at import (or from cache).

    A fixed signature compiles each kernel exactly once, ahead of the first step, and makes an
    argument of another type an error instead of a silent new compilation.
    """
    return lambda function: jit.compiled(function, signature)


def _read(dtype: numba.types.Type, ndim: int) -> numba.types.Array:
    """An array the kernel only reads: any layout, writable or not."""
    return numba.types.Array(dtype, ndim, 'A', readonly=True)


def _written(dtype: numba.types.Type, ndim: int) -> numba.types.Array:
    """An array the kernel writes."""
    return numba.types.Array(dtype, ndim, 'A')


_F8, _IP, _B1, _U8 = numba.float64, numba.intp, numba.boolean, numba.uint64
_F1, _F2, _F3 = _read(_F8, 1), _read(_F8, 2), _read(_F8, 3)
_I1 = _read(_IP, 1)
_INDICES = _written(_IP, 1)




@_compiled
def _stepped_draw(stepped: np.uint64, draw: np.uint64) -> float:
    """Return `randomness.uniform`'s draw of a `stream_keys` key already stepped (step_round)."""
    return jit.unit_interval(jit.draw_round(stepped, draw))


@_kernel(numba.void(_read(_U8, 3), _U8, _I1, _F8, _written(_F8, 3)))
def sensor_noise(keys: NDArray[np.uint64], step: int, counts: NDArray[np.intp],
                 level: float, noise: FloatArray) -> None:
    """Write U(-level, level) noise for every sensor: level * (2 uniform(...) - 1).

    Args:
        keys: (B, N, S) `stream_keys` of each robot's S sensor streams.
        step: the control step.
        counts: (S,) the sensors of each stream; sensor k of stream s draws k.
        level: the noise's half-width.
        noise: (B, N, sum(counts)) out, the streams' sensors one after the other.
    """
    for b in range(keys.shape[0]):
        for i in range(keys.shape[1]):
            column = 0
            for s in range(keys.shape[2]):
                stepped = jit.step_round(keys[b, i, s], step)  # the same for every draw
                for k in range(counts[s]):
                    value = _stepped_draw(stepped, np.uint64(k))
                    noise[b, i, column] = level * (2.0 * value - 1.0)
                    column += 1


@_kernel(numba.void(_read(_U8, 2), _U8, _written(_F8, 3)))
def uniform_draws(keys: NDArray[np.uint64], step: int, draws: FloatArray) -> None:
    """Write draws[b, i, k] = the uniform draw of `keys[b, i]` at (step, k) for every k."""
    for b in range(keys.shape[0]):
        for i in range(keys.shape[1]):
            stepped = jit.step_round(keys[b, i], step)
            for k in range(draws.shape[2]):
                draws[b, i, k] = _stepped_draw(stepped, np.uint64(k))


ray_circle_m = _compiled(geometry.ray_circle_distance_m)
"""`geometry.ray_circle_distance_m`, compiled: a ray starting inside the circle does not see it."""

ray_segment_m = _compiled(geometry.ray_segment_distance_m)
"""`geometry.ray_segment_distance_m`, compiled: a ray parallel to the segment misses it."""


@_compiled
def _near_walls(x: float, y: float, walls: FloatArray, apothem: float, reach: float,
                near: NDArray[np.intp]) -> int:
    """Write into `near` the walls whose face is within `reach` of (x, y); return how many."""
    count = 0
    for m in range(walls.shape[0]):
        if apothem - (x * walls[m, 4] + y * walls[m, 5]) <= reach:
            near[count] = m
            count += 1
    return count


@_compiled
def _near_peers(position: FloatArray, b: int, i: int, reach_squared: float,
                near: NDArray[np.intp]) -> int:
    """Write into `near` robot i's peers within sqrt(reach_squared); return how many."""
    count = 0
    for j in range(position.shape[1]):
        offset_x = position[b, j, 0] - position[b, i, 0]
        offset_y = position[b, j, 1] - position[b, i, 1]
        if j != i and offset_x * offset_x + offset_y * offset_y <= reach_squared:
            near[count] = j
            count += 1
    return count


@_kernel(numba.void(_F3, _F2, _F1, _F2, _F8, _F8, _F8, _F8, _F8, _F8, _written(_F8, 3)))
def proximity_hits(position: FloatArray, yaw: FloatArray, ray_angles: FloatArray,
                   walls: FloatArray, apothem: float, ring_radius: float, wall_reach: float,
                   peer_reach_squared: float, radius_squared: float, ray_range: float,
                   hits: FloatArray) -> None:
    """Write the distance from the ring along each proximity ray to the first wall or peer.

    Only the walls whose face is within `wall_reach` of the centre and the peers whose
    centre is within the square root of `peer_reach_squared` are cast; a robot with none
    reads NO_HIT on every ray without casting.

    Args:
        position: (B, N, 2) centres.
        yaw: (B, N) headings of the sensor rings.
        ray_angles: (K,) robot-frame ray directions.
        walls: (M, 6) [start x, start y, edge x, edge y, normal x, normal y] of the faces.
        apothem: distance from the arena centre to every face.
        ring_radius: where the rays start, from the centre.
        wall_reach: the farthest ray point from the centre.
        peer_reach_squared: squared centre distance beyond which a peer cannot be met.
        radius_squared: a body's squared radius.
        ray_range: a ray's length.
        hits: (B, N, K) out, metres from the ring, NO_HIT beyond `ray_range`.
    """
    num_episodes, num_robots = yaw.shape
    near_walls = np.empty(walls.shape[0], dtype=np.intp)
    near_peers = np.empty(num_robots, dtype=np.intp)
    hits[:] = NO_HIT
    for b in range(num_episodes):
        for i in range(num_robots):
            x, y = position[b, i, 0], position[b, i, 1]
            wall_count = _near_walls(x, y, walls, apothem, wall_reach, near_walls)
            peer_count = _near_peers(position, b, i, peer_reach_squared, near_peers)
            if wall_count + peer_count == 0:
                continue
            for k in range(ray_angles.size):
                angle = yaw[b, i] + ray_angles[k]
                dx, dy = math.cos(angle), math.sin(angle)
                origin_x, origin_y = x + ring_radius * dx, y + ring_radius * dy
                nearest = NO_HIT
                for m in near_walls[:wall_count]:
                    nearest = min(nearest, ray_segment_m(
                        origin_x, origin_y, dx, dy, walls[m, 0], walls[m, 1], walls[m, 2],
                        walls[m, 3]))
                for j in near_peers[:peer_count]:
                    nearest = min(nearest, ray_circle_m(
                        origin_x, origin_y, dx, dy, position[b, j, 0], position[b, j, 1],
                        radius_squared))
                if nearest <= ray_range:
                    hits[b, i, k] = nearest


@_compiled
def _hidden(entry: float, horizontal: float, climb: float, sensor_height: float,
            obstacle_height: float) -> bool:
    """Return whether an obstacle entered at `entry` metres hides the light (see `light`)."""
    return entry <= horizontal and sensor_height + climb * entry <= obstacle_height


@_compiled
def _light_hidden(position: FloatArray, b: int, i: int, dx: float, dy: float,
                  horizontal: float, climb: float, outside: bool, walls: FloatArray,
                  radius_squared: float, sensor_height: float, robot_height: float,
                  wall_height: float) -> bool:
    """Return whether a peer's body (or, for a light outside, a wall) hides the light."""
    x, y = position[b, i, 0], position[b, i, 1]
    for j in range(position.shape[1]):
        if j != i and _hidden(ray_circle_m(x, y, dx, dy, position[b, j, 0], position[b, j, 1],
                                           radius_squared),
                              horizontal, climb, sensor_height, robot_height):
            return True
    if outside:
        for m in range(walls.shape[0]):
            if _hidden(ray_segment_m(x, y, dx, dy, walls[m, 0], walls[m, 1], walls[m, 2],
                                     walls[m, 3]),
                       horizontal, climb, sensor_height, wall_height):
                return True
    return False


@_compiled
def _angular_weight(bearing: float, label_angle: float) -> float:
    """Return the share of a light at `bearing` that the sensor at `label_angle` reads.

    1 - 2 D / pi where D = |bearing - label angle| (wrapped to [0, pi]) < pi / 2, else 0.
    """
    gap = abs(np.remainder(bearing - label_angle + math.pi, 2.0 * math.pi) - math.pi)
    return 1.0 - 2.0 * gap / math.pi if gap < math.pi / 2.0 else 0.0


@_kernel(numba.void(_F3, _F2, _F2, _F1, _B1, _F2, _read(_F8, 1), _F1, _written(_F8, 3)))
def add_light(position: FloatArray, cos_yaw: FloatArray, sin_yaw: FloatArray,
              light: FloatArray, outside: bool, walls: FloatArray, model: FloatArray,
              label_angles: FloatArray, total: FloatArray) -> None:
    """Add one light's noise-free readings to every robot's light sensors.

    A robot whose line of sight to the light a peer's body or (for a light outside the
    arena) a wall hides reads nothing of it; otherwise its base reading is
    exp(-decay * d) for d = 3-D sensor-to-light distance / intensity up to the largest d,
    spread over the sensors by `_angular_weight` of the light's bearing in its frame.

    Args:
        position: (B, N, 2) centres.
        cos_yaw: (B, N) cosine of the headings.
        sin_yaw: (B, N) sine of the headings.
        light: (4,) [x, y, z, intensity] of the light.
        outside: whether the light lies outside the arena, so walls may hide it.
        walls: (M, 6) as `proximity_hits`.
        model: [radius squared of a body, sensor height, robot height, wall height, decay,
            largest scaled distance].
        label_angles: (K,) the sensors' label angles.
        total: (B, N, K) in and out, the readings of the lights added so far.
    """
    radius_squared, sensor_height, robot_height, wall_height, decay, farthest = (
        model[0], model[1], model[2], model[3], model[4], model[5])
    rise = light[2] - sensor_height
    for b in range(cos_yaw.shape[0]):
        for i in range(cos_yaw.shape[1]):
            offset_x, offset_y = light[0] - position[b, i, 0], light[1] - position[b, i, 1]
            horizontal = math.hypot(offset_x, offset_y)
            if horizontal > 0.0:
                dx, dy, climb = offset_x / horizontal, offset_y / horizontal, rise / horizontal
            else:
                dx, dy, climb = 1.0, 0.0, rise / 1.0
            scaled = math.hypot(horizontal, rise) / light[3]
            if scaled > farthest or _light_hidden(
                    position, b, i, dx, dy, horizontal, climb, outside, walls, radius_squared,
                    sensor_height, robot_height, wall_height):
                continue
            base = math.exp(-decay * scaled)
            cos, sin = cos_yaw[b, i], sin_yaw[b, i]
            bearing = math.atan2(cos * offset_y - sin * offset_x, cos * offset_x + sin * offset_y)
            for k in range(label_angles.size):
                total[b, i, k] = total[b, i, k] + base * _angular_weight(bearing, label_angles[k])


@_kernel(numba.types.UniTuple(_INDICES, 3)(_F3, _read(_U8, 2), _U8, _F8, _F8, _F8))
def surviving_messages(position: FloatArray, loss_keys: NDArray[np.uint64], step: int,
                       cutoff_squared: float, max_range: float, loss: float
                       ) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp]]:
    """Return (episode, receiver, sender) of each message in range that survives the loss.

    A pair is in range when its centres are closer than `max_range` (`cutoff_squared` is a
    generous squared pre-selection). Each unordered pair is measured once: its offset one
    way is the exact negation of the other, and hypot ignores signs. The message from j to
    i survives when uniform(loss_keys[b, i], step, draw=j) >= loss.

    Args:
        position: (B, N, 2) centres.
        loss_keys: (B, N) `stream_keys` of RAB_LOSS per receiver.
        step: the control step.
        cutoff_squared: the squared pre-selection distance.
        max_range: the sensor's range.
        loss: the probability that a message is dropped.
    """
    num_episodes, num_robots = position.shape[0], position.shape[1]
    capacity = num_episodes * num_robots * (num_robots - 1)
    episode = np.empty(capacity, dtype=np.intp)
    receiver = np.empty(capacity, dtype=np.intp)
    sender = np.empty(capacity, dtype=np.intp)
    stepped = np.empty(loss_keys.shape, dtype=np.uint64)  # each receiver's key at this step
    for b in range(num_episodes):
        for i in range(num_robots):
            stepped[b, i] = jit.step_round(loss_keys[b, i], step)
    count = 0
    for b in range(num_episodes):
        for i in range(num_robots):
            for j in range(i + 1, num_robots):
                offset_x = position[b, j, 0] - position[b, i, 0]
                offset_y = position[b, j, 1] - position[b, i, 1]
                if (offset_x * offset_x + offset_y * offset_y > cutoff_squared
                        or not math.hypot(offset_x, offset_y) < max_range):
                    continue
                if _stepped_draw(stepped[b, i], np.uint64(j)) >= loss:
                    episode[count], receiver[count], sender[count] = b, i, j
                    count += 1
                if _stepped_draw(stepped[b, j], np.uint64(i)) >= loss:
                    episode[count], receiver[count], sender[count] = b, j, i
                    count += 1
    return episode[:count], receiver[:count], sender[:count]


@_compiled
def _clear_line(position: FloatArray, b: int, first: int, second: int,
                radius_squared: float) -> bool:
    """Return whether no third robot's body lies on the segment from `first` to `second`."""
    start_x, start_y = position[b, first, 0], position[b, first, 1]
    offset_x, offset_y = position[b, second, 0] - start_x, position[b, second, 1] - start_y
    distance = math.hypot(offset_x, offset_y)
    scale = distance if distance > 0.0 else 1.0
    dx, dy = offset_x / scale, offset_y / scale
    for k in range(position.shape[1]):
        if k != first and k != second and ray_circle_m(
                start_x, start_y, dx, dy, position[b, k, 0], position[b, k, 1],
                radius_squared) <= distance:
            return False
    return True


@_kernel(numba.types.Tuple((_INDICES, _written(_F8, 1), _written(_F8, 1)))(
    _F3, _F2, _F2, _I1, _I1, _I1, _F8, _F8, _F8, _written(_B1, 3), _written(_F8, 3)))
def messages_in_sight(position: FloatArray, cos_yaw: FloatArray, sin_yaw: FloatArray,
                      episode: NDArray[np.intp], receiver: NDArray[np.intp],
                      sender: NDArray[np.intp], radius_squared: float, metres_to_cm: float,
                      range_offset_cm: float, received: NDArray[np.bool_],
                      range_cm: FloatArray) -> tuple[NDArray[np.intp], FloatArray, FloatArray]:
    """Deliver the messages of pairs in range whose line of sight is clear.

    A pair's line of sight is traced once, from the lower index to the higher, and serves
    both directions.

    Args:
        position: (B, N, 2) centres.
        cos_yaw: (B, N) cosine of the headings.
        sin_yaw: (B, N) sine of the headings.
        episode: (P,) the episode of each pair whose message survived the loss.
        receiver: (P,) its receiver.
        sender: (P,) its sender.
        radius_squared: a body's squared radius.
        metres_to_cm: the reported range is metres_to_cm * d - range_offset_cm.
        range_offset_cm: see metres_to_cm.
        received: (B, N, N) out, False on entry; True where a message arrives.
        range_cm: (B, N, N) out, zero on entry; the range of each message.

    Returns:
        The flat [b, i, j] index of each message and the arguments (y, x) of its bearing in
        the receiver's frame, each (Q,).
    """
    num_robots = position.shape[1]
    sight = np.zeros((position.shape[0], num_robots, num_robots), dtype=np.int8)  # 1 clear
    flat = np.empty(episode.size, dtype=np.intp)
    bearing_y, bearing_x = np.empty(episode.size), np.empty(episode.size)
    count = 0
    for p in range(episode.size):
        b, i, j = episode[p], receiver[p], sender[p]
        first, second = min(i, j), max(i, j)
        if sight[b, first, second] == 0:
            clear = _clear_line(position, b, first, second, radius_squared)
            sight[b, first, second] = 1 if clear else -1
        if sight[b, first, second] < 0:
            continue
        offset_x = position[b, j, 0] - position[b, i, 0]
        offset_y = position[b, j, 1] - position[b, i, 1]
        received[b, i, j] = True
        range_cm[b, i, j] = metres_to_cm * math.hypot(offset_x, offset_y) - range_offset_cm
        cos, sin = cos_yaw[b, i], sin_yaw[b, i]
        flat[count] = (b * num_robots + i) * num_robots + j
        bearing_y[count] = cos * offset_y - sin * offset_x
        bearing_x[count] = cos * offset_x + sin * offset_y
        count += 1
    return flat[:count], bearing_y[:count], bearing_x[:count]
