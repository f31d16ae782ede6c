"""Designs a study's units several at once over one shared pool, and records each one done.

Each unit runs in a thread of its own: a race spends most of its time waiting for episodes,
and the races' episodes, batched together by the `SharedPool`, keep every worker busy. A unit
is resumable at any point (its run folder's journal answers every evaluation already made),
and it is recorded (`records`) only once its design and every assessment are done, so a
campaign stopped by its deadline, Ctrl-C or a kill loses only the batches in flight.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from statistics import median
import threading
import time

from maple_controller.software.automode_string import format_software
from maple_design.design.design_run import (
    DesignOutcome,
    DesignRun,
    post_evaluate,
    POST_EVALUATION_CANDIDATE,
    post_evaluation_tasks,
)
from maple_design.design.evaluation import EpisodeSetup, Evaluee, JournaledEvaluator
from maple_design.design.journal import Journal
from maple_design.design.run_folder import (
    CONFIG_FILE,
    create_run_folder,
    read_run_config,
    RunConfig,
    RunFolderError,
)
from maple_design.episodes.shared_pool import PoolStoppedError, SharedPool
from maple_design.studies.plans import SIMULATION, StudyPlan
from maple_design.studies.records import Assessment, journal_digest, UnitRecord, write_record
from maple_design.studies.units import DesignUnit, PROFILE, unit_config, unit_folder, UnitKey

LATEST_START_S = 60.0
"""No unit starts within this many seconds of the deadline (it could only be cut off)."""
WAKE_S = 0.5
"""How often the campaign's thread wakes while units run (to take Ctrl-C at once)."""
JOURNAL = 'journal.sqlite'

OutputWriter = Callable[[Path, RunConfig, DesignOutcome, list[float]], None]
"""Writes a finished design's outputs into its run folder (the race command's own)."""
Announce = Callable[[str], None]


class UnitError(ValueError):
    """A unit that cannot be designed (a bad journal or run folder, ...); names the unit."""


@dataclass(frozen=True)
class UnitContext:
    """What every unit of a campaign shares.

    Attributes:
        plan: a plan of the campaign's scale (its settings write the missions).
        work: the work folder (run folders, missions).
        pool: the shared pool.
        lookahead: episodes a race step is topped up to.
        write_outputs: writes a design's race log, best and post-evaluation.
        commit: the sources' commit, for the records.
        machine: the machine, for the records.
    """

    plan: StudyPlan
    work: Path
    pool: SharedPool
    lookahead: int
    write_outputs: OutputWriter
    commit: str
    machine: str


def _run_folder(context: UnitContext, unit: DesignUnit, config: RunConfig) -> Path:
    """Return the unit's run folder: created, or resumed if it holds this very run."""
    folder = unit_folder(context.work, unit.key)
    if not (folder / CONFIG_FILE).is_file():
        return create_run_folder(folder, config)
    if read_run_config(folder) != config:
        raise RunFolderError(f'{folder / CONFIG_FILE} is another run than unit {unit.key.name} '
                             'of this study; move the folder away or choose another --work')
    return folder


def _assess(context: UnitContext, unit: DesignUnit, folder: Path, environment: str,
            software: str) -> tuple[Journal, list[float]]:
    """Play the best on the unit's fresh seeds in `environment`; return its journal and scores."""
    config = unit_config(context.plan, context.work, unit, environment)
    (folder / environment).mkdir(exist_ok=True)
    journal = Journal(folder / environment / JOURNAL, config.identity())
    setup = EpisodeSetup(config.mission, PROFILE, context.pool.batch_size)
    evaluator = JournaledEvaluator(journal, setup, context.pool)
    evaluee = Evaluee(POST_EVALUATION_CANDIDATE, 0, software)
    return journal, evaluator.scores([evaluee], post_evaluation_tasks(config.post_eval))[
        0].tolist()


def design_unit(context: UnitContext, unit: DesignUnit) -> UnitRecord:
    """Design `unit` (or finish it from its journal), assess its best; return its record.

    Raises:
        PoolStoppedError: if the pool stops first (the journals keep what was done).
    """
    started, cpu_started = time.monotonic(), time.thread_time()
    context.pool.take_cpu_s()  # what an earlier unit of this thread left, if any
    config = unit_config(context.plan, context.work, unit, SIMULATION)
    folder = _run_folder(context, unit, config)
    journals = {SIMULATION: Journal(folder / JOURNAL, config.identity())}
    try:
        run = DesignRun(config, journals[SIMULATION], context.pool, context.pool.batch_size,
                        lambda count, status: None, context.lookahead)
        outcome = run.run()
        scores = {SIMULATION: post_evaluate(run, outcome.best, config.post_eval)}
        best = format_software(outcome.best)
        for environment in unit.assessment:
            if environment != SIMULATION:
                journals[environment], scores[environment] = _assess(
                    context, unit, folder, environment, best)
        context.write_outputs(folder, config, outcome, scores[SIMULATION])
        digest, rows = journal_digest(journals)
    finally:
        for journal in journals.values():
            journal.close()
    training = outcome.training_score
    seeds = {env: tuple(task.seed for task in post_evaluation_tasks(len(values)))
             for env, values in scores.items()}
    return UnitRecord(
        unit.key, unit.iterations, config.identity(), context.commit, best, outcome.used,
        training if training == training else None,
        {env: Assessment(seeds[env], tuple(values)) for env, values in scores.items()},
        digest, rows, time.monotonic() - started,
        time.thread_time() - cpu_started + context.pool.take_cpu_s(),
        context.machine)


