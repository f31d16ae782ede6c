from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
import numpy as np
import pytest

from maple_controller.summation import numpy_order_sum

FLOATS = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 300).flatmap(lambda n: st.tuples(
    hnp.arrays(np.float64, st.tuples(st.integers(1, 3), st.just(n), st.integers(1, 4)),
               elements=FLOATS | st.sampled_from([0.0, -0.0])),
    st.integers(0, 2))))
def test_the_sum_equals_numpys_sum_of_a_contiguous_axis_bit_for_bit(case):
    values, axis = case
    contiguous = np.ascontiguousarray(np.moveaxis(values, axis, -1))
    assert numpy_order_sum(values, axis).tobytes() == contiguous.sum(axis=-1).tobytes()


@pytest.mark.parametrize('shape', [(64, 20, 8), (64, 20, 20), (11, 64, 20), (3, 1, 5)])
def test_the_shapes_the_input_processing_sums(shape):
    values = np.random.default_rng(7).standard_normal(shape)
    for axis in range(len(shape)):
        contiguous = np.ascontiguousarray(np.moveaxis(values, axis, -1))
        assert numpy_order_sum(values, axis).tobytes() == contiguous.sum(axis=-1).tobytes()


def test_signed_zeros_add_up_as_numpy_adds_them():
    for row in ([-0.0], [-0.0, -0.0], [-0.0] * 9, [0.0, -0.0], [-0.0] * 8 + [0.0]):
        values = np.array([row])
        assert numpy_order_sum(values, 1).tobytes() == values.sum(axis=1).tobytes()


def test_the_halves_of_a_long_axis_split_at_a_multiple_of_8():
    values = np.zeros(300)
    values[[0, 144]] = 1.0, 2.0**-53  # a tiny term, kept or lost by the order of additions
    values[143] = -1.0
    assert numpy_order_sum(values, 0).tobytes() == values.sum().tobytes()


def test_no_entries_sum_to_positive_zero():
    assert numpy_order_sum(np.zeros((2, 0)), 1).tobytes() == np.zeros(2).tobytes()
