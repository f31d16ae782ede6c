"""The sensor kernels compile randomness's hash and geometry's ray casts: the same bits."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st
import numpy as np

from maple_controller.randomness import Stream, stream_keys
from maple_sim.arena import geometry
from maple_sim.sensors import kernels
from support.draws import uniform_from_keys

KEYS = st.integers(min_value=0, max_value=2**64 - 1)
COUNTERS = st.integers(min_value=0, max_value=2**63 - 1)
COORDINATES = st.floats(-2.0, 2.0)
ANGLES = st.floats(0.0, 2.0 * math.pi)


@given(key=KEYS, step=COUNTERS, draws=st.integers(min_value=1, max_value=40))
def test_a_compiled_draw_equals_uniform_from_keys_for_any_key_step_and_draw(key, step, draws):
    keys = np.array([[key]], dtype=np.uint64)
    compiled = np.empty((1, 1, draws))
    kernels.uniform_draws(keys, step, compiled)
    expected = uniform_from_keys(keys[..., None], step, np.arange(draws))
    assert compiled.tobytes() == expected.tobytes()


@given(seed=KEYS, step=st.integers(min_value=0, max_value=10**6))
def test_the_compiled_draws_of_a_batch_equal_uniform_from_keys(seed, step):
    keys = stream_keys(np.array([[seed], [seed ^ 1]], dtype=np.uint64), Stream.WHEEL_NOISE,
                       np.arange(5))  # (2, 5)
    draws = np.empty((2, 5, 4))
    kernels.uniform_draws(keys, step, draws)
    assert draws.tobytes() == uniform_from_keys(keys[..., None], step, np.arange(4)).tobytes()


@given(ox=COORDINATES, oy=COORDINATES, angle=ANGLES, ax=COORDINATES, ay=COORDINATES,
       ex=COORDINATES, ey=COORDINATES)
def test_the_compiled_ray_segment_cast_is_geometry_s_bit_for_bit(ox, oy, angle, ax, ay, ex, ey):
    ray = (ox, oy, math.cos(angle), math.sin(angle), ax, ay, ex, ey)
    assert kernels.ray_segment_m(*ray) == geometry.ray_segment_distance_m(*ray)


@given(ox=COORDINATES, oy=COORDINATES, angle=ANGLES, cx=COORDINATES, cy=COORDINATES,
       radius=st.floats(0.01, 1.0))
def test_the_compiled_ray_circle_cast_is_geometry_s_bit_for_bit(ox, oy, angle, cx, cy, radius):
    ray = (ox, oy, math.cos(angle), math.sin(angle), cx, cy, radius * radius)
    assert kernels.ray_circle_m(*ray) == geometry.ray_circle_distance_m(*ray)
