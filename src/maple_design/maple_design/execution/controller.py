"""`make_design_controller`: the batch path's controller, one compiled kernel per kind of software.

A `CompiledController` has the reset/step contract of `make_controller`'s controllers and
gives their wheel commands bit for bit (`tests/maple_design/execution`), from the same
compiled tables (`executors_by_kind`). A step is one kernel call per kind of software in the
batch, each running the input processing, the software and the behaviours of its episodes'
robots one robot at a time: no per-step cost that grows with the number of array passes.
The graph path and the controller nodes keep the numpy controller, which the robot runs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from maple_controller.execution.controller import (
    check_step,
    checked_ids,
    checked_num_robots,
    checked_seeds,
    Controller,
    ControllerError,
    executors_by_kind,
)
from maple_controller.execution.executor import Executor
from maple_controller.execution.networks.step import NetworkExecutor
from maple_controller.execution.state_machines.step import MACHINE_STREAMS, StateMachineExecutor
from maple_controller.execution.trees._maple_tick import MAPLE_TREE_STREAMS, MapleTreeExecutor
from maple_controller.execution.trees.tick import TREE_STREAMS, TreeExecutor
from maple_controller.modules.catalogue import DEFAULT_PROFILE_NAME, profile_by_name
from maple_controller.randomness import EpisodeKeys, Stream
from maple_controller.reference_model import SensorReadings, WheelCommand
from maple_controller.software import ControlSoftware
from maple_design.execution.input_processing import (
    initial_histories,
    InputHistories,
    label_units,
    reading_arrays,
)
from maple_design.execution.modules import profile_values, ProfileValues
from maple_design.execution.networks import NetworkTables, projection_units, step_networks
from maple_design.execution.state_machines import (
    MachineState,
    MachineTables,
    step_state_machines,
)
from maple_design.execution.trees import (
    child_tables,
    MapleTreeTables,
    step_maple_trees,
    step_trees,
    TreeState,
    TreeTables,
)

IntArray = NDArray[np.int64]
KernelState = tuple[NDArray, ...]


@dataclass(frozen=True, eq=False)
class KindKernel:
    """The episodes of a batch that run one kind of software, and the kernel that steps them.

    Attributes:
        episodes: (K,) int64, their indices in the batch, increasing.
        streams: the random streams the kernel draws on (keyed per episode at reset).
        tables: the compiled tables of their software, as the kernel takes them (a
            NamedTuple: `trees.TreeTables` and its siblings).
        initial_state: makes the state of new episodes of N robots (arrays, updated in place).
        kernel: steps them (`trees.step_trees` and its siblings).
    """

    episodes: IntArray
    streams: tuple[Stream, ...]
    tables: tuple[NDArray, ...]
    initial_state: Callable[[int], KernelState]
    kernel: Callable[..., None]


def _behaviour_state(shape: tuple[int, ...]) -> KernelState:
    return np.zeros(shape, dtype=np.int64), np.zeros(shape, dtype=np.bool_)


def _maple_kernel(episodes: IntArray, executor: MapleTreeExecutor) -> KindKernel:
    trees = executor.compiled
    tables = MapleTreeTables(trees.num_branches, trees.condition, trees.condition_node, trees.p,
                             trees.w, trees.behaviour, trees.parameter)
    return KindKernel(episodes, MAPLE_TREE_STREAMS, tables, lambda num_robots: TreeState(
        np.zeros((len(episodes), num_robots), dtype=np.int64),
        *_behaviour_state((len(episodes), trees.sink + 1, num_robots))), step_maple_trees)


def _tree_kernel(episodes: IntArray, executor: TreeExecutor) -> KindKernel:
    trees = executor.compiled
    tables = TreeTables(trees.node_type, trees.module, trees.parameter, trees.p, trees.w,
                        trees.success_probability, *child_tables(trees))
    shape = (len(episodes), trees.num_nodes)
    return KindKernel(episodes, TREE_STREAMS, tables, lambda num_robots: TreeState(
        np.zeros((*shape, num_robots), dtype=np.int64),
        *_behaviour_state((*shape, num_robots))), step_trees)


def _machine_kernel(episodes: IntArray, executor: StateMachineExecutor) -> KindKernel:
    machines = executor.compiled
    tables = MachineTables(machines.behaviour, machines.parameter, machines.num_transitions,
                           machines.condition, machines.p, machines.w, machines.target)
    shape = (len(episodes),)
    return KindKernel(episodes, MACHINE_STREAMS, tables, lambda num_robots: MachineState(
        np.zeros((*shape, num_robots), dtype=np.int64),
        np.ones((*shape, num_robots), dtype=np.bool_),
        *_behaviour_state((*shape, num_robots))), step_state_machines)


def _network_kernel(episodes: IntArray, executor: NetworkExecutor) -> KindKernel:
    networks = executor.compiled
    tables = NetworkTables(networks.input_weights, networks.biases, projection_units())
    return KindKernel(episodes, (), tables, lambda num_robots: (), step_networks)


def kind_kernel(episodes: IntArray, executor: Executor) -> KindKernel:
    """Return the kernel of the episodes a numpy executor runs, from its compiled tables.

    Args:
        episodes: (K,) int64, the episodes of the batch the executor runs.
        executor: a numpy executor (`kinds.executor_for`).

    Raises:
        ControllerError: for an executor that has no compiled kernel.
    """
    makers = ((MapleTreeExecutor, _maple_kernel), (TreeExecutor, _tree_kernel),
              (StateMachineExecutor, _machine_kernel), (NetworkExecutor, _network_kernel))
    for kind, make_kernel in makers:
        if isinstance(executor, kind):
            return make_kernel(episodes, executor)
    raise ControllerError(f'no compiled kernel for {type(executor).__name__}')


class CompiledController:
    """A `Controller` stepping each kind of software of a batch in one compiled kernel.

    Args:
        kernels: one `KindKernel` per kind, whose episodes together are 0..B-1.
        profile: the module profile's values.
        num_episodes: B.
        num_robots: N.
    """

    def __init__(self, kernels: Sequence[KindKernel], profile: ProfileValues,
                 num_episodes: int, num_robots: int) -> None:
        self._kernels, self._profile = tuple(kernels), profile
        self._shape = (num_episodes, checked_num_robots(num_robots))
        self._units = label_units()
        self._episode: tuple[IntArray, InputHistories, list] | None = None

    @property
    def num_episodes(self) -> int:
        """B."""
        return self._shape[0]

    @property
    def num_robots(self) -> int:
        """N."""
        return self._shape[1]

    def reset(self, seeds: Sequence[int], robot_ids: ArrayLike | None = None) -> None:
        """Start new episodes; see `Controller.reset`.

        Raises:
            ControllerError: on a wrong number of seeds or ids that do not fit (B, N).
            SeedError: on a seed that is not an integer in [0, 2**64 - 1].
        """
        checked = checked_seeds(seeds, self.num_episodes)
        ids = checked_ids(robot_ids, self._shape)
        kinds = [(EpisodeKeys.of(checked[kernel.episodes], ids[kernel.episodes],
                                 kernel.streams).keys, kernel.initial_state(self.num_robots))
                 for kernel in self._kernels]
        self._episode = (ids, initial_histories(*self._shape), kinds)

    def step(self, readings: SensorReadings, step: int) -> WheelCommand:
        """Return the wheel command for this step; see `Controller.step`.

        Raises:
            ControllerError: before `reset`, on readings of another (B, N) shape, or on a
                step that is not an integer >= 0.
        """
        check_step(readings, step, self._shape)
        if self._episode is None:
            raise ControllerError('step: call reset(seeds) first')
        ids, histories, kinds = self._episode
        arrays = reading_arrays(readings)
        wheels = np.empty((*self._shape, 2))
        for kernel, (keys, state) in zip(self._kernels, kinds, strict=True):
            kernel.kernel(arrays, ids, kernel.episodes, histories, self._units, self._profile,
                          keys, np.uint64(step), kernel.tables, state, wheels)
        return WheelCommand.from_wheel_speeds(wheels)


def make_design_controller(software: Sequence[ControlSoftware],
                           profile_name: str = DEFAULT_PROFILE_NAME, *,
                           num_robots: int) -> Controller:
    """Return the compiled controller of the batch path, equal to `make_controller`'s.

    Args:
        software: B control software (trees, PFSMs or networks, mixed or not), one per
            episode.
        profile_name: the module profile, `automode` (default) or `automode-bt-2018`.
        num_robots: N, the robots per episode.

    Returns:
        A `CompiledController`; call `reset(seeds)` before the first `step`.

    Raises:
        CompileError: on an empty batch or an entry that is not control software.
        CatalogueError: on an unknown profile name.
        ControllerError: on a number of robots that is not an integer >= 1.
    """
    profile = profile_values(profile_by_name(profile_name))
    groups = executors_by_kind(software)
    kernels = [kind_kernel(episodes, executor) for episodes, executor in groups]
    return CompiledController(kernels, profile, len(software), num_robots)
