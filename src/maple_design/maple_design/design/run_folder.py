"""The folder of a design run: its configuration, journal, logs, best software and results.

<run>/config.json        what was asked (method, mission, budget, seed, profile, ...)
<run>/parameters.txt     the search space in irace's format (absent for evostick)
<run>/journal.sqlite     every evaluation (the resume point)
<run>/race.log           one line per iteration
<run>/progress.png       best so far against budget used
<run>/best/              the best control software: software.txt (AutoMoDe), .yaml, .dot,
and tree.xml (BehaviorTree.CPP v4) for trees
<run>/post-evaluation/   scores.json and MCAP recordings of the best on fresh seeds
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
import hashlib
import json
from pathlib import Path

from maple_controller.modules.catalogue import PROFILES
from maple_controller.randomness import check_seed, SeedError
from maple_controller.user_input import excerpt, InputError, load_json, read_text_file
from maple_design.episodes.missions import cached_mission
from maple_design.race.parameter_space import DEFAULT_DIGITS, MAX_DIGITS
from maple_sim.physics.space import DEFAULT_SUBSTEPS

CONFIG_FILE = 'config.json'
DESIGN_SUBSTEPS = 2
"""Physics sub-steps of a design's training episodes: the sub-step study
(`experiments/substep_study.py`, `experiments/results/substeps.md`) finds the dummies' score
distributions at 2 sub-steps indistinguishable from the reference's 10. The best's
post-evaluation, its recordings and study assessments play the reference's 10."""

MAX_BUDGET = 1_000_000
"""Most simulation runs a design may be given (the paper's largest budget is 200k)."""
MAX_POST_EVAL = 10_000
"""Most fresh seeds the best is assessed on (the paper uses 50 to 100)."""
MAX_RECORDED = 100
"""Most post-evaluation episodes recorded to MCAP (one file each)."""
MAX_SUBSTEPS = 100
"""Most physics sub-steps per control step (the reference is 10)."""
MAX_ITERATIONS = 1000
"""Most race iterations that may be asked for (irace's default is 2 + log2 d, about 6)."""


class RunFolderError(ValueError):
    """A run folder that cannot be used as asked (exists, or is not a run). Names it."""


class RunConfigError(ValueError):
    """A design run's setting of the wrong type or out of range; names the option or field."""


@dataclass(frozen=True)
class RunConfig:
    """What a design run was asked to do.

    Attributes:
        method: the design method ('maple', 'chocolate', 'evostick', ...).
        mission: a shipped mission name or a mission file.
        budget: simulation runs the design may use.
        seed: the run seed.
        profile: the module profile.
        post_eval: fresh seeds the best is assessed on at the end.
        record_count: how many of those post-evaluation episodes are recorded to MCAP.
        parameters: an irace parameter file replacing the method's search space, or None.
        substeps: physics sub-steps per control step of the training episodes.
        iterations: irace's nbIterations, a fixed number of race iterations, or None for
            floor(2 + log2 d), extended while budget lasts (irace's default).
        digits: decimal places of real parameters (irace's `digits`), unless the parameter
            file's `[global]` section sets them.
    """

    method: str
    mission: str
    budget: int
    seed: int
    profile: str = 'automode'
    post_eval: int = 50
    record_count: int = 3
    parameters: str | None = None
    substeps: int = DESIGN_SUBSTEPS
    iterations: int | None = None
    digits: int = DEFAULT_DIGITS

    def identity(self) -> dict[str, str]:
        """The settings a journal must share to be this run's (not parallelism or outputs).

        The sub-steps are named only when they are not the reference's 10, and the iterations
        and digits only when they are not the defaults, so that journals written before these
        options still match their runs.
        """
        mission = cached_mission(self.mission)
        digest = hashlib.sha256(Path(mission.source).read_bytes()).hexdigest() if Path(
            mission.source).is_file() else mission.source
        space = 'default' if self.parameters is None else hashlib.sha256(
            Path(self.parameters).read_bytes()).hexdigest()
        identity = {'method': self.method, 'mission': mission.name, 'mission_sha256': digest,
                    'budget': str(self.budget), 'seed': str(self.seed), 'profile': self.profile,
                    'parameters_sha256': space}
        if self.substeps != DEFAULT_SUBSTEPS:
            identity['substeps'] = str(self.substeps)
        if self.iterations is not None:
            identity['iterations'] = str(self.iterations)
        if self.digits != DEFAULT_DIGITS:
            identity['digits'] = str(self.digits)
        return identity


