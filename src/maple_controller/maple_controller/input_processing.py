"""The reference's RM1.2 processing: raw RM1.1 readings to module inputs, with explicit state.

Facts a.0 and b. What persists across steps (the last five ground readings and the
range-and-bearing message buffer) is an `InputState` value that `process_readings` takes and
returns; nothing is hidden. Everything is vectorised over (B, N).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike, NDArray

from maple_controller.polar import to_polar, unit_vectors, vector_sum
from maple_controller.reference_model import LABEL_ANGLES_RAD, SensorReadings
from maple_controller.summation import numpy_order_sum
from maple_controller.validation import BoolArray, FloatArray, ReadingsError

IntArray = NDArray[np.int64]

PROXIMITY_MAX_VALUE = 1.0
"""The proximity input's value is the length of the vector sum, capped here."""

LIGHT_THRESHOLD = 0.2
"""The light input is 1 when any light reading exceeds this, else 0."""

GROUND_HISTORY_STEPS = 5
GROUND_BLACK_BELOW = 0.03
GROUND_WHITE_ABOVE = 0.85
GROUND_MAJORITY_ABOVE = 10
"""Of the last 5 x 3 ground samples, more than 10 must be black (or white) to decide."""

FLOOR_BLACK = 0.0
FLOOR_GRAY = 0.5
FLOOR_WHITE = 1.0
"""The floor value g is one of these three."""

_LABEL_UNITS = unit_vectors(LABEL_ANGLES_RAD)  # the directions of the proximity and light sums

RAB_TIME_LIFE_STEPS = 10
RAB_BUFFER_STEPS = RAB_TIME_LIFE_STEPS + 1
"""A message stays in the buffer while its step >= now - 10: the last 11 steps, this one too."""




def _freeze(*arrays: NDArray) -> None:
    for array in arrays:
        array.setflags(write=False)


@dataclass(frozen=True, eq=False)
class ModuleInputs:
    """What the modules read in one step (RM1.2), for robots of any leading shape (...).

    A batch has shape (B, N); an executor may gather a subset, shaped (K,), with `take`.

    Attributes:
        proximity_value: (...) float64 in [0, 1], min(|sum of the 8 readings|, 1).
        proximity_angle_rad: (...) float64 in [-pi, pi], angle of that sum (0 if it is zero).
        light_value: (...) float64, 1 if any light reading > 0.2, else 0.
        light_angle_rad: (...) float64, angle of the light sum when light_value is 1, else 0.
        floor: (...) float64 floor value g in {0, 0.5, 1} (black, gray, white).
        neighbour_count: (...) int64, distinct senders accepted this step.
        attraction_x: (...) float64, forward component of the attraction vector for alpha = 1
            (sum over the buffered messages of 1 / (1 + range_cm) towards their bearing).
        attraction_y: (...) float64, its leftward component.
    """

    proximity_value: FloatArray
    proximity_angle_rad: FloatArray
    light_value: FloatArray
    light_angle_rad: FloatArray
    floor: FloatArray
    neighbour_count: IntArray
    attraction_x: FloatArray
    attraction_y: FloatArray

    def take(self, index: ArrayLike | tuple[ArrayLike, ...]) -> ModuleInputs:
        """Return the inputs of the robots selected by a numpy index (mask or integer arrays).

        One integer array selects along the first axis by `numpy.take` (several times faster
        than fancy indexing, with the same result).
        """
        if isinstance(index, np.ndarray) and index.dtype.kind in 'iu':
            return ModuleInputs(*(getattr(self, name).take(index, axis=0)
                                  for name in MODULE_INPUT_FIELDS))
        return ModuleInputs(*(getattr(self, name)[index] for name in MODULE_INPUT_FIELDS))


MODULE_INPUT_FIELDS = tuple(field.name for field in fields(ModuleInputs))
"""The fields of `ModuleInputs`, in order."""


@dataclass(frozen=True, eq=False)
class InputState:
    """What RM1.2 remembers between steps, for a batch of (B, N) robots.

    Attributes:
        ground_counts: (5, 2, B, N) float64, per buffered step (oldest first) how many of
            that step's 3 ground readings are black (< 0.03) and how many white (> 0.85):
            what the 15-sample majority counts. Slots not yet filled hold 0 (an
            empty sample counts as neither).
        rab_history: (11, 2, B, N) float64, per buffered step (oldest first) the forward
            and leftward components of that step's messages' attraction for alpha = 1
            (step-major, so that the buffer's sum adds whole (2, B, N) slices).
    """

    ground_counts: FloatArray
    rab_history: FloatArray


