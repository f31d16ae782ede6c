from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.execution.controller import (
    BatchController,
    ControllerError,
    make_controller,
    MixedController,
)
from maple_controller.execution.tables import CompileError
from maple_controller.input_processing import initial_input_state, process_readings
from maple_controller.modules.catalogue import CatalogueError
from maple_controller.randomness import SeedError
from maple_controller.reference_model import SensorReadings
from maple_controller.software.automode_string import parse_software
from maple_controller.software.neural_network import NeuralNetwork
from oracles.scalar_controller import run_scalar
from support.readings import synthetic_readings
from support.software import any_maple_trees, general_trees, neural_networks, state_machines

FSM_EXAMPLE = ('--nstates 2 --s0 0 --rwm0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.57 --s1 2 '
               '--n1 1 --n1x0 0 --c1x0 2 --p1x0 0.57')
BT_EXAMPLE = ('--nroot 3 --nchildroot 1 --n0 0 --nchild0 2 --n00 6 --c00 5 --p00 0.26 '
              '--n01 5 --a01 1 --p01 0')
V = 0.12
FIELDS = ('proximity', 'light', 'ground', 'rab_received', 'rab_range_cm', 'rab_bearing_rad')


def robot_slice(readings, episode, robot):
    return SensorReadings(**{field: getattr(readings, field)[episode:episode + 1,
                                                             robot:robot + 1]
                             for field in FIELDS})


def episode_slice(readings, episode):
    return SensorReadings(**{field: getattr(readings, field)[episode:episode + 1]
                             for field in FIELDS})


def run(software, seeds, sequence, robot_ids=None, profile='automode'):
    controller = make_controller(software, profile, num_robots=sequence[0].num_robots)
    controller.reset(seeds, robot_ids)
    commands = [controller.step(readings, step) for step, readings in enumerate(sequence)]
    return np.stack([command.wheel_speeds() for command in commands])


def check_batch_equals_separate_runs_and_robots_alone(software, profile, seed):
    num_robots, steps = 4, 30
    seeds = [seed + 101 * index for index in range(len(software))]
    sequence = synthetic_readings(seed, len(software), num_robots, steps)
    batch = run(software, seeds, sequence, profile=profile)
    assert np.isfinite(batch).all()
    for episode in range(len(software)):
        alone = run([software[episode]], [seeds[episode]],
                    [episode_slice(readings, episode) for readings in sequence],
                    profile=profile)
        assert alone.tobytes() == batch[:, episode:episode + 1].tobytes()
        for robot in range(num_robots):
            single = run([software[episode]], [seeds[episode]],
                         [robot_slice(readings, episode, robot) for readings in sequence],
                         robot_ids=[[robot]], profile=profile)
            assert single.tobytes() == batch[:, episode:episode + 1, robot:robot + 1].tobytes()


PROFILES = st.sampled_from(['automode', 'automode-bt-2018'])


@settings(max_examples=12, deadline=None)
@given(st.lists(st.one_of(any_maple_trees(), general_trees()), min_size=1, max_size=3),
       PROFILES, st.integers(0, 2**32))
def test_trees_batch_equals_separate_runs_and_each_robot_alone_bit_for_bit(
        trees, profile, seed):
    check_batch_equals_separate_runs_and_robots_alone(trees, profile, seed)


@settings(max_examples=12, deadline=None)
@given(st.lists(state_machines(), min_size=1, max_size=3), PROFILES, st.integers(0, 2**32))
def test_state_machines_batch_equals_separate_runs_and_each_robot_alone_bit_for_bit(
        machines, profile, seed):
    check_batch_equals_separate_runs_and_robots_alone(machines, profile, seed)


@settings(max_examples=6, deadline=None)
@given(st.lists(neural_networks(), min_size=1, max_size=3), st.integers(0, 2**32))
def test_networks_batch_equals_separate_runs_and_each_robot_alone_bit_for_bit(networks, seed):
    check_batch_equals_separate_runs_and_robots_alone(networks, 'automode', seed)


@settings(max_examples=8, deadline=None)
@given(st.lists(st.one_of(any_maple_trees(), state_machines(), neural_networks()), min_size=2,
                max_size=4), st.integers(0, 2**32))
def test_mixed_kinds_batch_equals_separate_runs_and_each_robot_alone_bit_for_bit(
        software, seed):
    check_batch_equals_separate_runs_and_robots_alone(software, 'automode', seed)


def test_a_mixed_batch_runs_each_kind_as_its_own_batch():
    software = [parse_software(FSM_EXAMPLE), parse_software(BT_EXAMPLE),
                parse_software(FSM_EXAMPLE)]
    controller = make_controller(software, num_robots=3)
    assert isinstance(controller, MixedController)
    assert (controller.num_episodes, controller.num_robots) == (3, 3)
    assert isinstance(make_controller(software[:1], num_robots=3), BatchController)


@pytest.mark.parametrize('text', [BT_EXAMPLE, FSM_EXAMPLE])
def test_one_robot_alone_equals_the_same_robot_in_a_batch_of_64(text):
    software = [parse_software(text)] * 64
    seeds = list(range(1000, 1064))
    sequence = synthetic_readings(3, 64, 20, 12)
    batch = run(software, seeds, sequence)
    for episode, robot in [(0, 0), (17, 5), (63, 19)]:
        single = run([software[episode]], [seeds[episode]],
                     [robot_slice(readings, episode, robot) for readings in sequence],
                     robot_ids=[[robot]])
        assert single.tobytes() == batch[:, episode:episode + 1, robot:robot + 1].tobytes()