@dataclass(frozen=True)
class Limits:
    """When a campaign stops starting units: a monotonic deadline, and a count of units."""

    deadline: float | None = None
    units: int | None = None


@dataclass
class _Running:
    """The state the campaign's unit threads share with it."""

    lock: threading.Lock = field(default_factory=threading.Lock)
    finished: list[UnitRecord] = field(default_factory=list)
    cut_off: list[UnitKey] = field(default_factory=list)
    failures: list[tuple[DesignUnit, BaseException]] = field(default_factory=list)
    changed: threading.Event = field(default_factory=threading.Event)


class Campaign:
    """Runs units `at_once` at a time over the context's pool, recording each one done."""

    def __init__(self, context: UnitContext, records: Path, at_once: int,
                 announce: Announce) -> None:
        self.context, self.records, self.at_once = context, records, at_once
        self.announce = announce
        self.cut_off: list[UnitKey] = []

    def run(self, units: Sequence[DesignUnit], limits: Limits) -> list[UnitRecord]:
        """Design `units` in order within `limits`; return the records written.

        Raises:
            UnitError: naming the first unit that failed (the others are stopped).
            KeyboardInterrupt: after stopping every unit (their journals keep their work).
        """
        pending = list(units if limits.units is None else units[:limits.units])
        state, threads = _Running(), []
        timer = self._deadline_timer(limits.deadline)
        try:
            while pending or any(thread.is_alive() for thread in threads):
                threads = [thread for thread in threads if thread.is_alive()]
                while pending and len(threads) < self.at_once and self._may_start(
                        limits.deadline, state):
                    threads.append(self._start(pending.pop(0), state, len(units)))
                if not self._may_start(limits.deadline, state):
                    pending.clear()
                state.changed.wait(WAKE_S)
                state.changed.clear()
        except KeyboardInterrupt:
            self.context.pool.stop()
            for thread in threads:
                thread.join()
            raise
        finally:
            if timer is not None:
                timer.cancel()
            self.cut_off = list(state.cut_off)
        if state.failures:
            unit, error = state.failures[0]
            if isinstance(error, ValueError):  # the user's inputs: journal, run folder, ...
                raise UnitError(f'unit {unit.key.name}: {error}') from error
            error.add_note(f'while designing unit {unit.key.name}')
            raise error
        return state.finished

    def _may_start(self, deadline: float | None, state: _Running) -> bool:
        if state.failures:
            return False
        return deadline is None or time.monotonic() < deadline - LATEST_START_S

    def _deadline_timer(self, deadline: float | None) -> threading.Timer | None:
        """Stop the pool at the deadline: running units are cut off there."""
        if deadline is None:
            return None
        timer = threading.Timer(max(0.0, deadline - time.monotonic()), self._at_deadline)
        timer.daemon = True
        timer.start()
        return timer

    def _at_deadline(self) -> None:
        self.announce('time is up: stopping the units still running (their journals resume '
                      'them)')
        self.context.pool.stop()

    def _start(self, unit: DesignUnit, state: _Running, count: int) -> threading.Thread:
        thread = threading.Thread(target=self._design, args=(unit, state, count),
                                  name=unit.key.name, daemon=True)
        self.announce(f'start {unit.key.name}')
        thread.start()
        return thread

    def _design(self, unit: DesignUnit, state: _Running, count: int) -> None:
        """A unit's thread: design it and write its record, or note why not."""
        try:
            with self.context.pool.client():
                record = design_unit(self.context, unit)
            write_record(self.records, record)
        except PoolStoppedError:
            with state.lock:
                state.cut_off.append(unit.key)
            self.announce(f'cut off {unit.key.name} (its journal resumes it)')
        except Exception as error:  # noqa: BLE001 - reported by the campaign, named
            with state.lock:
                state.failures.append((unit, error))
            self.context.pool.stop()
        else:
            with state.lock:
                state.finished.append(record)
                done = len(state.finished)
            medians = ', '.join(f'{env} median {median(a.scores):.4g}'
                                for env, a in record.assessment.items() if a.scores)
            self.announce(f'recorded {unit.key.name} ({done} of {count} this session): '
                          f'{medians}; {record.wall_s:.0f} s')
        finally:
            state.changed.set()

