"""The single source of truth for the twelve modules, their parameters and the module profiles.

Module codes and parameter names are AutoMoDe's (docs/reference-model.md, "Behaviours",
"Conditions"). Executors, formats and the design's parameter spaces all read them from here.
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
import math


class CatalogueError(ValueError):
    """An unknown module code or name, parameter name or profile name. Names the allowed ones."""


@enum.unique
class Behaviour(enum.IntEnum):
    """The six low-level behaviours, valued by their AutoMoDe code."""

    EXPLORATION = 0
    STOP = 1
    PHOTOTAXIS = 2
    ANTI_PHOTOTAXIS = 3
    ATTRACTION = 4
    REPULSION = 5


@enum.unique
class Condition(enum.IntEnum):
    """The six conditions, valued by their AutoMoDe code."""

    BLACK_FLOOR = 0
    GRAY_FLOOR = 1
    WHITE_FLOOR = 2
    NEIGHBOUR_COUNT = 3
    INVERTED_NEIGHBOUR_COUNT = 4
    FIXED_PROBABILITY = 5


@enum.unique
class ParameterType(enum.Enum):
    """How a module parameter is sampled and written."""

    INTEGER = 'integer'
    REAL = 'real'


@dataclass(frozen=True)
class Parameter:
    """One module parameter.

    Attributes:
        name: the name in the AutoMoDe string (`rwm`, `att`, `rep`, `p`, `w`).
        symbol: the paper's symbol (`tau`, `alpha`, `beta`, `xi`, `eta`).
        kind: integer or real.
        low: smallest allowed value (included).
        high: largest allowed value (included).
        truncated_to_integer: the reference stores the value as an unsigned integer, so a
            real value acts truncated toward zero (att 3.25 acts as 3).

    Raises:
        CatalogueError: if low > high, or an integer parameter has non-integral bounds.
    """

    name: str
    symbol: str
    kind: ParameterType
    low: float
    high: float
    truncated_to_integer: bool = False

    def __post_init__(self) -> None:
        """Check the domain."""
        if not self.low <= self.high:
            raise CatalogueError(f'parameter {self.name}: empty domain [{self.low}, {self.high}]')
        integral = all(float(bound).is_integer() for bound in (self.low, self.high))
        if self.kind is ParameterType.INTEGER and not integral:
            raise CatalogueError(f'parameter {self.name}: integer with non-integral bounds')

    def contains(self, value: float) -> bool:
        """Return True when `value` lies in the domain (and is integral for an integer)."""
        if not math.isfinite(value) or not self.low <= value <= self.high:
            return False
        return self.kind is ParameterType.REAL or float(value).is_integer()


@dataclass(frozen=True)
class ModuleSpec:
    """A module and its parameters, in the order the AutoMoDe string writes them.

    Attributes:
        module: the behaviour or condition.
        parameters: its parameters (possibly none).
    """

    module: Behaviour | Condition
    parameters: tuple[Parameter, ...]

    @property
    def name(self) -> str:
        """The module's snake_case name, e.g. `anti_phototaxis`."""
        return self.module.name.lower()

    @property
    def code(self) -> int:
        """The module's AutoMoDe code."""
        return int(self.module)

    def parameter(self, name: str) -> Parameter:
        """Return the parameter called `name`.

        Raises:
            CatalogueError: naming the module and its parameters if there is none such.
        """
        for parameter in self.parameters:
            if parameter.name == name:
                return parameter
        allowed = ', '.join(p.name for p in self.parameters) or 'none'
        raise CatalogueError(f'{self.name} has no parameter {name!r} (it has: {allowed})')


def _probability(name: str = 'p') -> Parameter:
    return Parameter(name, 'beta', ParameterType.REAL, 0.0, 1.0)


# The paper lets xi be 0; the reference's irace spaces use 1..10.
_XI = Parameter('p', 'xi', ParameterType.INTEGER, 0.0, 10.0, truncated_to_integer=True)
_ETA = Parameter('w', 'eta', ParameterType.REAL, 0.0, 20.0)
_ALPHA_LOW, _ALPHA_HIGH = 1.0, 5.0

