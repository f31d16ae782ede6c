"""An object-per-node interpreter of control software, robot by robot, in the style of py_trees.

The baseline of `bench_mixed_controller.py`: what executing a swarm costs when every robot
ticks its own objects in Python, as py_trees (or AutoMoDe's C++ classes) do. Per robot:

- `RobotSenses` turns that robot's raw RM1.1 readings into its module inputs (RM1.2: vector
  sums, binary light, the 5-step ground majority, the 10-step message buffer), with its own
  history; nothing is batched;
- a Maple (or any) tree is an object graph: composite nodes (`SelectorNode`,
  `SelectorStarNode`, `SequenceNode`, `SequenceStarNode`) and `NegationNode` whose `tick`
  calls their children's `tick`, and leaves (`ConditionLeaf`, `ActionLeaf`) that hold their
  parameters and evaluate their module on this robot alone; every action owns its behaviour
  object (never reset, facts a.3);
- a Chocolate PFSM is a `MachineProgram`: state objects, each with its own behaviour object
  and its transitions as `TransitionEdge` objects, the entry-step rule and the keyed random
  transition order of `fsm_executor`;
- an EvoStick network is a `NetworkProgram` holding its 50 weights.

Randomness is the suite's keyed hash (`randomness.uniform`), computed in Python integers by
`KeyedDice`; every draw uses the slot the vectorised executors use (a tree leaf's preorder
index, state * 4 + transition), so draws can be made lazily, only where a leaf is ticked.

Arithmetic is in Python floats, in the order numpy uses, so that the result equals the
vectorised controller's bit for bit: sums over a sensor or sender axis follow numpy's
pairwise summation (`numpy_sum`); exp and atan2 go through numpy's scalar ufuncs, because
numpy's SIMD kernels of these two (AVX-512 here) differ from the C library's `math.exp` and
`math.atan2` in the last place for some arguments; cos, sin and sqrt come from `math` (numpy
uses the same C library results for them in float64; the bench and its test check it).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
from types import MappingProxyType
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike

from maple_controller import randomness
from maple_controller.execution.networks.step import PROJECTION_ANGLES_RAD
from maple_controller.input_processing import (
    FLOOR_BLACK,
    FLOOR_GRAY,
    FLOOR_WHITE,
    GROUND_BLACK_BELOW,
    GROUND_HISTORY_STEPS,
    GROUND_MAJORITY_ABOVE,
    GROUND_WHITE_ABOVE,
    LIGHT_THRESHOLD,
    PROXIMITY_MAX_VALUE,
    RAB_BUFFER_STEPS,
)
from maple_controller.modules.behaviours import (
    ATTRACTION_OBSTACLE_GAIN,
    FRONT_HALF_ANGLE_RAD,
    MIN_VECTOR_LENGTH,
    OBSTACLE_GAIN,
)
from maple_controller.modules.catalogue import (
    Behaviour,
    Condition,
    module_spec,
    ModuleProfile,
    profile_by_name,
)
from maple_controller.modules.conditions import GRAY_FLOOR_ABOVE, UNSIGNED_WRAP, WHITE_FLOOR_FROM
from maple_controller.randomness import Stream
from maple_controller.reference_model import (
    AXLE_LENGTH_M,
    LABEL_ANGLES_RAD,
    MAX_WHEEL_SPEED_M_S,
    NUM_GROUND,
    SensorReadings,
    WheelCommand,
)
from maple_controller.software import ControlSoftware
from maple_controller.software.behaviour_tree import (
    ActionNode,
    BehaviourTree,
    ConditionNode,
    Negation,
    Node,
    NodeStatus,
    Selector,
    SelectorStar,
    SequenceStar,
)
from maple_controller.software.behaviour_tree import Sequence as SequenceComposite
from maple_controller.software.neural_network import NeuralNetwork, NUM_INPUTS
from maple_controller.software.state_machine import MAX_TRANSITIONS, StateMachine

Wheels = tuple[float, float]
"""[left, right] wheel speeds of one robot, m/s."""

STOPPED: Wheels = (0.0, 0.0)
SUCCESS, FAILURE, RUNNING = NodeStatus.SUCCESS, NodeStatus.FAILURE, NodeStatus.RUNNING
TWO_PI = 2.0 * math.pi
_PAIRWISE_BLOCK = 128  # numpy's PW_BLOCKSIZE
_EXP_SAFE_BELOW = 709.0  # np.exp of larger arguments may overflow (to inf, with a warning)

# The label angles' cosines and sines as numpy computes them for `polar.unit_vectors`.
_LABEL_COS = tuple(float(c) for c in np.cos(np.array(LABEL_ANGLES_RAD)))
_LABEL_SIN = tuple(float(s) for s in np.sin(np.array(LABEL_ANGLES_RAD)))
_PROJECTIONS = tuple((math.cos(angle), math.sin(angle)) for angle in PROJECTION_ANGLES_RAD)


# --- scalar maths in numpy's rounding -------------------------------------------------------

def atan2(y: float, x: float) -> float:
    """Return numpy's float64 arctan2 of Python floats (its SIMD kernel, not the C library's)."""
    return float(np.arctan2(y, x))


def exp(x: float) -> float:
    """Return numpy's float64 exp of a Python float; inf where it overflows (as numpy gives)."""
    if x > _EXP_SAFE_BELOW:
        with np.errstate(over='ignore'):
            return float(np.exp(x))
    return float(np.exp(x))


