"""`robot_inputs` is RM1.2's `process_readings` for one robot, bit for bit, step after step."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np

from maple_controller.input_processing import (
    initial_input_state,
    MODULE_INPUT_FIELDS,
    process_readings,
)
from maple_design.execution.input_processing import (
    initial_histories,
    input_scratch,
    label_units,
    reading_arrays,
    robot_inputs,
)
from support.readings import sensor_readings, synthetic_readings


def compiled_inputs(sequence, robot_ids):
    """(T, B, N, 8) module inputs of every step, robot by robot."""
    shape = (sequence[0].num_episodes, sequence[0].num_robots)
    histories = initial_histories(*shape)
    terms, _ = input_scratch(reading_arrays(sequence[0]))
    steps = np.empty((len(sequence), *shape, 8))
    for step, readings in enumerate(sequence):
        for b in range(shape[0]):
            for i in range(shape[1]):
                robot_inputs(reading_arrays(readings), robot_ids[b, i], b, i, *histories,
                             label_units(), terms, steps[step, b, i])
    return steps


def numpy_inputs(sequence, robot_ids):
    state = initial_input_state(sequence[0].num_episodes, sequence[0].num_robots)
    steps = []
    for readings in sequence:
        inputs, state = process_readings(readings, state, robot_ids)
        steps.append(np.stack([np.asarray(getattr(inputs, name), dtype=np.float64)
                               for name in MODULE_INPUT_FIELDS], axis=-1))
    return np.stack(steps)


def test_synthetic_episodes_give_the_numpy_inputs_at_every_step():
    sequence = synthetic_readings(4, 3, 6, 40)
    ids = np.broadcast_to(np.arange(6), (3, 6))
    assert compiled_inputs(sequence, ids).tobytes() == numpy_inputs(sequence, ids).tobytes()


@st.composite
def reading_sequences(draw: st.DrawFn) -> list:
    """Up to 12 steps of any valid readings of one (B, N), B <= 2, N <= 4."""
    episodes, robots = draw(st.integers(1, 2)), draw(st.integers(1, 4))
    return draw(st.lists(sensor_readings(episodes, robots, episodes, robots), min_size=1,
                         max_size=12))


@settings(max_examples=40, deadline=None)
@given(sequence=reading_sequences(), shift=st.integers(0, 3))
def test_any_readings_give_the_numpy_inputs_own_messages_and_zero_bearings_included(
        sequence, shift):
    shape = (sequence[0].num_episodes, sequence[0].num_robots)
    ids = (np.arange(shape[1]) + shift)[None].repeat(shape[0], axis=0) % shape[1]
    assert compiled_inputs(sequence, ids).tobytes() == numpy_inputs(sequence, ids).tobytes()
