"""Keyed randomness: every random number is a pure function of (seed, stream, robot, step, draw).

An episode runs in a batch or as a graph of nodes (docs/architecture.md): a counter-based hash
instead of a shared stateful generator, so a draw does not depend on how many other draws were
made before it, on the batch it is computed in, or on the process it runs in. The batch path
and a single controller node therefore draw the same numbers for the same robot and step.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
import numbers

import numpy as np
from numpy.typing import ArrayLike, NDArray

MAX_SEED = 2**64 - 1


@enum.unique
class Stream(enum.IntEnum):
    """Every independent purpose that draws random numbers in the suite.

    A stream value is part of the hash key, so two purposes never share numbers. Add new
    purposes here, never reuse a value.
    """

    PLACEMENT_POSITION = 1
    PLACEMENT_HEADING = 2
    WHEEL_NOISE = 3
    PROXIMITY_NOISE = 4
    LIGHT_NOISE = 5
    GROUND_NOISE = 6
    RAB_LOSS = 7
    EXPLORATION_TURN_STEPS = 8
    EXPLORATION_TURN_DIRECTION = 9
    CONDITION_PROBABILITY = 10
    TRANSITION_ORDER = 11
    ACTION_SUCCESS = 12
    RACE_INSTANCES = 13
    RACE_SAMPLING = 14
    EVOLUTION = 15


class SeedError(ValueError):
    """A seed that is not an integer in [0, 2**64 - 1]."""


# The hash's constants: SplitMix64's increment and multipliers, and one multiplier per key.
# Public so that a twin of the hash in Python ints (the object interpreter the tests check
# the controller against) uses the very same numbers.
GOLDEN = np.uint64(0x9E3779B97F4A7C15)
MIX_1 = np.uint64(0xBF58476D1CE4E5B9)
MIX_2 = np.uint64(0x94D049BB133111EB)
KEY_ROBOT = np.uint64(0xD6E8FEB86659FD93)
KEY_STEP = np.uint64(0xA0761D6478BD642F)
KEY_DRAW = np.uint64(0xE7037ED1A0B428DB)
TWO_TO_MINUS_53 = 2.0**-53


def check_seed(seed: object, name: str = 'seed') -> int:
    """Return `seed` as an int, or raise SeedError naming `name` and the allowed range."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise SeedError(f'{name} must be an integer in [0, {MAX_SEED}], got {seed!r}')
    if not 0 <= int(seed) <= MAX_SEED:
        raise SeedError(f'{name} must be in [0, {MAX_SEED}], got {seed}')
    return int(seed)


def _counter(name: str, value: ArrayLike) -> NDArray[np.uint64]:
    if type(value) is int and 0 <= value <= MAX_SEED:  # a step or a draw slot: the fast path
        return np.uint64(value)
    array = np.asarray(value)
    if array.dtype.kind not in 'iu':
        raise ValueError(f'{name} must be integers, got {array.dtype}')
    if (array < 0).any():
        raise ValueError(f'{name} must be non-negative')
    return array.astype(np.uint64)


def mix(x: NDArray[np.uint64]) -> NDArray[np.uint64]:
    """The SplitMix64 finaliser: a bijection of uint64 with full avalanche.

    The hash's one implementation, for uint64 arrays and scalars alike: plain code that numba
    compiles too, so the sensors' compiled draws (`maple_sim.sensors.kernels`) compile this very
    function and its rounds below. The multiplications wrap around by design; numpy warns of
    that on scalars, so callers here silence it. After the first operation it works in place
    on its own array (the input is never changed): fewer arrays to allocate.
    """
    x = x ^ (x >> _SHIFT_1)
    x *= MIX_1
    x ^= x >> _SHIFT_2
    x *= MIX_2
    x ^= x >> _SHIFT_3
    return x


_SHIFT_1, _SHIFT_2, _SHIFT_3 = np.uint64(30), np.uint64(27), np.uint64(31)
_SHIFT_MANTISSA = np.uint64(11)  # 64 - 53