def numpy_sum(values: Sequence[float]) -> float:
    """Return the sum of `values` added in the order numpy's float64 `sum` adds them.

    numpy sums a contiguous axis pairwise (8 running partial sums in blocks of up to 128
    values, halves above that), not left to right, and adds the result to its starting
    value, +0.0 (so negative zeros alone sum to +0.0); a per-robot loop must follow the same
    order to round as the batch does.
    """
    return _pairwise_sum(values) + 0.0


def _pairwise_sum(values: Sequence[float]) -> float:
    count = len(values)
    if count < 8:
        total = -0.0
        for value in values:
            total += value
        return total
    if count > _PAIRWISE_BLOCK:
        half = count // 2
        half -= half % 8
        return _pairwise_sum(values[:half]) + _pairwise_sum(values[half:])
    partial = list(values[:8])
    index = 8
    while index < count - count % 8:
        for lane in range(8):
            partial[lane] += values[index + lane]
        index += 8
    total = ((partial[0] + partial[1]) + (partial[2] + partial[3])) + (
        (partial[4] + partial[5]) + (partial[6] + partial[7]))
    for value in values[index:]:
        total += value
    return total


def reciprocal(value: float) -> float:
    """Return 1 / value, +-inf for a zero as numpy's float division gives (no exception)."""
    if value == 0.0:
        return math.copysign(math.inf, value)
    return 1.0 / value


# --- keyed randomness in Python integers ----------------------------------------------------

_MASK = (1 << 64) - 1
# The hash's own constants (`randomness` is their one source of truth).
_GOLDEN = int(randomness.GOLDEN)
_MIX_1, _MIX_2 = int(randomness.MIX_1), int(randomness.MIX_2)
_KEY_ROBOT, _KEY_STEP = int(randomness.KEY_ROBOT), int(randomness.KEY_STEP)
_KEY_DRAW = int(randomness.KEY_DRAW)
_TWO_TO_MINUS_53 = 2.0**-53


def mix(value: int) -> int:
    """Return the SplitMix64 finaliser of a 64-bit integer (`randomness._mix`, in Python ints)."""
    value ^= value >> 30
    value = (value * _MIX_1) & _MASK
    value ^= value >> 27
    value = (value * _MIX_2) & _MASK
    return value ^ (value >> 31)


class KeyedDice:
    """One robot's keyed draws: `randomness.uniform(seed, stream, robot, step, draw)`.

    The (seed, stream, robot) rounds of the hash are computed once per episode and the step
    round once per (stream, step), so a draw costs one more round.
    """

    __slots__ = ('_keys', '_step', '_step_keys')

    def __init__(self, seed: int, robot: int) -> None:
        robot_key = (robot * _KEY_ROBOT) & _MASK
        self._keys = {stream: mix(mix((seed + _GOLDEN * int(stream)) & _MASK) ^ robot_key)
                      for stream in Stream}
        self._step = -1
        self._step_keys: dict[Stream, int] = {}

    def uniform(self, stream: Stream, step: int, draw: int = 0) -> float:
        """Return the robot's number in [0, 1) for (stream, step, draw)."""
        if step != self._step:
            self._step, self._step_keys = step, {}
        key = self._step_keys.get(stream)
        if key is None:
            key = self._step_keys[stream] = mix(self._keys[stream] ^ ((step * _KEY_STEP) & _MASK))
        bits = mix(key ^ ((draw * _KEY_DRAW + _GOLDEN) & _MASK))
        return (bits >> 11) * _TWO_TO_MINUS_53


