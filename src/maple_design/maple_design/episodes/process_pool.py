"""Spreads episodes over processes in batches, with results keyed by episode.

Neither the number of processes nor the batch size can change a result: every episode is
independent of its batch.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
import multiprocessing
import os
from pathlib import Path
import threading
import time

from maple_controller.allocator import keep_freed_memory
from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.spec import EpisodeResult, EpisodeSpec
from maple_design.recording.episode_recording import BatchRecorder
from maple_sim.physics.chipmunk import ChipmunkSettings

DEFAULT_BATCH_SIZE = 64
"""Episodes a worker steps together at most. A batch's step has a fixed cost (a few hundred numpy
calls) beside each episode's own, so larger batches are cheaper per episode; beyond this limit
they gain little and make a race's small steps, which cannot fill them, no cheaper
(`bench/bench_batch_limit.py`, docs/benchmarks.md)."""
ProgressCallback = Callable[[int], None]
"""Called with the number of episodes just finished."""
PARENT_CHECK_S = 0.2
"""How often a worker checks that the process that started it is still there."""


def _exit_with_parent(parent_pid: int) -> None:
    """End this process as soon as `parent_pid` is no longer its parent (it died)."""
    while os.getppid() == parent_pid:
        time.sleep(PARENT_CHECK_S)
    os._exit(1)


def start_worker(parent_pid: int) -> None:
    """Set up a worker process: it ends when its parent dies, and keeps freed memory.

    A parent killed with SIGKILL or SIGTERM runs no clean-up, and a worker waiting for work
    would otherwise wait forever (it holds its own queue's pipe open); a watching thread ends
    it instead, whatever its main thread is doing.
    """
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), name='parent-watch',
                     daemon=True).start()
    keep_freed_memory()  # batches step faster in the workers


def worker_pool(jobs: int) -> ProcessPoolExecutor:
    """Return a pool of `jobs` spawned worker processes set up by `start_worker`."""
    return ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context('spawn'),
                               initializer=start_worker, initargs=(os.getpid(),))


def stop_now(executor: ProcessPoolExecutor) -> None:
    """Stop `executor`'s workers at once, batches in flight included (on an interrupt)."""
    processes = list((executor._processes or {}).values())  # noqa: SLF001 - no public way
    executor.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()


def batches(specs: Sequence[EpisodeSpec], batch_size: int) -> Iterator[list[int]]:
    """Yield lists of spec indices sharing mission, profile and physics, `batch_size` at most.

    Physics is the sub-steps and the Chipmunk settings.
    """
    if batch_size < 1:
        raise ValueError(f'batch size must be at least 1, got {batch_size}')
    groups: dict[tuple[str, str, int, ChipmunkSettings], list[int]] = {}
    for index, spec in enumerate(specs):
        key = (spec.mission, spec.profile, spec.substeps, spec.chipmunk)
        groups.setdefault(key, []).append(index)
    for indices in groups.values():
        for start in range(0, len(indices), batch_size):
            yield indices[start:start + batch_size]


def _run_indexed(specs: list[EpisodeSpec], indices: list[int],
                 record_dir: Path | None) -> list[tuple[int, EpisodeResult]]:
    observer = None
    if record_dir is not None:
        observer = BatchRecorder(record_dir, specs)
    return list(zip(indices, run_batch(specs, observer), strict=True))


def balanced_batch_size(count: int, jobs: int, batch_size: int) -> int:
    """Return the size that cuts `count` episodes into equal batches for `jobs` workers.

    Each worker gets as few batches as batches of at most `batch_size` allow, and the batches
    are as large as that number lets them be, so no worker waits for another's short last
    batch, and none steps a batch much smaller than the rest (a small batch costs nearly as
    much per step as a large one). The results do not depend on it: episodes are independent
    of their batch.
    """
    rounds = max(1, -(-count // (jobs * batch_size)))  # batches per worker
    return max(1, -(-count // (jobs * rounds)))


class EpisodePool:
    """Worker processes kept for many calls (a design run evaluates thousands of small sets).

    Use as a context manager; with jobs = 1 everything runs in this process.
    """

    def __init__(self, jobs: int = 1) -> None:
        """Start `jobs` worker processes (none for 1)."""
        if jobs < 1:
            raise ValueError(f'jobs must be at least 1, got {jobs}')
        self.jobs = jobs
        self._executor = None
        if jobs > 1:
            self._executor = worker_pool(jobs)

    def run(self, specs: Sequence[EpisodeSpec], batch_size: int = DEFAULT_BATCH_SIZE,
            progress: ProgressCallback | None = None,
            record_dir: Path | None = None) -> list[EpisodeResult]:
        """Run every episode in batches spread over the processes (see `Backend.run`)."""
        size = balanced_batch_size(len(specs), self.jobs, batch_size)
        work = [([specs[i] for i in indices], indices) for indices in batches(specs, size)]
        results: dict[int, EpisodeResult] = {}
        for finished in self._finished(work, record_dir):
            results.update(finished)
            if progress is not None:
                progress(len(finished))
        return [results[i] for i in range(len(specs))]

    def _finished(self, work: list[tuple[list[EpisodeSpec], list[int]]],
                  record_dir: Path | None) -> Iterator[list[tuple[int, EpisodeResult]]]:
        if self._executor is None:
            for batch, indices in work:
                yield _run_indexed(batch, indices, record_dir)
            return
        pending: set[Future] = {self._executor.submit(_run_indexed, batch, indices, record_dir)
                                for batch, indices in work}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield future.result()
        except BaseException:
            for future in pending:
                future.cancel()
            raise

    def close(self, now: bool = False) -> None:
        """Stop the workers: after their batches, or `now` (batches in flight are lost)."""
        if self._executor is not None:
            if now:
                stop_now(self._executor)
            else:
                self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None

    def __enter__(self) -> EpisodePool:
        return self

    def __exit__(self, exc_type: type | None, *exc_info: object) -> None:
        self.close(now=exc_type is not None)


def run_episodes(specs: Sequence[EpisodeSpec], jobs: int = 1,
                 batch_size: int = DEFAULT_BATCH_SIZE,
                 progress: ProgressCallback | None = None,
                 record_dir: Path | None = None) -> list[EpisodeResult]:
    """Run every episode on `jobs` fresh worker processes; see `EpisodePool.run`."""
    with EpisodePool(jobs) as pool:
        return pool.run(specs, batch_size, progress, record_dir)