def step_round(state: NDArray[np.uint64], steps: NDArray[np.uint64]) -> NDArray[np.uint64]:
    """The third of the four rounds: mixes the control step into (seed, stream, robot).

    Numba compiles it too (see `mix`); callers silence numpy's overflow warning.
    """
    return mix(state ^ (steps * KEY_STEP))


def draw_round(state: NDArray[np.uint64], draws: NDArray[np.uint64]) -> NDArray[np.uint64]:
    """The last round: mixes the draw index into (seed, stream, robot, step).

    Numba compiles it too (see `mix`); callers silence numpy's overflow warning.
    """
    return mix(state ^ (draws * KEY_DRAW + GOLDEN))


def unit_interval(bits: NDArray[np.uint64]) -> NDArray[np.float64]:
    """Map 64 random bits to float64 in [0, 1) from their top 53 bits (numba compiles it too)."""
    return np.float64(bits >> _SHIFT_MANTISSA) * TWO_TO_MINUS_53


def random_bits(
    seed: ArrayLike, stream: Stream, robot: ArrayLike, step: ArrayLike, draw: ArrayLike = 0,
) -> NDArray[np.uint64]:
    """Return 64 random bits per element of the broadcast of the integer keys.

    Args:
        seed: episode seed(s), integers in [0, 2**64 - 1].
        stream: the purpose of the draw.
        robot: robot index(es), non-negative integers.
        step: control step(s), non-negative integers.
        draw: index of the draw within (seed, stream, robot, step), non-negative integers.

    Returns:
        uint64 array shaped like the broadcast of seed, robot, step and draw.
    """
    keys = np.broadcast_arrays(
        _counter('seed', seed), _counter('robot', robot), _counter('step', step),
        _counter('draw', draw))
    seeds, robots, steps, draws = keys
    with np.errstate(over='ignore'):
        state = mix(seeds + GOLDEN * np.uint64(int(Stream(stream))))
        state = mix(state ^ (robots * KEY_ROBOT))
        return draw_round(step_round(state, steps), draws)


def uniform(
    seed: ArrayLike, stream: Stream, robot: ArrayLike, step: ArrayLike, draw: ArrayLike = 0,
) -> NDArray[np.float64]:
    """Return float64 numbers uniform in [0, 1), keyed as `random_bits`."""
    return unit_interval(random_bits(seed, stream, robot, step, draw))


def standard_normal(
    seed: ArrayLike, stream: Stream, robot: ArrayLike, step: ArrayLike, draw: ArrayLike = 0,
) -> NDArray[np.float64]:
    """Return float64 N(0, 1) numbers (Box-Muller on draws 2k and 2k + 1), keyed as `uniform`."""
    pair = 2 * np.asarray(draw, dtype=np.int64)
    radius_u = 1.0 - uniform(seed, stream, robot, step, pair)  # in (0, 1]: log is finite
    angle_u = uniform(seed, stream, robot, step, pair + 1)
    return np.sqrt(-2.0 * np.log(radius_u)) * np.cos(2.0 * np.pi * angle_u)


def integers(
    low: int, high: int, seed: ArrayLike, stream: Stream, robot: ArrayLike, step: ArrayLike,
    draw: ArrayLike = 0,
) -> NDArray[np.int64]:
    """Return int64 numbers uniform in {low, ..., high} (both included), keyed as `uniform`."""
    if high < low:
        raise ValueError(f'empty integer range [{low}, {high}]')
    span = high - low + 1
    values = np.floor(uniform(seed, stream, robot, step, draw) * span).astype(np.int64)
    return low + np.minimum(values, span - 1)


