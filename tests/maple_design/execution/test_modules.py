"""The compiled conditions and behaviours equal the batched ones of `maple_controller.modules`."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.input_processing import MODULE_INPUT_FIELDS, ModuleInputs
from maple_controller.modules.behaviours import BehaviourState, run_behaviours_by_code
from maple_controller.modules.catalogue import Behaviour, Condition, PROFILES
from maple_controller.modules.conditions import condition_probability as batched_probability
from maple_controller.randomness import step_keys
from maple_design.execution.jit import compiled
from maple_design.execution.modules import condition_probability, profile_values, run_behaviour

ANGLES = st.sampled_from([0.0, -0.0, math.pi, -math.pi, math.pi / 2, -math.pi / 2, 1e-300]) | \
    st.floats(-math.pi, math.pi)
UNIT = st.sampled_from([0.0, 0.1, 0.5, 1.0]) | st.floats(0.0, 1.0)


@st.composite
def robot_inputs(draw: st.DrawFn) -> tuple[float, ...]:
    """One robot's module inputs, edge values (zero vectors, thresholds) included."""
    attraction = st.sampled_from([0.0, 0.01, -0.02]) | st.floats(-3.0, 3.0)
    return (draw(UNIT), draw(ANGLES), float(draw(st.booleans())), draw(ANGLES),
            draw(st.sampled_from([0.0, 0.5, 1.0])), float(draw(st.integers(0, 19))),
            draw(attraction), draw(attraction))


def batched(rows: list[tuple[float, ...]]) -> ModuleInputs:
    columns = np.array(rows).T
    values = {name: column for name, column in zip(MODULE_INPUT_FIELDS, columns, strict=True)}
    values['neighbour_count'] = values['neighbour_count'].astype(np.int64)
    return ModuleInputs(**values)


@settings(max_examples=300, deadline=None)
@given(rows=st.lists(robot_inputs(), min_size=1, max_size=6),
       condition=st.sampled_from(list(Condition) + [-1]),
       p=st.sampled_from([0.0, 1.0, 10.0]) | st.floats(0.0, 10.0),
       w=st.sampled_from([0.0, 20.0]) | st.floats(0.0, 20.0),
       profile=st.sampled_from(PROFILES))
def test_a_condition_has_the_batched_probability(rows, condition, p, w, profile):
    expected = batched_probability(np.full(len(rows), int(condition)), batched(rows),
                                   np.full(len(rows), p), np.full(len(rows), w), profile)
    for row, value in zip(rows, expected, strict=True):
        compiled = condition_probability(int(condition), np.array(row), p, w,
                                         profile_values(profile))
        assert np.float64(compiled).tobytes() == value.tobytes()


@settings(max_examples=300, deadline=None)
@given(rows=st.lists(robot_inputs(), min_size=1, max_size=6),
       behaviour=st.sampled_from(list(Behaviour) + [-1]),
       parameter=st.sampled_from([1.0, 5.0, 100.0]) | st.floats(1.0, 100.0),
       turn=st.tuples(st.integers(0, 5), st.booleans()), key=st.integers(0, 2**64 - 1),
       profile=st.sampled_from(PROFILES))
def test_a_behaviour_gives_the_batched_wheels_and_state(rows, behaviour, parameter, turn, key,
                                                        profile):
    count = len(rows)
    turn_keys = step_keys(np.full(count, key, dtype=np.uint64), 3)
    state = BehaviourState(np.full(count, turn[0]), np.full(count, turn[1]))
    expected = run_behaviours_by_code(np.full(count, int(behaviour)), batched(rows),
                                      np.full(count, parameter), state, turn_keys, profile)
    for index, row in enumerate(rows):
        left, right, steps_left, turn_left = run_behaviour(
            int(behaviour), np.array(row), parameter, turn[0], turn[1], turn_keys[index],
            profile_values(profile))
        assert np.array([left, right]).tobytes() == expected.wheel_speeds_m_s[index].tobytes()
        assert (steps_left, turn_left) == (expected.state.turn_steps_left[index],
                                           expected.state.turn_left[index])


@pytest.mark.parametrize('profile', PROFILES, ids=lambda p: p.name)
def test_a_profile_is_given_to_the_kernels_without_none(profile):
    values = profile_values(profile)
    assert values.has_cos_floor == (profile.cos_floor is not None)
    assert values.obstacle_threshold == profile.obstacle_threshold



@compiled
def compiled_maths(x, y, out):
    for k in range(x.size):
        out[0, k], out[1, k] = math.cos(x[k]), math.sin(x[k])
        out[2, k], out[3, k] = math.atan2(y[k], x[k]), math.exp(x[k])
        out[4, k] = math.sqrt(abs(x[k]))


def test_the_kernels_maths_are_numpys_to_the_last_bit():
    # The kernels call cos, sin, atan2, exp and sqrt where the numpy controller calls numpy's:
    # equal under the project's NPY_DISABLE_CPU_FEATURES (ros2_ws/env.sh), which keeps numpy
    # off its AVX-512 kernels (numpy#23523).
    rng = np.random.default_rng(23)
    x = np.concatenate([rng.uniform(-2 * math.pi, 2 * math.pi, 200_000),
                        rng.standard_normal(200_000) * 30.0, [0.0, -0.0, math.pi, -math.pi]])
    y = rng.permutation(x)
    expected = np.stack([np.cos(x), np.sin(x), np.arctan2(y, x), np.exp(x),
                         np.sqrt(np.abs(x))])
    out = np.empty_like(expected)
    compiled_maths(x, y, out)
    for name, row, want in zip(('cos', 'sin', 'atan2', 'exp', 'sqrt'), out, expected,
                               strict=True):
        assert row.tobytes() == want.tobytes(), name
