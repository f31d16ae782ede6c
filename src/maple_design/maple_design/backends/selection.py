"""Builds the backend a user asked for (`--backend`, `--scheduler`, `--cluster`).

Everything that can be checked without contacting anything is checked by
`check_backend_options` (combinations, the cluster YAML, scheduler addresses), so a bad
request fails before a run folder is made. Dask is imported only for the `dask` backend.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from maple_design.backends.addresses import (
    check_listening_interface,
    check_scheduler_address,
    InsecureConnectionError,
)
from maple_design.backends.backend import Backend, BackendError
from maple_design.backends.cluster_config import (
    check_queue_settings,
    check_tls_only,
    ClusterConfig,
    ClusterKind,
    load_cluster_config,
)
from maple_design.backends.local import LocalBackend

LOCAL_SCHEDULER = 'local'
"""`--scheduler local`: start a Dask cluster of `jobs` workers on 127.0.0.1."""


class BackendKind(Enum):
    """Where episodes run."""

    LOCAL = 'local'
    DASK = 'dask'


@dataclass(frozen=True)
class BackendOptions:
    """A request for a backend, as the command line gives it.

    Attributes:
        kind: 'local' or 'dask'.
        jobs: local worker processes, or the workers of `--scheduler local`.
        scheduler: tcp://HOST:PORT, tls://HOST:PORT or 'local' (dask only).
        cluster: 'slurm', 'sge' or 'pbs' (dask only, instead of a scheduler).
        cluster_config: the cluster YAML (queue settings and/or TLS certificates).
    """

    kind: str = BackendKind.LOCAL.value
    jobs: int = 1
    scheduler: str | None = None
    cluster: str | None = None
    cluster_config: Path | None = None


def _check_combination(options: BackendOptions) -> None:
    kinds = [kind.value for kind in BackendKind]
    if options.kind not in kinds:
        raise BackendError(f'unknown backend {options.kind!r} (allowed: {", ".join(kinds)})')
    uses_dask = (options.scheduler, options.cluster, options.cluster_config) != (None,) * 3
    if options.kind == BackendKind.LOCAL.value and uses_dask:
        raise BackendError('--scheduler, --cluster and --cluster-config need --backend dask')
    if options.kind == BackendKind.DASK.value and \
            (options.scheduler is None) == (options.cluster is None):
        raise BackendError('--backend dask needs exactly one of --scheduler ADDRESS|local '
                           'and --cluster slurm|sge|pbs')
    if options.cluster is not None and options.cluster_config is None:
        raise BackendError(f'--cluster {options.cluster} needs --cluster-config FILE')


def _cluster_kind(name: str) -> ClusterKind:
    try:
        return ClusterKind(name)
    except ValueError:
        allowed = ', '.join(kind.value for kind in ClusterKind)
        raise BackendError(f'unknown cluster {name!r} (allowed: {allowed})') from None


def check_backend_options(options: BackendOptions) -> ClusterConfig | None:
    """Check a request without contacting anything; return its cluster config, if any.

    Raises:
        BackendError: on a bad combination of options or a bad scheduler address.
        InsecureConnectionError: for plain tcp:// to a host that is not loopback.
        ClusterConfigError: on a bad cluster YAML, naming the file and field.
    """
    _check_combination(options)
    config = (None if options.cluster_config is None
              else load_cluster_config(options.cluster_config))
    if options.cluster is not None:
        _cluster_kind(options.cluster)
        check_queue_settings(config)
        try:
            check_listening_interface(config.scheduler_interface, config.tls)
            check_listening_interface(config.worker_interface, config.tls)
        except InsecureConnectionError as error:
            raise InsecureConnectionError(f'{config.source}: {error}') from None
    elif config is not None:
        check_tls_only(config)
    if options.scheduler not in (None, LOCAL_SCHEDULER):
        check_scheduler_address(options.scheduler, None if config is None else config.tls)
    if options.jobs < 1:
        raise BackendError(f'--jobs must be at least 1, got {options.jobs}')
    return config


def open_backend(options: BackendOptions) -> Backend:
    """Check `options` and build the backend; the caller closes it (a context manager).

    Raises:
        BackendError, InsecureConnectionError, ClusterConfigError: as `check_backend_options`.
        SchedulerLostError: when the scheduler cannot be reached.
    """
    config = check_backend_options(options)
    if options.kind == BackendKind.LOCAL.value:
        return LocalBackend(options.jobs)
    return _open_dask(options, config)


def _open_dask(options: BackendOptions, config: ClusterConfig | None) -> Backend:
    from maple_design.backends import dask_backend, dask_clusters  # Dask only when asked for
    tls = None if config is None else config.tls
    if options.cluster is not None:
        cluster = dask_clusters.create_jobqueue_cluster(_cluster_kind(options.cluster), config)
        cluster.scale(jobs=config.jobs)
    elif options.scheduler == LOCAL_SCHEDULER:
        cluster = dask_clusters.start_local_cluster(options.jobs, tls)
    else:
        return dask_backend.DaskBackend(dask_backend.connect(options.scheduler, tls))
    try:
        return dask_backend.DaskBackend(dask_backend.connect(cluster, tls), cluster)
    except BaseException:
        cluster.close()
        raise