BEHAVIOUR_ENTRIES: tuple[ModuleSpec, ...] = (
    ModuleSpec(Behaviour.EXPLORATION,
               (Parameter('rwm', 'tau', ParameterType.INTEGER, 1.0, 100.0),)),
    ModuleSpec(Behaviour.STOP, ()),
    ModuleSpec(Behaviour.PHOTOTAXIS, ()),
    ModuleSpec(Behaviour.ANTI_PHOTOTAXIS, ()),
    ModuleSpec(Behaviour.ATTRACTION, (Parameter(
        'att', 'alpha', ParameterType.REAL, _ALPHA_LOW, _ALPHA_HIGH, truncated_to_integer=True),)),
    ModuleSpec(Behaviour.REPULSION, (Parameter(
        'rep', 'alpha', ParameterType.REAL, _ALPHA_LOW, _ALPHA_HIGH, truncated_to_integer=True),)),
)
"""One entry per `Behaviour`, in code order."""

CONDITION_ENTRIES: tuple[ModuleSpec, ...] = (
    ModuleSpec(Condition.BLACK_FLOOR, (_probability(),)),
    ModuleSpec(Condition.GRAY_FLOOR, (_probability(),)),
    ModuleSpec(Condition.WHITE_FLOOR, (_probability(),)),
    ModuleSpec(Condition.NEIGHBOUR_COUNT, (_XI, _ETA)),
    ModuleSpec(Condition.INVERTED_NEIGHBOUR_COUNT, (_XI, _ETA)),
    ModuleSpec(Condition.FIXED_PROBABILITY, (_probability(),)),
)
"""One entry per `Condition`, in code order."""


def module_spec(module: Behaviour | Condition) -> ModuleSpec:
    """Return the specification of a behaviour or condition."""
    specs = BEHAVIOUR_ENTRIES if isinstance(module, Behaviour) else CONDITION_ENTRIES
    return specs[int(module)]


@dataclass(frozen=True)
class ModuleProfile:
    """The module details in which the reference's two branches differ.

    The table is in docs/reference-model.md, "Module profiles".

    Attributes:
        name: the profile's name, as chosen per run.
        obstacle_threshold: proximity value from which exploration sees an obstacle in front.
        cos_floor: lower bound of cos(theta) in the vector-to-wheels rule, or None.
        repulsion_scales_with_alpha: repulsion is -alpha * R - 5 P (True) or -R - 5 P (False).
        unsigned_neighbour_arithmetic: the neighbour-count conditions compute xi - n in
            unsigned 32-bit arithmetic, which wraps when n > xi (the 2018 bug).
        black_floor_threshold: black floor fires when the floor value is at most this (both
            values mean floor value 0, since it is one of 0, 0.5 and 1).
    """

    name: str
    obstacle_threshold: float
    cos_floor: float | None
    repulsion_scales_with_alpha: bool
    unsigned_neighbour_arithmetic: bool
    black_floor_threshold: float


AUTOMODE = ModuleProfile(
    name='automode', obstacle_threshold=0.1, cos_floor=None, repulsion_scales_with_alpha=True,
    unsigned_neighbour_arithmetic=False, black_floor_threshold=0.1)
"""The reference's master branch (with the neighbour-count fix); the default."""

AUTOMODE_BT_2018 = ModuleProfile(
    name='automode-bt-2018', obstacle_threshold=0.5, cos_floor=-0.5,
    repulsion_scales_with_alpha=False, unsigned_neighbour_arithmetic=True,
    black_floor_threshold=0.01)
"""The BehaviorTree branch the paper's Maple designs ran on."""

PROFILES: tuple[ModuleProfile, ...] = (AUTOMODE, AUTOMODE_BT_2018)
DEFAULT_PROFILE_NAME = AUTOMODE.name


def profile_by_name(name: str) -> ModuleProfile:
    """Return the module profile called `name`.

    Args:
        name: `automode` or `automode-bt-2018`.

    Returns:
        The profile.

    Raises:
        CatalogueError: naming the unknown profile and the known ones.
    """
    for profile in PROFILES:
        if profile.name == name:
            return profile
    known = ', '.join(profile.name for profile in PROFILES)
    raise CatalogueError(f'unknown module profile {name!r} (known: {known})')
