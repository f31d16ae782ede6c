from __future__ import annotations

import math

import numpy as np
import pytest

from maple_controller.execution.networks.compile import compile_networks
from maple_controller.execution.networks.step import (
    network_inputs,
    network_wheel_speeds,
    squashed_neighbour_count,
    step_networks,
)
from maple_controller.input_processing import ModuleInputs
from maple_controller.reference_model import SensorReadings
from maple_controller.software.neural_network import NeuralNetwork

V = 0.12


def readings_of(proximity, light, ground):
    return SensorReadings(
        proximity=np.array([[proximity]], dtype=float), light=np.array([[light]], dtype=float),
        ground=np.array([[ground]], dtype=float), rab_received=np.zeros((1, 1, 1), bool),
        rab_range_cm=np.zeros((1, 1, 1)), rab_bearing_rad=np.zeros((1, 1, 1)))


def module_inputs(neighbours, attraction):
    def full(value, dtype=float):
        return np.full((1, 1), value, dtype=dtype)
    return ModuleInputs(
        proximity_value=full(0.0), proximity_angle_rad=full(0.0), light_value=full(0.0),
        light_angle_rad=full(0.0), floor=full(0.5), neighbour_count=full(neighbours, np.int64),
        attraction_x=full(attraction[0]), attraction_y=full(attraction[1]))


def test_neighbour_count_is_squashed_as_one_minus_two_over_one_plus_exp():
    got = squashed_neighbour_count(np.array([0, 1, 2, 5]))
    expected = [1 - 2 / (1 + math.exp(n)) for n in (0, 1, 2, 5)]
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15)
    assert got[0] == 0.0


def test_inputs_are_raw_readings_squashed_count_and_clamped_projections():
    proximity = [0.1 * k for k in range(8)]
    light = [0.05 * k for k in range(8)]
    ground = [0.0, 0.5, 1.0]
    x = network_inputs(readings_of(proximity, light, ground), module_inputs(2, (0.3, 0.4)))
    assert x.shape == (24, 1, 1)
    x = x[:, 0, 0]
    np.testing.assert_array_equal(x[:19], proximity + light + ground)
    assert x[19] == 1 - 2 / (1 + math.exp(2))
    # V_d = (0.3, 0.4) on u at 45, 135, 225, 315 degrees; negative projections give 0
    r = math.sqrt(0.5)
    expected = [max(0.0, 0.3 * c + 0.4 * s) for c, s in ((r, r), (-r, r), (-r, -r), (r, -r))]
    np.testing.assert_allclose(x[20:], expected, rtol=0, atol=1e-15)
    assert x[22] == 0.0 and x[23] == 0.0


def test_forward_pass_equals_a_hand_computation():
    weights = [((i % 7) - 3) * 0.5 for i in range(48)] + [0.25, -1.5]
    network = NeuralNetwork(tuple(weights))
    x = np.linspace(0.0, 1.0, 24)
    got = network_wheel_speeds(compile_networks([network]), x[:, None, None])
    for k in range(2):
        activation = weights[48 + k] + sum(weights[24 * k + i] * x[i] for i in range(24))
        sigmoid = 1.0 / (1.0 + math.exp(-activation))
        assert abs(got[0, 0, k] - (0.24 * sigmoid - 0.12)) < 1e-15


@pytest.mark.parametrize('shape', [(1, 1), (1, 20), (3, 5), (21, 20)])
def test_forward_pass_adds_the_terms_to_the_bias_in_input_order_bit_for_bit(shape):
    rng = np.random.default_rng(sum(shape))
    networks = [NeuralNetwork(tuple(rng.uniform(-5.0, 5.0, 50) * 10.0 ** rng.integers(-4, 1, 50)))
                for _ in range(shape[0])]
    x = rng.random((24, *shape)) * 10.0 ** rng.integers(-8, 1, (24, *shape))
    activation = np.empty((*shape, 2))
    for b, n, k in np.ndindex(*shape, 2):
        weights = networks[b].weights
        total = weights[48 + k]
        for i in range(24):
            total = total + weights[24 * k + i] * float(x[i, b, n])
        activation[b, n, k] = total
    expected = 2.0 * V * (1.0 / (1.0 + np.exp(-activation))) - V
    got = network_wheel_speeds(compile_networks(networks), x)
    assert got.tobytes() == expected.tobytes()


def test_outputs_span_the_wheel_range_linearly():
    zero = compile_networks([NeuralNetwork((0.0,) * 50)])
    np.testing.assert_array_equal(network_wheel_speeds(zero, np.ones((24, 1, 1))), [[[0, 0]]])
    full = compile_networks([NeuralNetwork((5.0,) * 24 + (-5.0,) * 24 + (5.0, -5.0))])
    speeds = network_wheel_speeds(full, np.ones((24, 1, 1)))
    assert V - 1e-12 < speeds[0, 0, 0] <= V and -V <= speeds[0, 0, 1] < -V + 1e-12


def test_each_episode_uses_its_own_weights():
    networks = compile_networks([NeuralNetwork((0.0,) * 48 + (5.0, -5.0)),
                                 NeuralNetwork((0.0,) * 48 + (-5.0, 5.0))])
    speeds = network_wheel_speeds(networks, np.zeros((24, 2, 3)))
    assert (speeds[0, :, 0] > 0).all() and (speeds[1, :, 0] < 0).all()
    readings = readings_of([0.0] * 8, [0.0] * 8, [0.0] * 3)
    alone = step_networks(compile_networks([NeuralNetwork((0.0,) * 48 + (5.0, -5.0))]),
                          readings, module_inputs(0, (0.0, 0.0)))
    np.testing.assert_array_equal(alone[0, 0], speeds[0, 0])