def test_same_seed_twice_gives_the_same_commands_and_another_seed_others():
    software = [parse_software(FSM_EXAMPLE)]
    sequence = synthetic_readings(1, 1, 10, 40)
    first, again = run(software, [5], sequence), run(software, [5], sequence)
    assert first.tobytes() == again.tobytes()
    assert first.tobytes() != run(software, [6], sequence).tobytes()


def test_the_published_maple_example_stops_whatever_it_senses():
    # stop, unless fixed-probability 0.26 succeeds: then the root succeeds and stops too
    sequence = synthetic_readings(2, 2, 5, 30)
    wheels = run([parse_software(BT_EXAMPLE)] * 2, [1, 2], sequence)
    np.testing.assert_array_equal(wheels, np.zeros_like(wheels))


def floor_readings(ground, steps, num_robots):
    shape = (1, num_robots)
    light = np.zeros((*shape, 8))
    light[..., 2] = 1.0  # a light at 90 degrees, on the left
    return [SensorReadings(
        proximity=np.zeros((*shape, 8)), light=light, ground=np.full((*shape, 3), ground),
        rab_received=np.zeros((*shape, num_robots), bool),
        rab_range_cm=np.zeros((*shape, num_robots)),
        rab_bearing_rad=np.zeros((*shape, num_robots))) for _ in range(steps)]


def test_the_published_chocolate_example_explores_then_follows_the_light_on_black():
    robots = 10
    sequence = floor_readings(0.0, 40, robots) + floor_readings(1.0, 40, robots)
    wheels = run([parse_software(FSM_EXAMPLE)], [4], sequence)[:, 0]
    straight = (wheels == V).all(axis=-1)
    towards_light = wheels[..., 0] < wheels[..., 1]  # phototaxis turns left, to the light
    assert straight[:4].all()  # exploring: the floor majority turns black at step 3
    assert towards_light[35:40].all()  # on black, every robot has switched (p 0.57 per step)
    assert straight[75:].all()  # on white, every robot is back to exploration
    assert (straight | towards_light).all()


def test_issue_5_the_reference_aggregation_dummy_stops_for_good_on_black():
    # state 1 (stop) has no `--n1`: no transitions, so back on gray the robots stay stopped
    dummy = parse_software('--nstates 2 --s0 0 --rwm0 50 --n0 1 --n0x0 0 --c0x0 0 --p0x0 1 '
                           '--s1 1')
    robots = 10
    sequence = floor_readings(0.5, 5, robots) + floor_readings(0.0, 10, robots) + \
        floor_readings(0.5, 30, robots)
    wheels = run([dummy], [4], sequence)[:, 0]
    assert (wheels[:5] == V).all()  # exploring on gray
    assert (wheels[15:] == 0.0).all()  # stopped on black (p 1), and never leaves stop


def test_controllers_reject_misuse_naming_the_argument():
    controller = make_controller([parse_software(BT_EXAMPLE)], num_robots=2)
    readings = floor_readings(0.5, 1, 2)[0]
    with pytest.raises(ControllerError, match='reset'):
        controller.step(readings, 0)
    with pytest.raises(ControllerError, match='seeds: expected 1'):
        controller.reset([1, 2])
    with pytest.raises(SeedError, match=r'seeds\[0\]'):
        controller.reset([-1])
    with pytest.raises(ControllerError, match='robot_ids'):
        controller.reset([1], robot_ids=[1, 2, 3])
    controller.reset([1])
    with pytest.raises(ControllerError, match='step: expected an integer >= 0'):
        controller.step(readings, -1)
    with pytest.raises(ControllerError, match=r'readings: expected \(B, N\) = \(1, 2\)'):
        controller.step(floor_readings(0.5, 1, 3)[0], 0)
    with pytest.raises(CompileError, match=r'software\[1\]: expected BehaviourTree'):
        make_controller([parse_software(BT_EXAMPLE), 'stop'], num_robots=2)
    with pytest.raises(CatalogueError, match='unknown module profile'):
        make_controller([parse_software(BT_EXAMPLE)], 'argos', num_robots=2)
    with pytest.raises(ControllerError, match='num_robots'):
        make_controller([parse_software(BT_EXAMPLE)], num_robots=0)


def test_only_software_that_reads_the_raw_sensors_needs_them_to_plan():
    readings = floor_readings(0.5, 1, 2)[0]
    tree, network = (make_controller([software], num_robots=2) for software in (
        parse_software(BT_EXAMPLE), NeuralNetwork((0.5,) * 50)))
    for controller in (tree, network):
        controller.reset([1])
    inputs = process_readings(readings, initial_input_state(1, 2), np.arange(2))[0]
    assert tree.plan(None, inputs, 0).call is not None
    with pytest.raises(ControllerError, match='reads the raw sensors'):
        network.plan(None, inputs, 0)
    assert network.plan(readings, inputs, 0).call is None


@settings(max_examples=15, deadline=None)
@given(st.one_of(any_maple_trees(), general_trees(), state_machines()).map(lambda s: [s]),
       st.integers(0, 2**32))
def test_the_vectorised_controller_equals_per_robot_scalar_interpreters(software, seed):
    # tree_tick.tick with every leaf decided lazily when ticked, behaviour instances per
    # action path; PFSM transitions tested lazily in the keyed order until the first true
    sequence = synthetic_readings(seed, 2, 5, 25)
    batch = software * 2
    seeds = [seed, seed + 1]
    vectorised = run(batch, seeds, sequence)
    scalar = run_scalar(batch, seeds, sequence)
    assert vectorised.tobytes() == scalar.tobytes()
