"""The kernels' scalar draws and sums equal `randomness` and `summation` bit for bit."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
import numpy as np

from maple_controller.randomness import step_keys, uniform_from_step_keys
from maple_controller.summation import numpy_order_sum
import maple_design.execution.jit as design_jit
from maple_design.execution.jit import ordered_sum, step_key, uniform_from_step_key
from maple_sim.jit import kernel_sources, source_digest
import maple_sim.sensors.kernels as sensor_kernels

KEYS = st.integers(0, 2**64 - 1)
COUNTERS = st.integers(0, 2**40)


@settings(deadline=None)  # the first example loads the compiled helpers
@given(key=KEYS, step=COUNTERS, draw=COUNTERS)
def test_a_draw_from_a_step_key_is_the_numpy_one(key, step, draw):
    numpy_key = step_keys(np.array([key], dtype=np.uint64), step)
    assert step_key(np.uint64(key), np.uint64(step)) == numpy_key[0]
    expected = uniform_from_step_keys(numpy_key, draw)[0]
    assert np.float64(uniform_from_step_key(numpy_key[0], np.uint64(draw))).tobytes() == \
        expected.tobytes()


@settings(deadline=None)
@given(values=hnp.arrays(np.float64, st.integers(0, 600),
                         elements=st.floats(-1e6, 1e6, allow_subnormal=True)))
def test_an_ordered_sum_adds_in_numpy_order(values):
    assert np.float64(ordered_sum(values, 0, values.size)).tobytes() == \
        np.float64(numpy_order_sum(values, 0)).tobytes()


def test_sums_of_every_length_up_to_a_thousand_add_in_numpy_order():
    rng = np.random.default_rng(3)
    for count in range(1025):
        values = rng.standard_normal(count) * 10.0 ** rng.integers(-8, 8, count)
        assert np.float64(ordered_sum(values, 0, values.size)).tobytes() == \
            np.float64(numpy_order_sum(values, 0)).tobytes(), count


def test_a_sum_at_an_offset_adds_that_slice_alone():
    values = np.arange(40.0) ** 1.5
    assert np.float64(ordered_sum(values, 7, 20)).tobytes() == \
        np.float64(numpy_order_sum(values[7:27], 0)).tobytes()


def test_negative_zeros_alone_sum_to_positive_zero():
    assert np.float64(ordered_sum(np.full(3, -0.0), 0, 3)).tobytes() == np.float64(0.0).tobytes()
    assert np.float64(ordered_sum(np.zeros(0), 0, 0)).tobytes() == np.float64(0.0).tobytes()


def test_the_cache_stamp_covers_every_source_a_kernel_reads():
    names = {(path.parent.name, path.name) for path in kernel_sources(design_jit.__file__)}
    assert {('execution', 'modules.py'), ('execution', 'trees.py'),
            ('maple_controller', 'randomness.py'), ('modules', 'behaviours.py'),
            ('maple_sim', 'jit.py')} <= names
    names = {(path.parent.name, path.name) for path in kernel_sources(sensor_kernels.__file__)}
    assert {('sensors', 'kernels.py'), ('arena', 'geometry.py'),
            ('maple_controller', 'randomness.py')} <= names


def test_the_cache_stamp_changes_with_any_file(tmp_path):
    files = [tmp_path / 'a.py', tmp_path / 'b.py']
    for path in files:
        path.write_text('x = 1\n')
    before = source_digest(files)
    files[1].write_text('x = 2\n')
    assert source_digest(files) != before
    assert source_digest(reversed(files)) == source_digest(files)