def stream_keys(seed: ArrayLike, streams: ArrayLike, robot: ArrayLike) -> NDArray[np.uint64]:
    """Return the hash state fixed by (seed, stream, robot), for many streams at once.

    The first two of the four mixing rounds of `random_bits`: a caller drawing every step
    computes them once per episode and finishes each draw with `uniform_from_keys`.

    Args:
        seed: episode seed(s), integers in [0, 2**64 - 1].
        streams: `Stream` value(s), an int array to key several purposes in one call.
        robot: robot index(es), non-negative integers.

    Returns:
        uint64 array shaped like the broadcast of seed, streams and robot.

    Raises:
        ValueError: on a stream that is not a `Stream` value, or a negative key.
    """
    stream_array = np.asarray(streams)
    if stream_array.dtype.kind not in 'iu' or not np.isin(stream_array, list(Stream)).all():
        raise ValueError(f'streams must be Stream values, got {streams!r}')
    seeds, stream_values, robots = np.broadcast_arrays(
        _counter('seed', seed), stream_array.astype(np.uint64), _counter('robot', robot))
    with np.errstate(over='ignore'):
        state = mix(seeds + GOLDEN * stream_values)
        return mix(state ^ (robots * KEY_ROBOT))


def step_keys(keys: NDArray[np.uint64], step: ArrayLike) -> NDArray[np.uint64]:
    """Return the hash state fixed by (seed, stream, robot, step): the third round of four.

    Args:
        keys: uint64 keys from `stream_keys`.
        step: control step(s), non-negative integers.

    Returns:
        uint64 array shaped like the broadcast of keys and step.
    """
    with np.errstate(over='ignore'):
        return step_round(np.asarray(keys, dtype=np.uint64), _counter('step', step))


def uniform_from_step_keys(keys: NDArray[np.uint64], draw: ArrayLike = 0) -> NDArray[np.float64]:
    """Return `uniform` from `step_keys` output, finishing the last round.

    Args:
        keys: uint64 keys from `step_keys`.
        draw: draw index(es), non-negative integers.

    Returns:
        float64 array in [0, 1) shaped like the broadcast of keys and draw, equal bit for bit
        to `uniform(seed, stream, robot, step, draw)` for the keys' (seed, stream, robot, step).
    """
    with np.errstate(over='ignore'):
        return unit_interval(draw_round(keys, _counter('draw', draw)))


@dataclass(frozen=True, eq=False)
class StepDraws:
    """The keyed draws of one control step for the (B, N) robots of a batch, on a few streams.

    Holds `step_keys` (three of the four rounds of `random_bits`) for every robot and stream,
    so that each draw of the step costs the last round only (`uniform_from_step_keys`).

    Attributes:
        streams: the streams held, in the order of `keys`.
        keys: (S, B, N) uint64.
    """

    streams: tuple[Stream, ...]
    keys: NDArray[np.uint64]

    def keys_of(self, stream: Stream) -> NDArray[np.uint64]:
        """Return the (B, N) step keys of one of the streams held."""
        return self.keys[self.streams.index(stream)]


@dataclass(frozen=True, eq=False)
class EpisodeKeys:
    """The `stream_keys` of the (B, N) robots of a batch for a few streams, fixed per episode.

    Attributes:
        streams: the streams held, in the order of `keys`.
        keys: (S, B, N) uint64.
    """

    streams: tuple[Stream, ...]
    keys: NDArray[np.uint64]

    @classmethod
    def of(cls, seeds: ArrayLike, robot_ids: ArrayLike, streams: tuple[Stream, ...]
           ) -> EpisodeKeys:
        """Key the robots of a batch.

        Args:
            seeds: (B,) episode seeds, integers in [0, 2**64 - 1].
            robot_ids: (B, N) robot ids, non-negative integers.
            streams: the streams to key.

        Returns:
            The keys, (S, B, N).
        """
        stream_values = np.array([int(stream) for stream in streams], dtype=np.int64)
        keys = stream_keys(np.asarray(seeds, dtype=np.uint64)[None, :, None],
                           stream_values[:, None, None], np.asarray(robot_ids)[None])
        return cls(tuple(streams), keys)

    def at_step(self, step: int) -> StepDraws:
        """Return the draws of one control step (the step round done for every robot)."""
        return StepDraws(self.streams, step_keys(self.keys, step))
