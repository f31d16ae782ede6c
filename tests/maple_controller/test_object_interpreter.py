"""The object-per-node interpreter (tests/oracles/object_interpreter.py) is a faithful baseline:
robot by robot, with its own input processing, node objects and keyed draws, it gives the
vectorised controller's wheel commands bit for bit, so the ratio the bench prints compares
two implementations of the same thing."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.execution.controller import make_controller, MixedController
from maple_controller.modules.catalogue import PROFILES
from maple_controller.randomness import MAX_SEED, Stream, uniform
from maple_controller.software.automode_string import parse_software
from maple_controller.software.neural_network import NeuralNetwork, NUM_WEIGHTS
from oracles import object_interpreter
from oracles.scalar_controller import synthetic_readings
from support.software import any_software

MAPLE = ('--nroot 3 --nchildroot 2 --n0 0 --nchild0 2 --n00 6 --c00 0 --p00 0.6 '
         '--n01 5 --a01 0 --rwm01 20 --p01 0 '
         '--n1 0 --nchild1 2 --n10 6 --c10 3 --p10 3 --w10 5 --n11 5 --a11 4 --att11 3 '
         '--p11 0')
CHOCOLATE = ('--nstates 3 --s0 0 --rwm0 30 --n0 2 --n0x0 0 --c0x0 0 --p0x0 0.5 '
             '--n0x1 1 --c0x1 5 --p0x1 0.3 '
             '--s1 5 --rep1 2 --n1 1 --n1x0 1 --c1x0 4 --p1x0 2 --w1x0 3 '
             '--s2 2 --n2 1 --n2x0 0 --c2x0 5 --p2x0 0.4')
EPISODES, ROBOTS, STEPS = 3, 4, 10


@pytest.fixture(scope='module')
def objects():
    return object_interpreter


@pytest.fixture(scope='module')
def readings():
    return synthetic_readings


def network(seed):
    return NeuralNetwork(tuple(np.random.default_rng(seed).uniform(-5.0, 5.0, NUM_WEIGHTS)))


def commands_of(controller, sequence, seeds):
    controller.reset(seeds)
    return [controller.step(readings, step) for step, readings in enumerate(sequence)]


def assert_same_commands(objects, software, profile, seeds, sequence):
    vectorised = commands_of(make_controller(software, profile, num_robots=ROBOTS), sequence,
                             seeds)
    per_robot = commands_of(objects.ObjectSwarm(software, profile, ROBOTS), sequence, seeds)
    for step, (fast, slow) in enumerate(zip(vectorised, per_robot, strict=True)):
        assert fast.identical_to(slow), f'step {step}'
    return vectorised


def test_its_dice_draw_the_suites_keyed_numbers(objects):
    for seed, robot in ((0, 0), (7, 3), (MAX_SEED, 19)):
        dice = objects.KeyedDice(seed, robot)
        for stream in Stream:
            for step, draw in ((0, 0), (1, 5), (1199, 15), (3, 2**20)):
                assert dice.uniform(stream, step, draw) == float(
                    uniform(seed, stream, robot, step, draw))


@pytest.mark.parametrize('count', [1, 3, 7, 8, 11, 20, 127, 128, 129, 300])
def test_its_sums_add_in_numpys_order(objects, count):
    rng = np.random.default_rng(count)
    values = rng.normal(size=(50, count)) * 10.0 ** rng.uniform(-8, 8, size=(50, count))
    expected = values.sum(axis=-1)
    assert [objects.numpy_sum(row) for row in values.tolist()] == expected.tolist()


@pytest.mark.parametrize('row', [[-0.0], [-0.0] * 7, [-0.0] * 8, [-0.0] * 20, [0.0, -0.0],
                                 [-0.0] * 200, [1.0, -1.0, -0.0]])
def test_its_sums_of_zeros_have_numpys_sign(objects, row):
    expected = np.array([row]).sum(axis=-1)[0]
    assert np.float64(objects.numpy_sum(row)).tobytes() == expected.tobytes()


@pytest.mark.parametrize('profile', [profile.name for profile in PROFILES])
def test_it_equals_the_mixed_controller_on_maple_chocolate_and_evostick(
        objects, readings, profile):
    # One episode of each kind, as the bench's batch mixes them.
    software = [parse_software(MAPLE), parse_software(CHOCOLATE), network(1)]
    assert isinstance(make_controller(software, profile, num_robots=ROBOTS), MixedController)
    sequence = readings(3, EPISODES, ROBOTS, STEPS)
    commands = assert_same_commands(objects, software, profile, [11, 12, 13], sequence)
    speeds = np.stack([command.wheel_speeds() for command in commands])
    assert len(np.unique(speeds)) > 20  # turns, steering and network outputs, not one value


@settings(max_examples=15, deadline=None)
@given(st.lists(any_software(), min_size=EPISODES, max_size=EPISODES),
       st.sampled_from([profile.name for profile in PROFILES]), st.integers(0, 2**32))
def test_it_equals_make_controller_on_any_software(objects, readings, software, profile, seed):
    # General trees (negations, memory selectors, actions with rho > 0), Maple's variants,
    # PFSMs and networks, mixed or not: robot by robot equals the batch bit for bit.
    sequence = readings(seed, EPISODES, ROBOTS, STEPS)
    assert_same_commands(objects, software, profile, [seed, seed + 1, seed + 2], sequence)
