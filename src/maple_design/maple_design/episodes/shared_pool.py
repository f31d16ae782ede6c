"""One process pool shared by several design runs at once, their episodes batched together.

A lone race leaves workers idle: between two of its calls the pool waits for the race, and
its late iterations ask for a handful of episodes. Several races (each in its own thread)
calling one `SharedPool` keep the workers busy: every call's episodes join one queue, and a
free worker takes a batch from it as soon as it holds a full batch, or as soon as every
race is waiting (nothing more can come). Episodes are independent of their batch, so each
race gets exactly the results it would get alone.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator, Sequence
from concurrent.futures import Future
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
import threading
import time

from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.process_pool import (
    balanced_batch_size,
    DEFAULT_BATCH_SIZE,
    ProgressCallback,
    stop_now,
    worker_pool,
)
from maple_design.episodes.spec import EpisodeResult, EpisodeSpec

PARTIAL_BATCH_WAIT_S = 0.05
"""How long a free worker waits for a partial batch to fill while some race is still busy."""


class PoolStoppedError(RuntimeError):
    """The shared pool was stopped: the call's episodes were not all run."""


def run_timed_batch(specs: list[EpisodeSpec]) -> tuple[list[EpisodeResult], float]:
    """Run one batch in a worker; return its results and the CPU seconds it took there."""
    started = time.process_time()
    results = run_batch(specs)
    return results, time.process_time() - started


@dataclass
class _Call:
    """One `run` call waiting for its episodes."""

    specs: Sequence[EpisodeSpec]
    results: list[EpisodeResult | None]
    remaining: int
    done: threading.Event = field(default_factory=threading.Event)
    error: BaseException | None = None
    owner: int = field(default_factory=threading.get_ident)


def _group(spec: EpisodeSpec) -> tuple[object, ...]:
    """What episodes must share to be stepped in one batch."""
    return spec.mission, spec.profile, spec.substeps, spec.chipmunk


