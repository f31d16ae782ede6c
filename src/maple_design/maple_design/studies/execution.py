"""Runs a study plan into its folder, resumably: each design is a race run folder.

<study>/study.json            what was asked (study, scale, missions): the resume point
<study>/missions/             the mission files the designs and assessments play
<study>/designs/<run>/        one race run folder per design and per dummy (journaled)
<study>/designs/<run>/pseudo-reality/journal.sqlite   Study 1: the best assessed in
                              pseudo-reality, on the same fresh seeds as in simulation

A design whose post-evaluation is written is complete and only read; one with a run folder
but no post-evaluation is resumed (its journal answers every evaluation it holds); a missing
one is started. Running the plan again therefore finishes exactly what an uninterrupted run
would have produced.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
import importlib.resources
import json
from pathlib import Path

from maple_controller.software.automode_string import format_software, parse_software
from maple_controller.user_input import excerpt, InputError, load_json, read_text_file
from maple_design.design.design_run import POST_EVALUATION_CANDIDATE, post_evaluation_tasks
from maple_design.design.evaluation import EpisodeSetup, Evaluee, JournaledEvaluator
from maple_design.design.journal import Journal
from maple_design.design.run_folder import create_run_folder, RunConfig, RunFolderError
from maple_design.episodes.process_pool import DEFAULT_BATCH_SIZE, EpisodePool
from maple_design.studies.plans import (
    DesignPlan,
    PlanError,
    PSEUDO_REALITY,
    PSEUDO_REALITY_MODEL,
    Scale,
    SIMULATION,
    study_plan,
    StudyPlan,
)

STUDY_FILE = 'study.json'
DESIGNS_FOLDER = 'designs'
MISSIONS_FOLDER = 'missions'
PROFILE = 'automode'
"""Both Maple and Chocolate use the same module profile in a comparison (SPEC section 3)."""

DesignRunner = Callable[[RunConfig, Path], None]
"""Runs, or finishes, the design of a config in its (existing) run folder."""
Announce = Callable[[int, int, str], None]
"""Told (index, count, what) before each design or assessment."""


@dataclass(frozen=True)
class StudyRequest:
    """What a study folder was asked to run (its study.json).

    Attributes:
        study: 1, 2 or 3.
        scale: the scale's name.
        missions: the missions.
    """

    study: int
    scale: str
    missions: tuple[str, ...]

    def plan(self) -> StudyPlan:
        """Return the plan this request stands for."""
        return study_plan(self.study, Scale(self.scale), self.missions)


def create_study_folder(path: Path, request: StudyRequest) -> Path:
    """Create `path` for a new study and write its request.

    Raises:
        RunFolderError: if `path` exists and is not empty.
    """
    if path.exists() and any(path.iterdir()):
        hint = ' (resume it with --resume)' if (path / STUDY_FILE).is_file() else ''
        raise RunFolderError(f'{path} already exists and is not empty{hint}; choose another '
                             '--out')
    path.mkdir(parents=True, exist_ok=True)
    data = asdict(request) | {'missions': list(request.missions)}
    (path / STUDY_FILE).write_text(json.dumps(data, indent=2) + '\n')
    return path


def read_study_request(path: Path) -> StudyRequest:
    """Return the request of the study folder `path`.

    Raises:
        RunFolderError: if `path` holds no readable study request.
    """
    file = path / STUDY_FILE
    if not file.exists():
        raise RunFolderError(f'{path} is not a study folder (no {STUDY_FILE})')
    try:
        data = load_json(read_text_file(file), str(file))
        if not isinstance(data, dict) or set(data) != {'study', 'scale', 'missions'}:
            raise ValueError('expected an object of study, scale and missions')
        if not isinstance(data['missions'], list) or not all(
                isinstance(mission, str) for mission in data['missions']):
            raise ValueError('missions must be a list of mission names')
        if isinstance(data['study'], bool) or not isinstance(data['study'], int):
            raise ValueError('study must be 1, 2 or 3')
        request = StudyRequest(data['study'], str(data['scale']), tuple(data['missions']))
        request.plan()
        return request
    except InputError as error:
        raise RunFolderError(str(error)) from None
    except (ValueError, TypeError, PlanError) as error:
        raise RunFolderError(f'{file}: not a study request ({excerpt(str(error), 120)})') \
            from None


def mission_text(plan: StudyPlan, mission: str, environment: str) -> str:
    """Return the mission file a design plays: shipped, scaled down, maybe pseudo-reality."""
    text = (importlib.resources.files('maple_sim') / 'missions' / f'{mission}.yaml').read_text()
    settings = plan.settings
    if settings.mission_duration_s is not None:
        duration = settings.mission_duration_s
        text = text.replace('\nduration_s: 120\n', f'\nduration_s: {duration:g}\n')
    if settings.mission_robots is not None:
        text = text.replace('\n  count: 20\n', f'\n  count: {settings.mission_robots}\n')
    if environment == PSEUDO_REALITY:
        text += f'robot_model: {PSEUDO_REALITY_MODEL}\n'
    return text


def mission_file(plan: StudyPlan, folder: Path, mission: str, environment: str) -> str:
    """Return the mission to give a run: the shipped name, or a file written in `folder`."""
    if environment == SIMULATION and plan.settings.mission_duration_s is None and \
            plan.settings.mission_robots is None:
        return mission
    suffix = '' if environment == SIMULATION else f'-{environment}'
    path = folder / MISSIONS_FOLDER / f'{mission}{suffix}.yaml'
    text = mission_text(plan, mission, environment)
    if not path.is_file() or path.read_text() != text:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return str(path.resolve())


def design_config(plan: StudyPlan, folder: Path, design: DesignPlan) -> RunConfig:
    """Return the race configuration of one design of the plan."""
    samples = plan.dummy_samples() if design.method == 'dummy' else 1
    return RunConfig(design.method, mission_file(plan, folder, design.mission, SIMULATION),
                     design.budget, design.seed, PROFILE,
                     post_eval=plan.settings.assessment_runs * samples, record_count=0)


def design_folder(folder: Path, design: DesignPlan) -> Path:
    """Return the run folder of a design inside the study folder."""
    return folder / DESIGNS_FOLDER / design.folder_name


def is_complete(run: Path) -> bool:
    """Whether the run folder holds its post-evaluation (the race's last output)."""
    return (run / 'post-evaluation' / 'scores.json').is_file()


def runnable(plan: StudyPlan) -> list[DesignPlan]:
    """Return the designs to run, dummies first (they give every figure its line)."""
    return [d for d in (*plan.dummies, *plan.designs) if not d.skipped]


def run_designs(plan: StudyPlan, folder: Path, runner: DesignRunner, announce: Announce) -> None:
    """Run, finish or skip (if complete) every design of the plan, in plan order."""
    designs = runnable(plan)
    for index, design in enumerate(designs):
        run = design_folder(folder, design)
        config = design_config(plan, folder, design)
        if is_complete(run):
            continue
        announce(index + 1, len(designs), design.folder_name)
        if not (run / 'config.json').is_file():
            create_run_folder(run, config)
        runner(config, run)


def best_software(run: Path) -> str:
    """Return the best control software of a complete run folder, as its AutoMoDe string."""
    return format_software(parse_software((run / 'best' / 'software.txt').read_text().strip()))


def assess_in_pseudo_reality(plan: StudyPlan, folder: Path, pool: EpisodePool,
                             announce: Announce, batch_size: int = DEFAULT_BATCH_SIZE) -> None:
    """Score every design's best in pseudo-reality on its simulation assessment seeds."""
    if PSEUDO_REALITY not in plan.environments:
        return
    designs = [d for d in plan.designs if not d.skipped]
    for index, design in enumerate(designs):
        announce(index + 1, len(designs), f'{design.folder_name} in pseudo-reality')
        pseudo_reality_scores(plan, folder, design, pool, batch_size)


def pseudo_reality_config(plan: StudyPlan, folder: Path, design: DesignPlan) -> RunConfig:
    """Return the configuration whose identity the pseudo-reality journal carries."""
    simulated = design_config(plan, folder, design)
    return RunConfig(simulated.method, mission_file(plan, folder, design.mission, PSEUDO_REALITY),
                     simulated.budget, simulated.seed, PROFILE, simulated.post_eval, 0)


def pseudo_reality_scores(plan: StudyPlan, folder: Path, design: DesignPlan,
                          pool: EpisodePool, batch_size: int = DEFAULT_BATCH_SIZE) -> list[float]:
    """Return the best's pseudo-reality scores, running those not journaled yet."""
    run = design_folder(folder, design)
    config = pseudo_reality_config(plan, folder, design)
    (run / PSEUDO_REALITY).mkdir(exist_ok=True)
    journal = Journal(run / PSEUDO_REALITY / 'journal.sqlite', config.identity())
    try:
        evaluator = JournaledEvaluator(journal, EpisodeSetup(config.mission, PROFILE, batch_size),
                                       pool)
        evaluee = Evaluee(POST_EVALUATION_CANDIDATE, 0, best_software(run))
        return evaluator.scores([evaluee], post_evaluation_tasks(config.post_eval))[0].tolist()
    finally:
        journal.close()


def run_study(plan: StudyPlan, folder: Path, runner: DesignRunner, pool: EpisodePool,
              announce: Announce, batch_size: int = DEFAULT_BATCH_SIZE) -> None:
    """Run (or finish) every design of `plan` in `folder`, then the pseudo-reality assessment."""
    run_designs(plan, folder, runner, announce)
    assess_in_pseudo_reality(plan, folder, pool, announce, batch_size)


def journaled_scores(journal_path: Path, config: RunConfig, count: int) -> list[float]:
    """Return the first `count` post-evaluation scores journaled in `journal_path`.

    Raises:
        JournalError: if the journal is another run's.
        KeyError: if one of them is not journaled.
    """
    journal = Journal(journal_path, config.identity())
    try:
        entries = {e.task: e.score for e in journal.entries()
                   if e.candidate == POST_EVALUATION_CANDIDATE}
    finally:
        journal.close()
    return [entries[k] for k in range(count)]


def assessment_scores(plan: StudyPlan, folder: Path, design: DesignPlan, environment: str
                      ) -> list[float] | None:
    """Return a design's assessment scores in `environment`, or None if not complete."""
    run = design_folder(folder, design)
    if not is_complete(run):
        return None
    if environment == SIMULATION:
        config = design_config(plan, folder, design)
        return journaled_scores(run / 'journal.sqlite', config, config.post_eval)
    config = pseudo_reality_config(plan, folder, design)
    path = run / PSEUDO_REALITY / 'journal.sqlite'
    if not path.is_file():
        return None
    try:
        return journaled_scores(path, config, config.post_eval)
    except KeyError:
        return None