def initial_input_state(num_episodes: int, num_robots: int) -> InputState:
    """Return the state of robots that have sensed nothing yet (empty ground and message buffers).

    Args:
        num_episodes: B.
        num_robots: N.

    Returns:
        An `InputState` for (B, N) robots.
    """
    batch = (num_episodes, num_robots)
    ground = np.zeros((GROUND_HISTORY_STEPS, 2, *batch))
    rab = np.zeros((RAB_BUFFER_STEPS, 2, *batch))
    _freeze(ground, rab)
    return InputState(ground_counts=ground, rab_history=rab)


def _count(flags: BoolArray) -> FloatArray:
    """Return how many flags are set along the last axis, as float64 (exact: small counts).

    A matrix-vector product: faster than a reduction over many short rows.
    """
    return flags @ np.ones(flags.shape[-1])


def proximity_input(proximity: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Return RM1.2's proximity input: min(|vector sum|, 1) and the sum's angle.

    Args:
        proximity: (..., 8) float64 raw readings in [0, 1] at `LABEL_ANGLES_RAD`.

    Returns:
        (value, angle_rad): (...) float64 in [0, 1] and (...) float64 in [-pi, pi].
    """
    length, angle = to_polar(*vector_sum(proximity, _LABEL_UNITS))
    return np.minimum(length, PROXIMITY_MAX_VALUE), angle


def light_input(light: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Return RM1.2's binary light input and its angle.

    Args:
        light: (..., 8) float64 raw readings in [0, 1] at `LABEL_ANGLES_RAD`.

    Returns:
        (value, angle_rad): (...) float64 in {0, 1}; the angle of the vector sum of the
        readings where the value is 1, else 0.
    """
    seen = _count(light > LIGHT_THRESHOLD) > 0.0
    x, y = vector_sum(light, _LABEL_UNITS)
    angle = np.arctan2(y, x)  # the angle of `to_polar`
    return seen.astype(np.float64), np.where(seen, angle, 0.0)


def ground_counts(ground: FloatArray) -> FloatArray:
    """Return how many ground readings are black (< 0.03) and how many white (> 0.85).

    Args:
        ground: (..., K) float64 ground samples (a step's 3 readings, or 15 buffered ones).

    Returns:
        (2, ...) float64 counts, black first (exact: small integers).
    """
    return _count(np.stack([ground < GROUND_BLACK_BELOW, ground > GROUND_WHITE_ABOVE]))


def push_ground(counts_history: FloatArray, ground: FloatArray) -> FloatArray:
    """Return the ground buffer with this step's counts appended and the oldest dropped.

    Args:
        counts_history: (5, 2, B, N) float64 `ground_counts` of the buffered steps, oldest
            first.
        ground: (B, N, 3) float64 raw readings of this step.

    Returns:
        (5, 2, B, N) float64, the new buffer.
    """
    history = np.concatenate([counts_history[1:], ground_counts(ground)[None]])
    _freeze(history)
    return history


def floor_from_counts(counts: FloatArray) -> FloatArray:
    """Return the floor value g by the 15-sample majority, from `ground_counts`.

    More than 10 samples below 0.03 give black (0); otherwise more than 10 above 0.85 give
    white (1); otherwise gray (0.5). Both bounds are strict.

    Args:
        counts: (2, ...) float64 black and white `ground_counts` of the 15 samples.

    Returns:
        (...) float64 in {0, 0.5, 1}.
    """
    black, white = counts > GROUND_MAJORITY_ABOVE
    return np.where(black, FLOOR_BLACK, np.where(white, FLOOR_WHITE, FLOOR_GRAY))


def step_messages(readings: SensorReadings, robot_ids: IntArray) -> tuple[IntArray, FloatArray]:
    """Return this step's neighbour count and its messages' attraction for alpha = 1.

    RM1.2 keeps a received message unless it carries the robot's own id, or it is the first
    (here the only) message of its sender this step and its bearing is exactly 0: the
    reference's quirk, which drops such a message from both the neighbour count and the
    buffer. The count is that of the senders kept; the attraction is the sum over them of
    (1 / (1 + range_cm), bearing), added in numpy's order of a sum over the sender axis
    (`numpy_order_sum`; a sender without a kept message adds 0).

    Only the received messages are computed, as a flat list; their terms are laid out
    sender-major, so that the sum over senders adds whole slices.

    Args:
        readings: this step's readings, range-and-bearing shaped (B, N, S).
        robot_ids: (B, N) int64, each robot's id, i.e. its index on the sender axis.

    Returns:
        (count, attraction): (B, N) int64 and (2, B, N) float64, forward then leftward.
    """
    batch = readings.rab_received.shape[:2]
    robots, senders = batch[0] * batch[1], readings.num_senders
    received = np.flatnonzero(readings.rab_received)
    receiver, sender = np.divmod(received, senders)
    bearing = np.take(readings.rab_bearing_rad, received)
    kept = (sender != np.take(robot_ids, receiver)) & (bearing != 0.0)
    count = np.bincount(receiver[kept], minlength=robots)
    with np.errstate(divide='ignore'):
        weight = np.where(kept, 1.0 / (1.0 + np.take(readings.rab_range_cm, received)), 0.0)
    terms = np.zeros((senders, 2, robots))
    slot = sender * (2 * robots) + receiver
    flat = terms.reshape(-1)  # a view: faster than numpy.put
    flat[slot] = weight * np.cos(bearing)
    flat[slot + robots] = weight * np.sin(bearing)
    return count.reshape(batch), numpy_order_sum(terms, 0).reshape(2, *batch)


def push_messages(rab_history: FloatArray, attraction: FloatArray) -> FloatArray:
    """Return the message buffer with this step's attraction appended and the oldest dropped.

    Args:
        rab_history: (11, 2, B, N) float64, oldest first.
        attraction: (2, B, N) float64, this step's (`step_messages`).

    Returns:
        (11, 2, B, N) float64, the new buffer.
    """
    history = np.concatenate([rab_history[1:], attraction[None]], axis=0)
    _freeze(history)
    return history


def check_robot_ids(robot_ids: ArrayLike, num_episodes: int, num_robots: int) -> IntArray:
    """Return robot ids as a (B, N) int64 array.

    Args:
        robot_ids: integers broadcastable to (B, N), e.g. `numpy.arange(N)` for a batch.
        num_episodes: B.
        num_robots: N.

    Returns:
        (B, N) int64, read-only.

    Raises:
        ReadingsError: if the ids are not integers or do not broadcast to (B, N).
    """
    ids = np.asarray(robot_ids)
    if ids.dtype.kind not in 'iu':
        raise ReadingsError(f'robot_ids: expected integers, got {ids.dtype}')
    try:
        return np.broadcast_to(ids.astype(np.int64, copy=False), (num_episodes, num_robots))
    except ValueError:
        raise ReadingsError(
            f'robot_ids: shape {ids.shape} does not broadcast to '
            f'({num_episodes}, {num_robots})') from None


def process_readings(
    readings: SensorReadings, state: InputState, robot_ids: ArrayLike,
) -> tuple[ModuleInputs, InputState]:
    """Turn one step of raw RM1.1 readings into module inputs, as the reference's RM1.2 does.

    Args:
        readings: this step's raw readings for (B, N) robots.
        state: the state returned for the previous step, or `initial_input_state(B, N)`.
        robot_ids: integers broadcastable to (B, N): each robot's id, the sender index of its
            own messages (`numpy.arange(N)` in a batch; the namespace's id in a node).

    Returns:
        (inputs, new_state): the (B, N) module inputs and the state for the next step.

    Raises:
        ReadingsError: on robot ids that do not fit the readings.
    """
    ids = check_robot_ids(robot_ids, readings.num_episodes, readings.num_robots)
    ground_buffer = push_ground(state.ground_counts, readings.ground)
    neighbour_count, step_attraction = step_messages(readings, ids)
    rab_history = push_messages(state.rab_history, step_attraction)
    attraction_x, attraction_y = numpy_order_sum(rab_history, 0)
    proximity_value, proximity_angle = proximity_input(readings.proximity)
    light_value, light_angle = light_input(readings.light)
    inputs = ModuleInputs(
        proximity_value=proximity_value, proximity_angle_rad=proximity_angle,
        light_value=light_value, light_angle_rad=light_angle,
        floor=floor_from_counts(ground_buffer.sum(axis=0)),  # exact in any order
        neighbour_count=neighbour_count,
        attraction_x=attraction_x, attraction_y=attraction_y)
    return inputs, InputState(ground_counts=ground_buffer, rab_history=rab_history)
