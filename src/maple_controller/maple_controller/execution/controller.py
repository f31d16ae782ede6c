"""The `Controller` protocol and `make_controller`: the only entry a world needs to run software.

A controller runs one control software per episode for the (B, N) robots of a batch. Its
output for a robot depends only on (software, episode seed, robot id, that robot's own
readings history, step): every random draw is keyed by (seed, robot id, step, slot) and
every computation is elementwise over robots. So a batch of B episodes equals B runs of 1,
and one robot driven alone (B = N = 1 with its robot id, as a ROS controller node that
hosts one robot does) equals that robot inside its batch, bit for bit. A batch may mix
trees, PFSMs and networks: each kind then runs as its own sub-batch (`MixedController`),
sharing the elementwise passes (input processing, behaviours) with the others.
"""

from __future__ import annotations

from collections.abc import Sequence
import numbers
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from maple_controller.execution.executor import Executor, StepPlan
from maple_controller.execution.kinds import executor_for, SOFTWARE_KINDS
from maple_controller.execution.tables import IntArray
from maple_controller.input_processing import (
    check_robot_ids,
    initial_input_state,
    InputState,
    ModuleInputs,
    process_readings,
)
from maple_controller.modules.behaviours import (
    BehaviourCall,
    BehaviourOutput,
    concatenate_calls,
    run_behaviour_call,
    split_output,
)
from maple_controller.modules.catalogue import DEFAULT_PROFILE_NAME, ModuleProfile, profile_by_name
from maple_controller.randomness import check_seed, EpisodeKeys
from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_controller.software import ControlSoftware
from maple_controller.validation import FloatArray


class ControllerError(ValueError):
    """A controller used wrongly (stepped before reset, misfitting arguments); names it."""


class Controller(Protocol):
    """Runs control software for the (B, N) robots of a batch, one control step at a time."""

    def reset(self, seeds: Sequence[int], robot_ids: ArrayLike | None = None) -> None:
        """Start new episodes.

        Args:
            seeds: B episode seeds, integers in [0, 2**64 - 1].
            robot_ids: robot ids broadcastable to (B, N), non-negative integers; by default
                `numpy.arange(N)` (a robot's id is its index on the sender axis).
        """

    def step(self, readings: SensorReadings, step: int) -> WheelCommand:
        """Return the (B, N) wheel command for this step's readings.

        Args:
            readings: this step's raw RM1.1 readings of the (B, N) robots.
            step: the control step, an integer >= 0 (0 for the first step of an episode).
        """


def checked_seeds(seeds: Sequence[int], num_episodes: int) -> NDArray[np.uint64]:
    """Return B episode seeds as (B,) uint64, checked as `Controller.reset` documents.

    Raises:
        ControllerError: on a number of seeds other than `num_episodes`.
        SeedError: on a seed that is not an integer in [0, 2**64 - 1].
    """
    values = list(seeds)
    if len(values) != num_episodes:
        raise ControllerError(f'seeds: expected {num_episodes} (one per episode), '
                              f'got {len(values)}')
    checked = [check_seed(seed, f'seeds[{index}]') for index, seed in enumerate(values)]
    return np.array(checked, dtype=np.uint64)


def checked_ids(robot_ids: ArrayLike | None, shape: tuple[int, int]) -> IntArray:
    """Return the robot ids of `Controller.reset` as a (B, N) int64 copy (`arange(N)` by default).

    Raises:
        ControllerError: on ids that do not broadcast to `shape` or are negative.
    """
    ids = np.arange(shape[1]) if robot_ids is None else robot_ids
    try:
        checked = check_robot_ids(ids, *shape)
    except ValueError as error:
        raise ControllerError(str(error)) from None
    if (checked < 0).any():
        raise ControllerError('robot_ids: expected non-negative integers')
    return np.array(checked, dtype=np.int64)  # a copy: never a view of the caller's ids


def checked_num_robots(num_robots: int) -> int:
    """Return N, the robots per episode of a controller, checked as an integer >= 1.

    Raises:
        ControllerError: on anything else.
    """
    if isinstance(num_robots, bool) or not isinstance(num_robots, numbers.Integral) \
            or num_robots < 1:
        raise ControllerError(f'num_robots: expected an integer >= 1, got {num_robots!r}')
    return int(num_robots)


def check_step(readings: SensorReadings, step: int, expected: tuple[int, int]) -> None:
    """Check the arguments of `Controller.step` against a controller of (B, N) = `expected`.

    Raises:
        ControllerError: on a step that is not an integer >= 0, or readings of another shape.
    """
    if isinstance(step, bool) or not isinstance(step, numbers.Integral) or step < 0:
        raise ControllerError(f'step: expected an integer >= 0, got {step!r}')
    if (readings.num_episodes, readings.num_robots) != expected:
        raise ControllerError(f'readings: expected (B, N) = {expected}, got '
                              f'{(readings.num_episodes, readings.num_robots)}')


