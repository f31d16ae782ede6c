"""The compiled controller of the batch path gives the numpy controller's commands bit for bit.

Issue 23, item 1: on sampled software of every method and both module profiles, the two
controllers, fed the same readings, give the same wheel commands (`.tobytes()`), so every
journal, best and score of a design run is unchanged. The default tests run synthetic
readings that exercise every module; the `slow` sweep runs both missions for 1 200 steps.
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from maple_controller.execution.controller import ControllerError, make_controller
from maple_controller.execution.tables import CompileError
from maple_controller.modules.catalogue import CatalogueError, PROFILES
from maple_controller.reference_model import READINGS_FIELDS, SensorReadings
from maple_controller.software.neural_network import NeuralNetwork
from maple_design.episodes.missions import cached_mission
from maple_design.execution.controller import CompiledController, make_design_controller
from maple_design.methods.evostick import initial_weights
from maple_design.methods.methods import METHODS
from maple_design.race.sampling import sample_uniform
from maple_sim.simulation import BatchSimulation
from support.readings import synthetic_readings
from support.software import any_software

EQUALLED_METHODS = ('maple', 'maple-icfn', 'maple-nd', 'maple-fl', 'maple-cacc', 'maple-sp',
                    'chocolate', 'evostick')
PROFILE_NAMES = tuple(profile.name for profile in PROFILES)
MISSIONS = ('foraging', 'aggregation')


def sampled_software(method: str, count: int, seed: int) -> list:
    """`count` software of a method: uniform configurations, or EvoStick's initial networks."""
    if method == 'evostick':
        return [NeuralNetwork(tuple(weights)) for weights in initial_weights(seed, count)]
    space = METHODS[method].space
    return [METHODS[method].software_from_configuration(candidate.configuration)
            for candidate in sample_uniform(space, count, 1, seed)]


def command_bytes(command) -> bytes:
    return command.linear_m_s.tobytes() + command.angular_rad_s.tobytes()


def assert_same_commands(software, profile, sequence, seeds, robot_ids=None):
    num_robots = sequence[0].num_robots
    numpy_controller = make_controller(software, profile, num_robots=num_robots)
    compiled_controller = make_design_controller(software, profile, num_robots=num_robots)
    for controller in (numpy_controller, compiled_controller):
        controller.reset(seeds, robot_ids)
    for step, readings in enumerate(sequence):
        expected = numpy_controller.step(readings, step)
        assert command_bytes(compiled_controller.step(readings, step)) == \
            command_bytes(expected), f'step {step}'


@pytest.mark.parametrize('profile', PROFILE_NAMES)
@pytest.mark.parametrize('method', EQUALLED_METHODS)
def test_sampled_software_of_every_method_gives_the_numpy_commands(method, profile):
    software = sampled_software(method, 4, seed=23)
    sequence = synthetic_readings(7, len(software), 6, 80)
    assert_same_commands(software, profile, sequence, [11 + 5 * b for b in range(4)])


@pytest.mark.parametrize('profile', PROFILE_NAMES)
def test_a_batch_mixing_every_method_gives_the_numpy_commands(profile):
    software = [item for method in EQUALLED_METHODS
                for item in sampled_software(method, 2, seed=5)]
    sequence = synthetic_readings(3, len(software), 5, 60)
    assert_same_commands(software, profile, sequence, list(range(len(software))))


@settings(max_examples=25, deadline=None)
@given(software=st.lists(any_software(), min_size=1, max_size=4),
       profile=st.sampled_from(PROFILE_NAMES), seed=st.integers(0, 2**64 - 1))
def test_any_software_mixed_or_not_gives_the_numpy_commands(software, profile, seed):
    sequence = synthetic_readings(seed % 1000, len(software), 4, 25)
    assert_same_commands(software, profile, sequence, [seed] * len(software))


def test_robots_with_their_own_ids_give_the_numpy_commands():
    software = sampled_software('maple', 2, seed=1) + sampled_software('chocolate', 1, seed=1)
    sequence = synthetic_readings(9, 3, 4, 40)
    ids = np.array([[3, 0, 2, 1], [1, 2, 3, 0], [0, 1, 2, 3]])
    assert_same_commands(software, 'automode', sequence, [1, 2, 3], ids)


def test_a_robot_driven_alone_with_its_id_gives_the_numpy_commands():
    # As a controller node drives it: B = N = 1, the swarm's S senders on the message axis.
    software = sampled_software('maple-sp', 1, seed=6)
    sequence = [SensorReadings(**{field: getattr(readings, field)[:1, 2:3]
                                  for field in READINGS_FIELDS})
                for readings in synthetic_readings(5, 1, 5, 40)]
    assert_same_commands(software, 'automode-bt-2018', sequence, [77], np.array([[2]]))


def test_a_reset_starts_the_episodes_afresh():
    software = sampled_software('chocolate', 2, seed=4)
    sequence = synthetic_readings(2, 2, 3, 30)
    controller = make_design_controller(software, num_robots=3)
    runs = []
    for _ in range(2):
        controller.reset([8, 9])
        runs.append([command_bytes(controller.step(r, s)) for s, r in enumerate(sequence)])
    assert runs[0] == runs[1]


def test_the_compiled_controller_is_used_wrongly_as_the_numpy_one_is():
    software = sampled_software('maple', 1, seed=2)
    controller = make_design_controller(software, num_robots=2)
    assert isinstance(controller, CompiledController)
    readings = synthetic_readings(1, 1, 2, 1)[0]
    with pytest.raises(ControllerError, match='reset'):
        controller.step(readings, 0)
    with pytest.raises(ControllerError, match='seeds'):
        controller.reset([1, 2])
    controller.reset([1])
    with pytest.raises(ControllerError, match='step'):
        controller.step(readings, -1)
    with pytest.raises(ControllerError, match='readings'):
        controller.step(synthetic_readings(1, 1, 3, 1)[0], 0)
    with pytest.raises(ControllerError, match='num_robots'):
        make_design_controller(software, num_robots=0)
    with pytest.raises(CatalogueError):
        make_design_controller(software, 'automode-2030', num_robots=2)
    with pytest.raises(CompileError):
        make_design_controller([], num_robots=2)


def simulated_equality(method: str, profile: str, mission_name: str, steps: int) -> None:
    """Drive a simulation with the numpy controller; the compiled one must answer alike."""
    software = sampled_software(method, 6 if steps > 100 else 3, seed=101)
    mission = cached_mission(mission_name)
    seeds = [1000 + b for b in range(len(software))]
    simulation = BatchSimulation(substeps=2)
    readings = simulation.reset(mission, seeds)
    controllers = [make(software, profile, num_robots=mission.num_robots)
                   for make in (make_controller, make_design_controller)]
    for controller in controllers:
        controller.reset(seeds)
    for step in range(steps):
        expected, compiled = (controller.step(readings, step) for controller in controllers)
        assert command_bytes(compiled) == command_bytes(expected), f'step {step}'
        readings = simulation.step(expected)


@pytest.mark.parametrize('method', EQUALLED_METHODS)
def test_a_simulated_foraging_episode_gives_the_numpy_commands(method):
    simulated_equality(method, 'automode', 'foraging', 60)


@pytest.mark.slow
@pytest.mark.parametrize('mission', MISSIONS)
@pytest.mark.parametrize('profile', PROFILE_NAMES)
@pytest.mark.parametrize('method', EQUALLED_METHODS)
def test_1200_simulated_steps_give_the_numpy_commands(method, profile, mission):
    simulated_equality(method, profile, mission, 1200)