_COUNTS = (('budget', 1, MAX_BUDGET), ('post_eval', 0, MAX_POST_EVAL),
           ('record_count', 0, MAX_RECORDED), ('substeps', 1, MAX_SUBSTEPS),
           ('iterations', 1, MAX_ITERATIONS), ('digits', 0, MAX_DIGITS))


def check_run_config(config: RunConfig, label: Callable[[str], str]) -> RunConfig:
    """Return `config` if every setting has its type and lies within its bounds.

    The same check reads the command line and an edited `config.json`, so a run folder can
    hold nothing a command line could not ask for.

    Args:
        config: the settings.
        label: how to name a field in a message (`--budget`, or `run/config.json: budget`).

    Raises:
        RunConfigError: naming the first bad field, its type or its bounds.
    """
    for name in ('method', 'mission', 'profile'):
        if not isinstance(getattr(config, name), str) or not getattr(config, name):
            raise RunConfigError(f'{label(name)} must be a non-empty string')
    if config.profile not in {profile.name for profile in PROFILES}:
        raise RunConfigError(f'{label("profile")} must be one of '
                             f'{", ".join(p.name for p in PROFILES)}')
    if config.parameters is not None and not isinstance(config.parameters, str):
        raise RunConfigError(f'{label("parameters")} must be a file name or null')
    try:
        check_seed(config.seed, label('seed'))
    except SeedError as error:
        raise RunConfigError(str(error)) from None
    for name, low, high in _COUNTS:
        value = getattr(config, name)
        if name == 'iterations' and value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise RunConfigError(f'{label(name)} must be an integer in [{low}, {high}], got '
                                 f'{excerpt(value)}')
    return config


def default_run_folder(config: RunConfig) -> Path:
    """Return runs/<method>-<mission>-<budget>-seed<seed> under the current folder."""
    name = cached_mission(config.mission).name
    return Path('runs') / f'{config.method}-{name}-{config.budget}-seed{config.seed}'


def create_run_folder(path: Path, config: RunConfig) -> Path:
    """Create `path` for a new run and write its configuration.

    Raises:
        RunFolderError: if `path` exists and is not empty (nothing in it is touched).
    """
    if path.exists() and any(path.iterdir()):
        hint = ' (resume it with --resume)' if (path / CONFIG_FILE).is_file() else ''
        raise RunFolderError(f'{path} already exists and is not empty{hint}; choose another '
                             '--out')
    path.mkdir(parents=True, exist_ok=True)
    (path / CONFIG_FILE).write_text(json.dumps(asdict(config), indent=2) + '\n')
    return path


def read_run_config(path: Path) -> RunConfig:
    """Return the configuration of the run in `path`.

    Raises:
        RunFolderError: if `path` holds no readable run configuration.
    """
    file = path / CONFIG_FILE
    if not path.is_dir() or not file.exists():
        raise RunFolderError(f'{path} is not a design run folder (no {CONFIG_FILE})')
    try:
        data = load_json(read_text_file(file), str(file))
    except InputError as error:
        raise RunFolderError(str(error)) from None
    if not isinstance(data, dict):
        raise RunFolderError(f'{file}: not a run configuration (expected a JSON object)')
    known = [field.name for field in fields(RunConfig)]
    unknown = sorted(str(key) for key in set(data) - set(known))
    if unknown:
        raise RunFolderError(f'{file}: unknown field {unknown[0][:40]!r} (known: '
                             f'{", ".join(known)})')
    missing = [name for name in ('method', 'mission', 'budget', 'seed') if name not in data]
    if missing:
        raise RunFolderError(f'{file}: field {missing[0]!r} is missing')
    data.setdefault('substeps', DEFAULT_SUBSTEPS)  # folders written before the options
    data.setdefault('iterations', None)
    data.setdefault('digits', DEFAULT_DIGITS)
    try:
        return check_run_config(RunConfig(**data), lambda name: f'{file}: {name}')
    except RunConfigError as error:
        raise RunFolderError(str(error)) from None