# --- one robot's readings and inputs --------------------------------------------------------

class RobotReading(NamedTuple):
    """One robot's raw RM1.1 readings of one step, as a robot (or its node) receives them.

    Attributes:
        proximity: the 8 proximity readings.
        light: the 8 light readings.
        ground: the 3 ground readings.
        messages: (sender, range_cm, bearing_rad) of each message received this step.
        num_senders: the swarm size S that senders index into.
    """

    proximity: tuple[float, ...]
    light: tuple[float, ...]
    ground: tuple[float, ...]
    messages: tuple[tuple[int, float, float], ...]
    num_senders: int


def robot_readings(readings: SensorReadings) -> list[list[RobotReading]]:
    """Split a batch of readings into every robot's own, [episode][robot]."""
    proximity, light = readings.proximity.tolist(), readings.light.tolist()
    ground, ranges = readings.ground.tolist(), readings.rab_range_cm.tolist()
    bearings, received = readings.rab_bearing_rad.tolist(), readings.rab_received.tolist()
    senders = readings.num_senders

    def reading(b: int, n: int) -> RobotReading:
        messages = tuple((s, ranges[b][n][s], bearings[b][n][s])
                         for s in range(senders) if received[b][n][s])
        return RobotReading(tuple(proximity[b][n]), tuple(light[b][n]), tuple(ground[b][n]),
                            messages, senders)

    return [[reading(b, n) for n in range(readings.num_robots)]
            for b in range(readings.num_episodes)]


@dataclass(slots=True)
class RobotInputs:
    """One robot's module inputs of one step (`input_processing.ModuleInputs`, scalars)."""

    proximity_value: float
    proximity_angle_rad: float
    light_value: float
    light_angle_rad: float
    floor: float
    neighbour_count: int
    attraction_x: float
    attraction_y: float


def _polar_sum(values: Sequence[float]) -> tuple[float, float, float]:
    """Return (x, y, angle) of the vector sum of readings at the label angles."""
    x = numpy_sum([value * c for value, c in zip(values, _LABEL_COS, strict=True)])
    y = numpy_sum([value * s for value, s in zip(values, _LABEL_SIN, strict=True)])
    return x, y, atan2(y, x)


def floor_from_history(history: Sequence[float]) -> float:
    """Return the floor value g by the 15-sample majority (facts b)."""
    if sum(1 for sample in history if sample < GROUND_BLACK_BELOW) > GROUND_MAJORITY_ABOVE:
        return FLOOR_BLACK
    if sum(1 for sample in history if sample > GROUND_WHITE_ABOVE) > GROUND_MAJORITY_ABOVE:
        return FLOOR_WHITE
    return FLOOR_GRAY


class RobotSenses:
    """One robot's RM1.2 processing with its own history (ground samples, message buffer)."""

    __slots__ = ('robot_id', '_ground', '_rab_x', '_rab_y')

    def __init__(self, robot_id: int) -> None:
        self.robot_id = robot_id
        self._ground = [FLOOR_GRAY] * (GROUND_HISTORY_STEPS * NUM_GROUND)
        self._rab_x = [0.0] * RAB_BUFFER_STEPS
        self._rab_y = [0.0] * RAB_BUFFER_STEPS

    def process(self, reading: RobotReading) -> RobotInputs:
        """Return this step's inputs and remember what later steps need."""
        self._ground = self._ground[NUM_GROUND:] + list(reading.ground)
        step_x, step_y, count = self._messages(reading)
        self._rab_x = self._rab_x[1:] + [step_x]
        self._rab_y = self._rab_y[1:] + [step_y]
        prox_x, prox_y, prox_angle = _polar_sum(reading.proximity)
        seen = any(value > LIGHT_THRESHOLD for value in reading.light)
        light_angle = _polar_sum(reading.light)[2] if seen else 0.0
        return RobotInputs(
            proximity_value=min(math.sqrt(prox_x * prox_x + prox_y * prox_y),
                                PROXIMITY_MAX_VALUE),
            proximity_angle_rad=prox_angle, light_value=1.0 if seen else 0.0,
            light_angle_rad=light_angle, floor=floor_from_history(self._ground),
            neighbour_count=count, attraction_x=numpy_sum(self._rab_x),
            attraction_y=numpy_sum(self._rab_y))

    def _messages(self, reading: RobotReading) -> tuple[float, float, int]:
        """Return this step's attraction (alpha = 1) and the neighbour count (facts a.0).

        A message is dropped if it is the robot's own or its bearing is exactly 0; the sums
        run over the sender axis in numpy's order, 0 where no message was kept.
        """
        x_terms, y_terms = [0.0] * reading.num_senders, [0.0] * reading.num_senders
        count = 0
        for sender, range_cm, bearing in reading.messages:
            kept = sender != self.robot_id and bearing != 0.0
            weight = reciprocal(1.0 + range_cm) if kept else 0.0
            count += kept
            x_terms[sender] = weight * math.cos(bearing)
            y_terms[sender] = weight * math.sin(bearing)
        return numpy_sum(x_terms), numpy_sum(y_terms), count


