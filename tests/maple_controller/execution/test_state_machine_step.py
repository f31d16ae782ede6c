from __future__ import annotations

import numpy as np
import pytest

from maple_controller.execution.state_machines.compile import compile_state_machines
from maple_controller.execution.state_machines.step import (
    choose_transition,
    initial_machine_state,
    NO_TRANSITION,
)
from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.catalogue import AUTOMODE, Behaviour, Condition
from maple_controller.software.state_machine import State, StateMachine, Transition
from oracles.modules import evaluate_condition
from support.executors import fired_transitions, step_machines, transition_keys, transition_order

V = 0.12
ALWAYS = (Condition.FIXED_PROBABILITY, {'p': 1.0})
NEVER = (Condition.FIXED_PROBABILITY, {'p': 0.0})


def inputs_of(shape, proximity=0.0, light=0.0, light_angle=0.0):
    def full(value, dtype=float):
        return np.full(shape, value, dtype=dtype)
    return ModuleInputs(
        proximity_value=full(proximity), proximity_angle_rad=full(0.0), light_value=full(light),
        light_angle_rad=full(light_angle), floor=full(0.5),
        neighbour_count=full(0, np.int64), attraction_x=full(0.0), attraction_y=full(0.0))


def edge(condition, target):
    return Transition(condition[0], condition[1], target)


def run(machine, steps, num_robots=1, seed=1, inputs=None):
    compiled = compile_state_machines([machine])
    state = initial_machine_state(compiled, num_robots)
    seeds, ids = np.array([seed], dtype=np.uint64), np.arange(num_robots)[None]
    inputs = inputs_of((1, num_robots)) if inputs is None else inputs
    visited, wheels = [], []
    for step in range(steps):
        visited.append(state.current[0].tolist())
        speeds, state = step_machines(compiled, inputs, state, seeds, ids, step, AUTOMODE)
        wheels.append(speeds[0])
    return visited, wheels


def test_choose_transition_picks_the_first_true_in_key_order():
    fired = np.array([[False, True, True, False], [False, False, False, False]])
    keys = np.array([[0.1, 0.5, 0.3, 0.0], [0.1, 0.2, 0.3, 0.4]])
    # row 0: order by key is 3, 0, 2, 1; 3 and 0 are false, 2 is the first true
    # row 1: nothing fires
    assert choose_transition(fired, keys).tolist() == [2, NO_TRANSITION]


def test_transition_order_sorts_the_keyed_draws():
    keys = transition_keys(np.uint64(4), np.int64(3), 17, np.arange(4))
    assert transition_order(4, 3, 17, 4) == tuple(np.argsort(keys).tolist())
    orders = {transition_order(4, robot, step, 3) for robot in range(10) for step in range(10)}
    assert len(orders) == 6  # every permutation of three transitions occurs


def test_entry_step_runs_the_behaviour_without_testing_transitions():
    machine = StateMachine((
        State(Behaviour.STOP, {}, (edge(ALWAYS, 1),)),
        State(Behaviour.PHOTOTAXIS, {}, (edge(ALWAYS, 0),)),
    ))
    visited, wheels = run(machine, 6)
    # step 0: enter state 0 (no test); step 1: test, fire -> 1; step 2: enter 1 (no test) ...
    assert visited == [[0], [0], [1], [1], [0], [0]]
    np.testing.assert_array_equal(np.array(wheels)[:, 0],
                                  [[0, 0], [0, 0], [V, V], [V, V], [0, 0], [0, 0]])


def test_a_single_state_machine_never_leaves_its_state():
    visited, _ = run(StateMachine((State(Behaviour.STOP, {}),)), 4)
    assert visited == [[0]] * 4


