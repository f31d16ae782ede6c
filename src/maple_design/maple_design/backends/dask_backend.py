"""The `dask` backend: batches of episode specs run by the workers of a Dask cluster.

Only `EpisodeSpec` values are shipped (mission name or path, seed, software string, profile)
and only (spec index, score) pairs come back; workers build their simulations themselves. A
worker that dies mid-batch is Dask's to handle: the scheduler hands its batches to another
worker (up to `distributed.scheduler.allowed-failures` times), and since an episode depends
only on its spec, the re-run gives the same scores.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from concurrent.futures import CancelledError
import contextlib
import logging
from pathlib import Path

from distributed import as_completed, Client, Future, KilledWorker, Security
from distributed.deploy.cluster import Cluster

from maple_controller.allocator import keep_freed_memory
from maple_design.backends.backend import BackendError, SchedulerLostError
from maple_design.backends.cluster_config import TlsFiles
from maple_design.backends.local import LocalBackend
from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.process_pool import (
    balanced_batch_size,
    batches,
    DEFAULT_BATCH_SIZE,
    ProgressCallback,
)
from maple_design.episodes.spec import EpisodeResult, EpisodeSpec

CONNECT_TIMEOUT_S = 10
"""How long to wait for a scheduler, at first and when the connection drops."""
CLIENT_LOGGERS = ('distributed.client', 'distributed.utils')
"""The loggers of a Dask client's reconnection attempts."""


@contextlib.contextmanager
def _quiet(names: Sequence[str]) -> Iterator[None]:
    loggers = [logging.getLogger(name) for name in names]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)


def run_indexed_batch(specs: list[EpisodeSpec], indices: list[int]) -> list[tuple[int, float]]:
    """Run one batch on a worker; return (spec index, score) pairs, in the batch's order."""
    keep_freed_memory()  # the worker's own process: batches step faster (idempotent)
    return [(index, result.score)
            for index, result in zip(indices, run_batch(specs), strict=True)]


def security_of(tls: TlsFiles | None) -> Security | None:
    """Return Dask's TLS security for these certificates (every role), or None for none."""
    if tls is None:
        return None
    return Security(tls_ca_file=tls.ca_file, tls_client_cert=tls.cert, tls_client_key=tls.key,
                    tls_scheduler_cert=tls.cert, tls_scheduler_key=tls.key,
                    tls_worker_cert=tls.cert, tls_worker_key=tls.key, require_encryption=True)


def connect(address: str | Cluster, tls: TlsFiles | None = None) -> Client:
    """Return a client of the scheduler at `address` (or of a cluster object).

    Raises:
        SchedulerLostError: when the scheduler cannot be reached in `CONNECT_TIMEOUT_S`.
    """
    try:
        return Client(address, security=security_of(tls), timeout=CONNECT_TIMEOUT_S,
                      set_as_default=False)
    except (OSError, TimeoutError) as error:
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise SchedulerLostError(f'cannot reach the Dask scheduler at {address}: '
                                 f'{reason}') from None


class DaskBackend:
    """Runs episodes on the workers of a Dask cluster; see the module docstring.

    Recordings (`record_dir`) are made on this machine, where the run folder is.
    """

    def __init__(self, client: Client, cluster: Cluster | None = None) -> None:
        """Use `client`; `close` also closes `cluster`, the cluster this backend started."""
        self._client, self._cluster = client, cluster
        self.address = client.scheduler.address
        self._recorder = LocalBackend(1)

    def run(self, specs: Sequence[EpisodeSpec], batch_size: int = DEFAULT_BATCH_SIZE,
            progress: ProgressCallback | None = None,
            record_dir: Path | None = None) -> list[EpisodeResult]:
        """Run every episode on the cluster; see `Backend.run`.

        Raises:
            SchedulerLostError: when the scheduler goes away (nothing is retried here).
            BackendError: when a batch killed worker after worker.
        """
        if record_dir is not None:
            return self._recorder.run(specs, batch_size, progress, record_dir)
        futures = self._submit(specs, batch_size)
        scores = self._gather(futures, progress)
        return [EpisodeResult(spec, scores[index]) for index, spec in enumerate(specs)]

    def worker_threads(self) -> int:
        """Return the worker threads the scheduler knows now (at least 1, for batch sizes).

        Raises:
            SchedulerLostError: when the scheduler is gone.
        """
        try:
            return max(1, sum(self._client.nthreads().values()))
        except (OSError, TimeoutError, CancelledError) as error:
            raise self._lost(error) from None

    def _submit(self, specs: Sequence[EpisodeSpec], batch_size: int) -> list[Future]:
        if self._client.status != 'running':
            raise self._lost(None)
        size = balanced_batch_size(len(specs), self.worker_threads(), batch_size)
        return [self._client.submit(run_indexed_batch, [specs[i] for i in indices], indices,
                                    pure=False)
                for indices in batches(specs, size)]

    def _gather(self, futures: list[Future],
                progress: ProgressCallback | None) -> dict[int, float]:
        scores: dict[int, float] = {}
        try:
            for future in as_completed(futures, loop=self._client.loop):
                finished = future.result()
                scores.update(finished)
                if progress is not None:
                    progress(len(finished))
        except CancelledError as error:
            raise self._lost(error) from None
        except KilledWorker as error:
            raise BackendError(f'a batch of episodes killed Dask worker after worker, and '
                               f'the scheduler gave up on it: {error}') from None
        finally:
            self._cancel_unfinished(futures)
        return scores

    def _cancel_unfinished(self, futures: list[Future]) -> None:
        unfinished = [future for future in futures if not future.done()]
        if unfinished and self._client.status == 'running':
            self._client.cancel(unfinished)

    def _lost(self, error: BaseException | None) -> SchedulerLostError:
        reason = getattr(error, 'reason', None) or (
            'the connection dropped' if error is None or not str(error)
            else str(error).splitlines()[0])
        return SchedulerLostError(f'lost the Dask scheduler at {self.address} ({reason})')

    def close(self) -> None:
        """Close the client, and the cluster if this backend started it.

        After a lost scheduler, the client's reconnection attempt is cut short, which Dask
        would log as an error with a traceback: the loss is reported once, by the caller.
        """
        self._recorder.close()
        with _quiet(() if self._client.status == 'running' else CLIENT_LOGGERS):
            self._client.close(timeout=CONNECT_TIMEOUT_S)
        if self._cluster is not None:
            self._cluster.close()

    def __enter__(self) -> DaskBackend:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