# --- what a node's tick sees ----------------------------------------------------------------

@dataclass(slots=True)
class RobotContext:
    """What the nodes of one robot see during a step (passed down `tick`, no blackboard).

    Attributes:
        inputs: the robot's module inputs of this step.
        step: the control step.
        dice: the robot's keyed draws.
        profile: the module profile.
        wheels: the wheel speeds the last action ticked asked for.
    """

    inputs: RobotInputs
    step: int
    dice: KeyedDice
    profile: ModuleProfile
    wheels: Wheels = STOPPED


# --- the six behaviours as objects ----------------------------------------------------------

def obstacle_in_front(inputs: RobotInputs, profile: ModuleProfile) -> bool:
    """Return whether the proximity input shows an obstacle in front (facts a.2)."""
    return (inputs.proximity_value >= profile.obstacle_threshold
            and abs(inputs.proximity_angle_rad) <= FRONT_HALF_ANGLE_RAD)


def wheels_from_vector(x: float, y: float, cos_floor: float | None) -> Wheels:
    """Return AutoMoDe's wheel speeds towards a non-zero vector (`polar`, one robot)."""
    angle = atan2(y, x)
    theta = angle if 0.0 <= angle <= TWO_PI else angle % TWO_PI
    cosine = math.cos(theta)
    if cos_floor is not None:
        cosine = max(cos_floor, cosine)
    moving = math.sqrt(x * x + y * y) != 0.0
    on_left = moving and 0.0 < theta < math.pi
    left, right = (cosine, 1.0) if on_left else (1.0, cosine)
    scale = MAX_WHEEL_SPEED_M_S / max(abs(left), abs(right)) if moving else 0.0
    return left * scale, right * scale


def steer(x: float, y: float, profile: ModuleProfile) -> Wheels:
    """Return wheel speeds towards (x, y), straight ahead if it is shorter than 0.1."""
    if math.sqrt(x * x + y * y) < MIN_VECTOR_LENGTH:
        x, y = 1.0, 0.0
    return wheels_from_vector(x, y, profile.cos_floor)


def _proximity_vector(inputs: RobotInputs) -> tuple[float, float]:
    value, angle = inputs.proximity_value, inputs.proximity_angle_rad
    return value * math.cos(angle), value * math.sin(angle)


def _light_vector(inputs: RobotInputs) -> tuple[float, float]:
    value, angle = inputs.light_value, inputs.light_angle_rad
    return value * math.cos(angle), value * math.sin(angle)


class BehaviourModule(Protocol):
    """A behaviour instance: runs on one robot, may remember between steps."""

    def reset(self) -> None:
        """Go back to the state after `Init()`."""

    def run(self, context: RobotContext) -> Wheels:
        """Return this step's wheel speeds."""


class ExplorationModule:
    """Random walk; on an obstacle in front, turn in place for max(1, k) steps (facts a.2)."""

    __slots__ = ('tau', 'turn_steps_left', 'turn_left')

    def __init__(self, parameter: float) -> None:
        self.tau = int(parameter)
        self.turn_steps_left, self.turn_left = 0, False

    def reset(self) -> None:
        """Back to RANDOM_WALK."""
        self.turn_steps_left, self.turn_left = 0, False

    def run(self, context: RobotContext) -> Wheels:
        """Turn if turning, else drive straight (and start a turn on an obstacle)."""
        if self.turn_steps_left > 0:
            self.turn_steps_left -= 1
            spin = -MAX_WHEEL_SPEED_M_S if self.turn_left else MAX_WHEEL_SPEED_M_S
            return spin, -spin
        inputs = context.inputs
        if obstacle_in_front(inputs, context.profile):
            draw = context.dice.uniform(Stream.EXPLORATION_TURN_STEPS, context.step)
            self.turn_steps_left = max(1, min(math.floor(draw * self.tau), self.tau - 1))
            self.turn_left = inputs.proximity_angle_rad < 0.0
        return MAX_WHEEL_SPEED_M_S, MAX_WHEEL_SPEED_M_S