class SharedPool:
    """A `Backend` that many threads call at once (see the module docstring).

    Every thread that calls `run` must be registered (`client`) so that the pool knows when
    all of them are waiting. `take_cpu_s` tells a thread the CPU its episodes took.
    """

    def __init__(self, jobs: int, batch_size: int = DEFAULT_BATCH_SIZE) -> None:
        """Start `jobs` worker processes and the thread that hands them batches."""
        if jobs < 1:
            raise ValueError(f'jobs must be at least 1, got {jobs}')
        self.jobs, self.batch_size = jobs, batch_size
        self._executor = worker_pool(jobs)
        self._lock = threading.Condition()
        self._queue: deque[tuple[_Call, int]] = deque()
        self._clients = self._waiting = self._busy = 0
        self._stopped = False
        self._oldest = 0.0
        self.simulated = 0
        self._cpu_s: dict[int, float] = {}
        self._dispatcher = threading.Thread(target=self._dispatch, name='shared-pool',
                                            daemon=True)
        self._dispatcher.start()

    @contextmanager
    def client(self) -> Iterator[SharedPool]:
        """Register the calling thread as one of the pool's users while the context lasts."""
        with self._lock:
            self._clients += 1
        try:
            yield self
        finally:
            with self._lock:
                self._clients -= 1
                self._lock.notify_all()

    def run(self, specs: Sequence[EpisodeSpec], batch_size: int = DEFAULT_BATCH_SIZE,
            progress: ProgressCallback | None = None,
            record_dir: Path | None = None) -> list[EpisodeResult]:
        """Run every episode with the other threads' and return the results in spec order.

        `batch_size` is the pool's own (episodes of several calls share a batch).

        Raises:
            PoolStoppedError: if the pool is stopped before every episode ran.
            ValueError: for `record_dir` (a shared pool does not record).
        """
        if record_dir is not None:
            raise ValueError('a shared pool runs no recorded episodes')
        if not specs:
            return []
        call = _Call(specs, [None] * len(specs), len(specs))
        with self._lock:
            if self._stopped:
                raise PoolStoppedError('the shared pool was stopped')
            if not self._queue:
                self._oldest = time.monotonic()
            self._queue.extend((call, index) for index in range(len(specs)))
            self._waiting += 1
            self._lock.notify_all()
        try:
            call.done.wait()
        finally:
            with self._lock:
                self._waiting -= 1
        if call.error is not None:
            raise call.error
        if progress is not None:
            progress(len(specs))
        return list(call.results)

    def _ready(self) -> int:
        """Return how many queued episodes to hand out now (0: wait); lock held."""
        if self._busy >= self.jobs or not self._queue:
            return 0
        if len(self._queue) >= self.batch_size:
            return self.batch_size
        idle = self.jobs - self._busy
        everyone_waits = self._waiting >= self._clients
        if everyone_waits or time.monotonic() - self._oldest >= PARTIAL_BATCH_WAIT_S:
            return balanced_batch_size(len(self._queue), idle, self.batch_size)
        return 0

    def _take(self, count: int) -> list[tuple[_Call, int]]:
        """Take up to `count` queued episodes of the first one's group; lock held."""
        group = _group(self._queue[0][0].specs[self._queue[0][1]])
        taken, kept = [], deque()
        while self._queue and len(taken) < count:
            item = self._queue.popleft()
            (taken if _group(item[0].specs[item[1]]) == group else kept).append(item)
        self._queue.extendleft(reversed(kept))
        self._oldest = time.monotonic()
        return taken

    def _dispatch(self) -> None:
        with self._lock:
            while not self._stopped:
                count = self._ready()
                if count == 0:
                    self._lock.wait(PARTIAL_BATCH_WAIT_S)
                    continue
                batch = self._take(count)
                self._busy += 1
                specs = [call.specs[index] for call, index in batch]
                future = self._executor.submit(run_timed_batch, specs)
                future.add_done_callback(lambda done, batch=batch: self._finished(batch, done))

    def _finished(self, batch: list[tuple[_Call, int]], future: Future) -> None:
        error = None if future.cancelled() else future.exception()
        with self._lock:
            self._busy -= 1
            if future.cancelled() or error is not None:
                failure = error or PoolStoppedError('the shared pool was stopped')
                for call, _ in batch:
                    self._fail(call, failure)
            else:
                results, cpu_s = future.result()
                self.simulated += len(results)
                for (call, index), result in zip(batch, results, strict=True):
                    call.results[index] = result
                    call.remaining -= 1
                    if call.remaining == 0:
                        call.done.set()
                self._charge(batch, cpu_s)
            self._lock.notify_all()

    def _charge(self, batch: list[tuple[_Call, int]], cpu_s: float) -> None:
        """Share a batch's CPU time among the threads whose calls it ran; lock held."""
        for call, _ in batch:
            self._cpu_s[call.owner] = self._cpu_s.get(call.owner, 0.0) + cpu_s / len(batch)

    def take_cpu_s(self) -> float:
        """Return the workers' CPU seconds on the calling thread's episodes since last asked."""
        with self._lock:
            return self._cpu_s.pop(threading.get_ident(), 0.0)

    def _fail(self, call: _Call, error: BaseException) -> None:
        if call.error is None:
            call.error = error
            self._queue = deque(item for item in self._queue if item[0] is not call)
        call.done.set()

    def stop(self) -> None:
        """Fail every waiting call with `PoolStoppedError` and refuse new ones (workers stay)."""
        with self._lock:
            self._stopped = True
            for call, _ in list(self._queue):
                self._fail(call, PoolStoppedError('the shared pool was stopped'))
            self._lock.notify_all()

    def close(self, now: bool = False) -> None:
        """Stop dispatching and the workers: after their batches, or `now` (batches lost)."""
        self.stop()
        self._dispatcher.join()
        if now:
            stop_now(self._executor)
        else:
            self._executor.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> SharedPool:
        return self

    def __exit__(self, exc_type: type | None, *exc_info: object) -> None:
        self.close(now=exc_type is not None)