class BatchController:
    """A `Controller` for one compiled batch of control software (one kind per batch).

    Args:
        executor: the executor of the compiled batch (B episodes; `kinds.executor_for`).
        profile: the module profile.
        num_robots: N, the robots per episode this controller drives.
    """

    def __init__(self, executor: Executor, profile: ModuleProfile, num_robots: int) -> None:
        self._executor, self._profile = executor, profile
        self._num_robots = checked_num_robots(num_robots)
        self._episode: tuple[EpisodeKeys, IntArray, InputState, object] | None
        self._episode = None

    @property
    def num_episodes(self) -> int:
        """B."""
        return self._executor.num_episodes

    @property
    def num_robots(self) -> int:
        """N."""
        return self._num_robots

    @property
    def profile(self) -> ModuleProfile:
        """The module profile."""
        return self._profile

    @property
    def executor(self) -> Executor:
        """The executor of the compiled batch the controller runs."""
        return self._executor

    @property
    def reads_sensors(self) -> bool:
        """The software reads raw readings besides the module inputs (networks do)."""
        return self._executor.reads_sensors

    def reset(self, seeds: Sequence[int], robot_ids: ArrayLike | None = None) -> None:
        """Start new episodes; see `Controller.reset`.

        Raises:
            ControllerError: on a wrong number of seeds or ids that do not fit (B, N).
            SeedError: on a seed that is not an integer in [0, 2**64 - 1].
        """
        shape = (self.num_episodes, self.num_robots)
        seed_values = checked_seeds(seeds, shape[0])
        ids = checked_ids(robot_ids, shape)
        keys = EpisodeKeys.of(seed_values, ids, self._executor.streams)
        self._episode = (keys, ids, initial_input_state(*shape),
                         self._executor.initial_state(shape[1]))

    def step(self, readings: SensorReadings, step: int) -> WheelCommand:
        """Return the wheel command for this step; see `Controller.step`.

        Raises:
            ControllerError: before `reset`, on readings of another (B, N) shape, or on a
                step that is not an integer >= 0.
        """
        check_step(readings, step, (self.num_episodes, self.num_robots))
        keys, ids, input_state, state = self._started()
        inputs, input_state = process_readings(readings, input_state, ids)
        self._episode = (keys, ids, input_state, state)
        return WheelCommand.from_wheel_speeds(self.control(readings, inputs, int(step)))

    def control(self, readings: SensorReadings, inputs: ModuleInputs, step: int) -> FloatArray:
        """Run the control software one step on inputs already processed; return the wheels.

        Args:
            readings: this step's raw readings of the (B, N) robots.
            inputs: this step's (B, N) module inputs (`process_readings`).
            step: the control step, checked by the caller.

        Returns:
            (B, N, 2) float64 [left, right] wheel speeds in m/s.

        Raises:
            ControllerError: before `reset`.
        """
        plan = self.plan(readings, inputs, step)
        output = None if plan.call is None else run_behaviour_call(plan.call, inputs,
                                                                   self._profile)
        return plan.finish(output)[0]

    def plan(self, readings: SensorReadings | None, inputs: ModuleInputs, step: int) -> StepPlan:
        """Plan one step as `control` does, up to the behaviours; `finish` stores the state.

        The caller runs the plan's call (alone, or concatenated with other batches' calls:
        behaviours are elementwise over robots) and passes its output to `finish`. The raw
        readings may be None for software that reads none (`reads_sensors` is False).

        Raises:
            ControllerError: before `reset`, or without sensors for software that reads them.
        """
        if readings is None and self.reads_sensors:
            raise ControllerError('plan: this software reads the raw sensors; got None')
        keys, ids, input_state, state = self._started()
        draws = keys.at_step(step) if keys.streams else None
        plan = self._executor.plan(readings, inputs, state, draws, self._profile)

        def finish(output: BehaviourOutput | None) -> tuple[FloatArray, object]:
            wheels, new_state = plan.finish(output)
            self._episode = (keys, ids, input_state, new_state)
            return wheels, new_state

        return StepPlan(plan.call, finish)

    def _started(self) -> tuple[EpisodeKeys, IntArray, InputState, object]:
        if self._episode is None:
            raise ControllerError('step: call reset(seeds) first')
        return self._episode