class StopModule:
    """Both wheels 0."""

    __slots__ = ()

    def reset(self) -> None:
        """Nothing to forget."""

    def run(self, context: RobotContext) -> Wheels:
        """Stand still."""
        return STOPPED


class PhototaxisModule:
    """v = L - 5 P, or v = -L - 5 P for anti-phototaxis (facts a.1)."""

    __slots__ = ('towards',)

    def __init__(self, towards: bool) -> None:
        self.towards = towards

    def reset(self) -> None:
        """Nothing to forget."""

    def run(self, context: RobotContext) -> Wheels:
        """Steer towards (or away from) the light and away from obstacles."""
        light_x, light_y = _light_vector(context.inputs)
        if not self.towards:
            light_x, light_y = -light_x, -light_y
        prox_x, prox_y = _proximity_vector(context.inputs)
        return steer(light_x - OBSTACLE_GAIN * prox_x, light_y - OBSTACLE_GAIN * prox_y,
                     context.profile)


class AttractionModule:
    """Attraction v = R - 6 P, or repulsion v = -alpha R - 5 P (or -R - 5 P) (facts a.1)."""

    __slots__ = ('alpha', 'repulsion')

    def __init__(self, parameter: float, repulsion: bool) -> None:
        self.alpha = float(math.trunc(parameter))
        self.repulsion = repulsion

    def reset(self) -> None:
        """Nothing to forget."""

    def run(self, context: RobotContext) -> Wheels:
        """Steer towards (or away from) the buffered neighbours and away from obstacles."""
        inputs, alpha = context.inputs, self.alpha
        rab_x, rab_y = alpha * inputs.attraction_x, alpha * inputs.attraction_y
        prox_x, prox_y = _proximity_vector(inputs)
        if not self.repulsion:
            return steer(rab_x - ATTRACTION_OBSTACLE_GAIN * prox_x,
                         rab_y - ATTRACTION_OBSTACLE_GAIN * prox_y, context.profile)
        if context.profile.repulsion_scales_with_alpha:
            rab_x, rab_y = alpha * rab_x, alpha * rab_y
        return steer(-rab_x - OBSTACLE_GAIN * prox_x, -rab_y - OBSTACLE_GAIN * prox_y,
                     context.profile)


def behaviour_module(behaviour: Behaviour, parameters: tuple[tuple[str, float], ...]
                     ) -> BehaviourModule:
    """Return a fresh instance of `behaviour` with its parameter."""
    spec = module_spec(behaviour)
    parameter = dict(parameters).get(spec.parameters[0].name, 0.0) if spec.parameters else 0.0
    if behaviour is Behaviour.EXPLORATION:
        return ExplorationModule(parameter)
    if behaviour is Behaviour.STOP:
        return StopModule()
    if behaviour in (Behaviour.PHOTOTAXIS, Behaviour.ANTI_PHOTOTAXIS):
        return PhototaxisModule(behaviour is Behaviour.PHOTOTAXIS)
    return AttractionModule(parameter, behaviour is Behaviour.REPULSION)


# --- the six conditions ---------------------------------------------------------------------

def floor_probability(condition: Condition, p: float, floor: float,
                      profile: ModuleProfile) -> float:
    """Return p where the floor is the condition's colour, else 0 (facts b)."""
    if condition is Condition.BLACK_FLOOR:
        return p if floor <= profile.black_floor_threshold else 0.0
    if condition is Condition.GRAY_FLOOR:
        return p if GRAY_FLOOR_ABOVE < floor < WHITE_FLOOR_FROM else 0.0
    return p if floor >= WHITE_FLOOR_FROM else 0.0


def neighbour_probability(p: float, w: float, count: int, profile: ModuleProfile) -> float:
    """Return z(n) = 1 / (1 + exp(eta (xi - n))), with the 2018 unsigned wrap if asked."""
    difference = float(math.trunc(p)) - count
    if profile.unsigned_neighbour_arithmetic and difference < 0.0:
        difference += UNSIGNED_WRAP
    return 1.0 / (1.0 + exp(w * difference))


