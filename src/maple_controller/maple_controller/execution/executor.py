"""The `Executor` protocol: how a controller steps one compiled batch of one kind of software.

Each kind of control software (behaviour trees, Chocolate PFSMs, EvoStick networks) lives in
its own sub-package of `execution`, which compiles a batch and steps it behind this protocol.
A step is planned up to its behaviours (`StepPlan`): behaviours are elementwise over robots,
so a controller that runs several kinds at once runs every kind's behaviours in one pass.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar

from maple_controller.input_processing import ModuleInputs
from maple_controller.modules.behaviours import BehaviourCall, BehaviourOutput
from maple_controller.modules.catalogue import ModuleProfile
from maple_controller.randomness import StepDraws, Stream
from maple_controller.reference_model import SensorReadings
from maple_controller.validation import FloatArray

StateT = TypeVar('StateT')


class CompiledBatch(Protocol):
    """A compiled batch of one kind of software (B episodes)."""

    @property
    def num_episodes(self) -> int:
        """B."""


CompiledT = TypeVar('CompiledT', bound=CompiledBatch)


@dataclass(frozen=True, eq=False)
class StepPlan:
    """An executor's step up to its behaviours: run `call` (if any), then `finish` its output.

    Attributes:
        call: the (B, N) behaviours to run (one per robot), or None (networks run none).
        finish: turns the call's output (None without a call) into the (B, N, 2) wheel
            speeds and the executor's new state.
    """

    call: BehaviourCall | None
    finish: Callable[[BehaviourOutput | None], tuple[FloatArray, object]]


class ExecutorError(ValueError):
    """A plan finished without the behaviour output it asked for."""


def ran(output: BehaviourOutput | None) -> BehaviourOutput:
    """Return the output of a plan's behaviour call, refusing a call that was not run."""
    if output is None:
        raise ExecutorError('a behaviour call was planned but not run')
    return output


class Executor(Protocol[StateT]):
    """Steps one compiled batch (B episodes) of one kind of control software.

    The executor holds no episode state: `initial_state` makes it and `plan` returns the
    next one through the plan's `finish`, so one executor serves any number of resets.
    """

    @property
    def num_episodes(self) -> int:
        """B, the episodes of the compiled batch."""

    @property
    def streams(self) -> tuple[Stream, ...]:
        """The random streams a step draws on (keyed once per episode by the controller)."""

    @property
    def reads_sensors(self) -> bool:
        """The software reads the raw readings besides the module inputs (networks do)."""

    def initial_state(self, num_robots: int) -> StateT:
        """Return the state of new episodes of `num_robots` robots each."""

    def plan(self, readings: SensorReadings | None, inputs: ModuleInputs, state: StateT,
             draws: StepDraws | None, profile: ModuleProfile) -> StepPlan:
        """Plan one step from this step's module inputs and the state of the last one.

        Args:
            readings: this step's raw readings of the (B, N) robots; None is allowed for
                software that does not read them (`reads_sensors` is False).
            inputs: this step's (B, N) module inputs (`process_readings`).
            state: the state returned by the previous step's `finish`, or `initial_state`.
            draws: this step's keyed draws on `streams` (None when there are none).
            profile: the module profile.
        """


def keyed(draws: StepDraws | None) -> StepDraws:
    """Return a step's draws for an executor that draws on streams, refusing None."""
    if draws is None:
        raise ExecutorError('this software draws on random streams: expected keyed draws')
    return draws


@dataclass(frozen=True, eq=False)
class CompiledExecutor(Generic[CompiledT]):
    """What every kind's executor holds: its compiled batch, whose episodes it steps.

    Attributes:
        compiled: the compiled batch.
    """

    compiled: CompiledT

    @property
    def num_episodes(self) -> int:
        """B."""
        return self.compiled.num_episodes