class MixedController:
    """A `Controller` for a batch that mixes kinds: one `BatchController` per kind.

    Each kind's episodes run as their own batch (which equals running them separately), and
    the commands are put back in episode order. What is elementwise over robots runs once
    for the whole batch: the input processing, and the behaviours (the trees' drivers and
    the PFSMs' current states, concatenated into one `run_behaviour_call`). The controller
    keeps its episodes grouped by kind, those that run behaviours first: each step's module
    inputs are reordered once, so that every kind's inputs, and the behaviours' inputs, are
    contiguous blocks. (The readings are not: their range-and-bearing arrays are the
    largest of a step, and only their messages' sums are kept.)

    Args:
        groups: (episodes, controller) per kind: the (K,) int64 indices of the episodes of
            the batch that the controller runs, in increasing order.
        num_episodes: B.
        num_robots: N.
    """

    def __init__(self, groups: Sequence[tuple[IntArray, BatchController]], num_episodes: int,
                 num_robots: int) -> None:
        self._groups = tuple(sorted(groups, key=lambda group: group[1].reads_sensors))
        self._order = np.concatenate([episodes for episodes, _ in self._groups])
        bounds = np.cumsum([0] + [len(episodes) for episodes, _ in self._groups]).tolist()
        self._blocks = tuple(slice(start, stop)
                             for start, stop in zip(bounds[:-1], bounds[1:], strict=True))
        self._calls = slice(0, sum(len(episodes) for episodes, controller in self._groups
                                   if not controller.reads_sensors))
        self._shape = (num_episodes, num_robots)
        self._inputs: tuple[IntArray, InputState] | None = None

    @property
    def num_episodes(self) -> int:
        """B."""
        return self._shape[0]

    @property
    def num_robots(self) -> int:
        """N."""
        return self._shape[1]

    def reset(self, seeds: Sequence[int], robot_ids: ArrayLike | None = None) -> None:
        """Start new episodes; see `BatchController.reset`."""
        seed_values = checked_seeds(seeds, self.num_episodes)
        ids = checked_ids(robot_ids, self._shape)
        for episodes, controller in self._groups:
            controller.reset([int(seed) for seed in seed_values[episodes]], ids[episodes])
        self._inputs = (ids, initial_input_state(*self._shape))

    def step(self, readings: SensorReadings, step: int) -> WheelCommand:
        """Return the wheel command for this step; see `BatchController.step`.

        The input processing runs once over the whole batch (it is elementwise over robots),
        then each kind's controller runs on its episodes' inputs.
        """
        check_step(readings, step, self._shape)
        if self._inputs is None:
            raise ControllerError('step: call reset(seeds) first')
        ids, input_state = self._inputs
        inputs, input_state = process_readings(readings, input_state, ids)
        self._inputs = (ids, input_state)
        inputs = inputs.take(self._order)
        plans = [controller.plan(readings.of_episodes(episodes)
                                 if controller.reads_sensors else None,
                                 inputs.take(block), int(step))
                 for block, (episodes, controller) in zip(self._blocks, self._groups,
                                                          strict=True)]
        outputs = self._run_calls(inputs, [plan.call for plan in plans if plan.call is not None])
        wheels = np.empty((*self._shape, 2))
        for (episodes, _), plan in zip(self._groups, plans, strict=True):
            wheels[episodes] = plan.finish(outputs.pop(0) if plan.call is not None else None)[0]
        return WheelCommand.from_wheel_speeds(wheels)

    def _run_calls(self, inputs: ModuleInputs, calls: list[BehaviourCall]
                   ) -> list[BehaviourOutput]:
        """Run the behaviour calls of every kind in one pass; return each one's output."""
        if not calls:
            return []
        output = run_behaviour_call(concatenate_calls(calls), inputs.take(self._calls),
                                    self._groups[0][1].profile)
        return split_output(output, [len(call.codes) for call in calls])


def make_controller(software: Sequence[ControlSoftware], profile_name: str = DEFAULT_PROFILE_NAME,
                    *, num_robots: int) -> Controller:
    """Return a controller running `software[b]` on every robot of episode b.

    Args:
        software: B control software (trees, PFSMs or networks), one per episode. A batch
            of one kind runs as one `BatchController`, a mixed batch as a `MixedController`;
            trees all of Maple's own structure run Maple's short tick, other trees the
            general one (both give the same commands; `trees.tick.tree_executor`).
        profile_name: the module profile, `automode` (default) or `automode-bt-2018`.
        num_robots: N, the robots per episode (1 for a node hosting one robot).

    Returns:
        A `Controller`; call `reset(seeds)` before the first `step`.

    Raises:
        CompileError: on an empty batch or an entry that is not control software.
        CatalogueError: on an unknown profile name.
        ControllerError: on a number of robots that is not an integer >= 1.
    """
    profile = profile_by_name(profile_name)
    groups = executors_by_kind(software)
    if len(groups) == 1:
        return BatchController(groups[0][1], profile, num_robots)
    return MixedController([(episodes, BatchController(executor, profile, num_robots))
                            for episodes, executor in groups], len(software), num_robots)


def executors_by_kind(software: Sequence[ControlSoftware]) -> list[tuple[IntArray, Executor]]:
    """Compile a batch of control software into one executor per kind of software in it.

    Args:
        software: B control software, one per episode.

    Returns:
        (episodes, executor) per kind, in order of first appearance: the (K,) int64 indices
        of the episodes of that kind, increasing, and the executor of their compiled batch
        (`kinds.executor_for`). A batch of one kind gives one pair of all B episodes.

    Raises:
        CompileError: on an empty batch or an entry that is not control software.
    """
    batch = list(software)
    kinds = [type(item) for item in batch]
    known = all(isinstance(item, SOFTWARE_KINDS) for item in batch)
    if len(set(kinds)) <= 1 or not known:
        return [(np.arange(len(batch), dtype=np.int64), executor_for(batch))]
    groups = []
    for kind in dict.fromkeys(kinds):
        episodes = np.array([b for b, k in enumerate(kinds) if k is kind], dtype=np.int64)
        groups.append((episodes, executor_for([batch[b] for b in episodes])))
    return groups