@dataclass(frozen=True, slots=True)
class ConditionModule:
    """A condition with its parameters, evaluated on one robot with one keyed Bernoulli draw.

    Attributes:
        condition: which of the six.
        p: beta, or xi for the neighbour counts.
        w: eta (neighbour counts only).
        slot: the draw slot (the leaf's preorder index, or state * 4 + transition).
    """

    condition: Condition
    p: float
    w: float
    slot: int

    def probability(self, inputs: RobotInputs, profile: ModuleProfile) -> float:
        """Return the probability that the condition fires for these inputs."""
        condition = self.condition
        if condition is Condition.FIXED_PROBABILITY:
            return self.p
        if condition is Condition.NEIGHBOUR_COUNT:
            return neighbour_probability(self.p, self.w, inputs.neighbour_count, profile)
        if condition is Condition.INVERTED_NEIGHBOUR_COUNT:
            return 1.0 - neighbour_probability(self.p, self.w, inputs.neighbour_count, profile)
        return floor_probability(condition, self.p, inputs.floor, profile)

    def fires(self, context: RobotContext) -> bool:
        """Return whether the condition fires this step (no draw needed at probability 0)."""
        probability = self.probability(context.inputs, context.profile)
        return probability > 0.0 and (
            context.dice.uniform(Stream.CONDITION_PROBABILITY, context.step, self.slot)
            < probability)


def condition_module(condition: Condition, parameters: tuple[tuple[str, float], ...],
                     slot: int) -> ConditionModule:
    """Return the condition object of a tree leaf or a transition."""
    values = dict(parameters)
    return ConditionModule(condition, values.get('p', 0.0), values.get('w', 0.0), slot)


# --- behaviour-tree nodes -------------------------------------------------------------------

class TickNode(Protocol):
    """A tree node: ticked once per step at most."""

    def tick(self, context: RobotContext) -> NodeStatus:
        """Return the node's status this tick."""


class ConditionLeaf:
    """SUCCESS when its condition fires, otherwise FAILURE."""

    __slots__ = ('condition',)

    def __init__(self, condition: ConditionModule) -> None:
        self.condition = condition

    def tick(self, context: RobotContext) -> NodeStatus:
        """Evaluate the condition on this robot."""
        return SUCCESS if self.condition.fires(context) else FAILURE


class ActionLeaf:
    """Runs its own behaviour instance; RUNNING, or SUCCESS with probability rho."""

    __slots__ = ('behaviour', 'rho', 'slot')

    def __init__(self, behaviour: BehaviourModule, rho: float, slot: int) -> None:
        self.behaviour, self.rho, self.slot = behaviour, rho, slot

    def tick(self, context: RobotContext) -> NodeStatus:
        """Run the behaviour (the last action ticked drives the wheels)."""
        context.wheels = self.behaviour.run(context)
        if self.rho > 0.0 and (context.dice.uniform(Stream.ACTION_SUCCESS, context.step,
                                                    self.slot) < self.rho):
            return SUCCESS
        return RUNNING


class NegationNode:
    """Swaps its child's SUCCESS and FAILURE; RUNNING passes."""

    __slots__ = ('child',)

    def __init__(self, child: TickNode) -> None:
        self.child = child

    def tick(self, context: RobotContext) -> NodeStatus:
        """Tick the child and invert its answer."""
        status = self.child.tick(context)
        if status is RUNNING:
            return status
        return FAILURE if status is SUCCESS else SUCCESS


class CompositeNode:
    """Ticks children from the left until one answers other than `carry_on` (facts a.3).

    A memory node resumes from the child that last returned RUNNING and forgets it when it
    returns SUCCESS or FAILURE.
    """

    __slots__ = ('children', 'index')
    carry_on: NodeStatus = FAILURE
    remembers: bool = False

    def __init__(self, children: Sequence[TickNode]) -> None:
        self.children, self.index = tuple(children), 0

    def tick(self, context: RobotContext) -> NodeStatus:
        """Tick the children in order; see the class docstring."""
        children, carry_on = self.children, self.carry_on
        for index in range(self.index if self.remembers else 0, len(children)):
            status = children[index].tick(context)
            if status is not carry_on:
                if self.remembers:
                    self.index = index if status is RUNNING else 0
                return status
        self.index = 0
        return carry_on