def test_transitions_are_tested_in_the_keyed_random_order_and_the_first_true_fires():
    machine = StateMachine((
        State(Behaviour.STOP, {}, (edge(NEVER, 1), edge(ALWAYS, 2), edge(ALWAYS, 3))),
        State(Behaviour.STOP, {}, (edge(ALWAYS, 0),)),
        State(Behaviour.STOP, {}, (edge(ALWAYS, 0),)),
        State(Behaviour.STOP, {}, (edge(ALWAYS, 0),)),
    ))
    robots, seed = 40, 9
    visited, _ = run(machine, 3, num_robots=robots, seed=seed)
    for robot in range(robots):
        order = transition_order(seed, robot, 1, 3)
        first_true = next(slot for slot in order if slot != 0)
        assert visited[2][robot] == first_true + 1
    assert set(visited[2]) == {2, 3}


def test_the_behaviour_is_reset_on_entering_a_state():
    explore = State(Behaviour.EXPLORATION, {'rwm': 100}, (edge(ALWAYS, 1),))
    machine = StateMachine((explore, State(Behaviour.EXPLORATION, {'rwm': 100},
                                           (edge(NEVER, 0),))))
    compiled = compile_state_machines([machine])
    state = initial_machine_state(compiled, 1)
    seeds, ids = np.array([2], dtype=np.uint64), np.zeros((1, 1), dtype=np.int64)
    obstacle = inputs_of((1, 1), proximity=1.0)
    wheels_0, state = step_machines(compiled, obstacle, state, seeds, ids, 0, AUTOMODE)
    assert state.behaviour.turn_steps_left[0, 0] > 2  # detected: a long turn is pending
    wheels_1, state = step_machines(compiled, obstacle, state, seeds, ids, 1, AUTOMODE)
    assert state.current[0, 0] == 1 and wheels_1[0, 0, 0] != wheels_1[0, 0, 1]  # turning
    wheels_2, state = step_machines(compiled, obstacle, state, seeds, ids, 2, AUTOMODE)
    # entering state 1 resets exploration: it detects the obstacle anew and drives straight
    np.testing.assert_array_equal(wheels_2[0, 0], [V, V])
    np.testing.assert_array_equal(wheels_0[0, 0], [V, V])


def test_transition_conditions_are_drawn_with_slot_state_times_four_plus_transition():
    half = (Condition.FIXED_PROBABILITY, {'p': 0.5})
    machine = StateMachine((
        State(Behaviour.STOP, {}, (edge(ALWAYS, 1),)),
        State(Behaviour.STOP, {}, (edge(half, 0), edge(half, 0))),
    ))
    compiled = compile_state_machines([machine])
    robots = 16
    state = initial_machine_state(compiled, robots)
    seeds, ids = np.array([5], dtype=np.uint64), np.arange(robots)[None]
    inputs = inputs_of((1, robots))
    for step in range(3):  # enter 0, fire to 1, enter 1
        _, state = step_machines(compiled, inputs, state, seeds, ids, step, AUTOMODE)
    fired, keys = fired_transitions(compiled, inputs, state, seeds, ids, 3, AUTOMODE)
    for slot in range(2):
        expected = evaluate_condition(Condition.FIXED_PROBABILITY, inputs,
                                      np.full((1, robots), 0.5), np.zeros((1, robots)),
                                      seeds[:, None], ids, 3, 1 * 4 + slot, AUTOMODE)
        np.testing.assert_array_equal(fired[0, :, slot], expected[0])
    assert np.isfinite(keys[0]).all()


@pytest.mark.parametrize('entering', [True, False])
def test_no_keys_are_drawn_on_entry_steps(entering):
    machine = StateMachine((State(Behaviour.STOP, {}, (edge(ALWAYS, 1),)),
                            State(Behaviour.STOP, {}, (edge(ALWAYS, 0),))))
    compiled = compile_state_machines([machine])
    state = initial_machine_state(compiled, 2)
    state = type(state)(state.current, np.full((1, 2), entering), state.behaviour)
    fired, keys = fired_transitions(compiled, inputs_of((1, 2)), state,
                                    np.array([1], dtype=np.uint64), np.arange(2)[None], 0,
                                    AUTOMODE)
    assert fired[0, :, 0].tolist() == [not entering] * 2
    assert np.isinf(keys).all() == entering