class SelectorNode(CompositeNode):
    """Selector (?): the first SUCCESS or RUNNING; no memory."""

    __slots__ = ()


class SelectorStarNode(CompositeNode):
    """Selector with memory (?*)."""

    __slots__ = ()
    remembers = True


class SequenceNode(CompositeNode):
    """Sequence (->): the first FAILURE or RUNNING; no memory."""

    __slots__ = ()
    carry_on = SUCCESS


class SequenceStarNode(CompositeNode):
    """Sequence with memory (->*), Maple's root."""

    __slots__ = ()
    carry_on, remembers = SUCCESS, True


_COMPOSITE_NODES: MappingProxyType[type, type[CompositeNode]] = MappingProxyType({
    Selector: SelectorNode, SelectorStar: SelectorStarNode,
    SequenceComposite: SequenceNode, SequenceStar: SequenceStarNode,
})


def build_node(node: Node, slots: list[int]) -> TickNode:
    """Return the object graph of `node`; `slots` counts preorder indices (the draw slots)."""
    slot = len(slots)
    slots.append(slot)
    if isinstance(node, ActionNode):
        return ActionLeaf(behaviour_module(node.behaviour, node.parameters),
                          node.success_probability, slot)
    if isinstance(node, ConditionNode):
        return ConditionLeaf(condition_module(node.condition, node.parameters, slot))
    if isinstance(node, Negation):
        return NegationNode(build_node(node.child, slots))
    return _COMPOSITE_NODES[type(node)]([build_node(child, slots) for child in node.children])


# --- one robot's control software -----------------------------------------------------------

class Program(Protocol):
    """One robot's control software as objects."""

    def step(self, context: RobotContext, reading: RobotReading) -> Wheels:
        """Return this step's wheel speeds."""


class TreeProgram:
    """A behaviour tree ticked once per step; stops when the root does not return RUNNING."""

    __slots__ = ('root',)

    def __init__(self, tree: BehaviourTree) -> None:
        self.root = build_node(tree.root, [])

    def step(self, context: RobotContext, reading: RobotReading) -> Wheels:
        """Tick the root."""
        status = self.root.tick(context)
        return context.wheels if status is RUNNING else STOPPED


class TransitionEdge:
    """An outgoing edge of a PFSM state: fires when its condition does."""

    __slots__ = ('condition', 'target')

    def __init__(self, condition: ConditionModule, target: int) -> None:
        self.condition, self.target = condition, target


class MachineState:
    """A PFSM state: its own behaviour instance and its outgoing edges."""

    __slots__ = ('behaviour', 'edges')

    def __init__(self, behaviour: BehaviourModule, edges: Sequence[TransitionEdge]) -> None:
        self.behaviour, self.edges = behaviour, tuple(edges)

    def order(self, context: RobotContext) -> list[TransitionEdge]:
        """Return the edges in this step's keyed random order (`fsm_executor.transition_order`)."""
        if len(self.edges) < 2:
            return list(self.edges)
        dice, step = context.dice, context.step
        keys = [dice.uniform(Stream.TRANSITION_ORDER, step, slot)
                for slot in range(len(self.edges))]
        return [self.edges[slot] for slot in sorted(range(len(keys)), key=keys.__getitem__)]


class MachineProgram:
    """A Chocolate PFSM: entry steps run the behaviour only; later steps test transitions."""

    __slots__ = ('states', 'current', 'entering')

    def __init__(self, machine: StateMachine) -> None:
        self.states = tuple(
            MachineState(behaviour_module(state.behaviour, state.parameters), [
                TransitionEdge(condition_module(edge.condition, edge.parameters,
                                                index * MAX_TRANSITIONS + number), edge.target)
                for number, edge in enumerate(state.transitions)])
            for index, state in enumerate(machine.states))
        self.current, self.entering = 0, True

    def step(self, context: RobotContext, reading: RobotReading) -> Wheels:
        """Run the current state's behaviour, then (not on entry) the first edge that fires."""
        here = self.states[self.current]
        if self.entering:
            here.behaviour.reset()
            self.entering = False
            return here.behaviour.run(context)
        wheels = here.behaviour.run(context)
        for edge in here.order(context):
            if edge.condition.fires(context):
                self.current, self.entering = edge.target, True
                break
        return wheels


def positive_part(value: float) -> float:
    """Return numpy's `maximum(0.0, value)`: it keeps a negative zero, Python's max does not."""
    return value if value >= 0.0 else 0.0


def squashed_count(count: int) -> float:
    """Return 1 - 2 / (1 + exp(n)), the network's neighbour-count input."""
    return 1.0 - 2.0 / (1.0 + exp(float(count)))


class NetworkProgram:
    """An EvoStick network: 24 inputs, 2 sigmoid outputs mapped to [-0.12, 0.12] m/s."""

    __slots__ = ('rows', 'biases')

    def __init__(self, network: NeuralNetwork) -> None:
        self.rows, self.biases = network.input_weights, network.biases

    def step(self, context: RobotContext, reading: RobotReading) -> Wheels:
        """Return the two outputs for this step's readings."""
        inputs = context.inputs
        ax, ay = inputs.attraction_x, inputs.attraction_y
        values = (*reading.proximity, *reading.light, *reading.ground,
                  squashed_count(inputs.neighbour_count),
                  *(positive_part(ax * c + ay * s) for c, s in _PROJECTIONS))
        left, right = (self._output(row, bias, values)
                       for row, bias in zip(self.rows, self.biases, strict=True))
        return left, right

    @staticmethod
    def _output(row: Sequence[float], bias: float, values: Sequence[float]) -> float:
        activation = bias
        for index in range(NUM_INPUTS):
            activation = activation + row[index] * values[index]
        output = 1.0 / (1.0 + exp(-activation))
        return 2.0 * MAX_WHEEL_SPEED_M_S * output - MAX_WHEEL_SPEED_M_S


def build_program(software: ControlSoftware) -> Program:
    """Return a fresh object graph of `software` for one robot."""
    if isinstance(software, BehaviourTree):
        return TreeProgram(software)
    if isinstance(software, StateMachine):
        return MachineProgram(software)
    return NetworkProgram(software)


class RobotController:
    """One robot: its senses, its control software's objects and its keyed dice."""

    __slots__ = ('senses', 'program', 'dice', 'profile')

    def __init__(self, software: ControlSoftware, seed: int, robot_id: int,
                 profile: ModuleProfile) -> None:
        self.senses, self.program = RobotSenses(robot_id), build_program(software)
        self.dice, self.profile = KeyedDice(seed, robot_id), profile

    def step(self, reading: RobotReading, step: int) -> tuple[float, float]:
        """Return this step's command as (linear m/s, angular rad/s), as `WheelCommand` does."""
        context = RobotContext(self.senses.process(reading), step, self.dice, self.profile)
        left, right = self.program.step(context, reading)
        return (left + right) / 2.0, (right - left) / AXLE_LENGTH_M


class ObjectSwarm:
    """A batch of episodes run robot by robot with `RobotController`s (a `Controller` lookalike).

    Args:
        software: B control software, one per episode, of any kinds.
        profile_name: the module profile.
        num_robots: N.
    """

    def __init__(self, software: Sequence[ControlSoftware], profile_name: str,
                 num_robots: int) -> None:
        self.software, self.num_robots = tuple(software), num_robots
        self.profile = profile_by_name(profile_name)
        self.robots: list[list[RobotController]] = []

    def reset(self, seeds: Sequence[int], robot_ids: ArrayLike | None = None) -> None:
        """Build every robot's objects afresh for new episodes (ids default to 0..N-1)."""
        ids = np.broadcast_to(np.arange(self.num_robots) if robot_ids is None else robot_ids,
                              (len(self.software), self.num_robots)).tolist()
        self.robots = [[RobotController(software, int(seed), ids[b][n], self.profile)
                        for n in range(self.num_robots)]
                       for b, (software, seed) in enumerate(zip(self.software, seeds,
                                                                strict=True))]

    def step_robots(self, readings: list[list[RobotReading]], step: int) -> WheelCommand:
        """Step every robot on its own readings ([episode][robot]); return the batch command."""
        linear, angular = [], []
        for robots, episode in zip(self.robots, readings, strict=True):
            commands = [robot.step(reading, step)
                        for robot, reading in zip(robots, episode, strict=True)]
            linear.append([command[0] for command in commands])
            angular.append([command[1] for command in commands])
        return WheelCommand(linear_m_s=np.array(linear), angular_rad_s=np.array(angular))

    def step(self, readings: SensorReadings, step: int) -> WheelCommand:
        """Split the batch readings robot by robot, then `step_robots`."""
        return self.step_robots(robot_readings(readings), step)
