"""The cluster YAML: batch-queue settings and TLS certificates, loaded strictly.

    # slurm.yaml, for --cluster slurm --cluster-config slurm.yaml
    queue: normal            # partition (SLURM), queue (SGE, PBS)
    account: lab42           # account (SLURM, PBS) or project (SGE)
    cores: 8                 # cores per job
    memory: 16GB             # memory per job
    processes: 8             # Dask workers per job (default: cores, single-threaded workers)
    walltime: '04:00:00'
    jobs: 12                 # jobs submitted: workers = jobs x processes
    job_extra_directives: ['--qos=long']
    job_script_prologue: ['source /home/me/maple/ros2_ws/env.sh']
    log_directory: dask-logs
    python: /home/me/maple/ros2_ws/.venv/bin/python
    worker_interface: ib0    # network interface the workers listen on
    scheduler_interface: ib0 # the scheduler listens here (default 127.0.0.1; needs tls)
    tls: {ca_file: ca.pem, cert: maple.pem, key: maple-key.pem}

Relative certificate paths are relative to the YAML file. With `--scheduler`, only `tls` may
be given. Errors name the file and the field, and list the allowed fields.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from maple_controller.user_input import excerpt, InputError, load_yaml, read_text_file

QUEUE_FIELDS = ('queue', 'account', 'cores', 'memory', 'processes', 'walltime', 'jobs',
                'job_extra_directives', 'job_script_prologue', 'log_directory', 'python',
                'worker_interface', 'scheduler_interface')
"""The batch-queue settings, only for --cluster."""
REQUIRED_QUEUE_FIELDS = ('cores', 'memory', 'jobs')
TLS_FIELDS = ('ca_file', 'cert', 'key')
MAX_COUNT = 10_000
"""Largest cores, processes or jobs accepted (a typo of a few digits more is refused)."""


class ClusterKind(Enum):
    """The batch-queue systems dask-jobqueue submits workers to."""

    SLURM = 'slurm'
    SGE = 'sge'
    PBS = 'pbs'

    @property
    def account_keyword(self) -> str:
        """The dask-jobqueue keyword that `account` becomes (SGE calls it a project)."""
        return 'project' if self is ClusterKind.SGE else 'account'


class ClusterConfigError(ValueError):
    """A cluster YAML that is unreadable, malformed or incomplete (names the file and field)."""


@dataclass(frozen=True)
class TlsFiles:
    """Dask TLS certificates (PEM), used by this client and handed to the workers.

    Attributes:
        ca_file: the certificate authority every party checks the others against.
        cert: this party's certificate, signed by the authority.
        key: the private key of `cert`.
    """

    ca_file: str
    cert: str
    key: str


@dataclass(frozen=True)
class ClusterConfig:
    """The settings of one cluster YAML; see the module docstring for the fields' meaning."""

    source: str
    queue: str | None = None
    account: str | None = None
    cores: int | None = None
    memory: str | None = None
    processes: int | None = None
    walltime: str | None = None
    jobs: int | None = None
    job_extra_directives: tuple[str, ...] = ()
    job_script_prologue: tuple[str, ...] = ()
    log_directory: str | None = None
    python: str | None = None
    worker_interface: str | None = None
    scheduler_interface: str | None = None
    tls: TlsFiles | None = None

    def queue_fields_given(self) -> list[str]:
        """Return the names of the batch-queue settings this file sets."""
        defaults = ClusterConfig(self.source)
        return [name for name in QUEUE_FIELDS if getattr(self, name) != getattr(defaults, name)]


def _fail(source: str, field: str, problem: str) -> ClusterConfigError:
    return ClusterConfigError(f'{source}: field {field!r} {problem}')


def _text(source: str, field: str, value: object) -> str:
    if not isinstance(value, str) or not value.strip():
        raise _fail(source, field, f'must be a non-empty string, got {excerpt(value)}')
    return value


def _positive_int(source: str, field: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_COUNT:
        raise _fail(source, field, f'must be an integer in [1, {MAX_COUNT}], got '
                    f'{excerpt(value)}')
    return value


def _texts(source: str, field: str, value: object) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise _fail(source, field, f'must be a list of strings, got {excerpt(value)}')
    return tuple(_text(source, field, item) for item in value)


def _field_parser(name: str) -> Callable[[str, str, object], object]:
    if name in ('cores', 'processes', 'jobs'):
        return _positive_int
    if name in ('job_extra_directives', 'job_script_prologue'):
        return _texts
    return _text


def _check_keys(source: str, mapping: dict, allowed: tuple[str, ...], prefix: str = '') -> None:
    for key in mapping:
        if key not in allowed:
            raise _fail(source, f'{prefix}{str(key)[:40]}',
                        f'is unknown (allowed: {", ".join(allowed)})')


def _tls_files(source: str, value: object) -> TlsFiles:
    if not isinstance(value, dict):
        raise _fail(source, 'tls', f'must be a mapping of {", ".join(TLS_FIELDS)}, got '
                    f'{excerpt(value)}')
    _check_keys(source, value, TLS_FIELDS, 'tls.')
    paths = {}
    for name in TLS_FIELDS:
        if name not in value:
            raise _fail(source, f'tls.{name}', 'is required (a PEM file)')
        path = Path(source).parent / _text(source, f'tls.{name}', value[name])
        if not path.is_file():
            raise _fail(source, f'tls.{name}', f'names no file: {path}')
        paths[name] = str(path.resolve())
    return TlsFiles(**paths)


def parse_cluster_config(text: str, source: str) -> ClusterConfig:
    """Return the settings of the cluster YAML `text`, read from the file `source`.

    Raises:
        ClusterConfigError: on malformed YAML, a document that is no mapping, an unknown
            field, a value of the wrong type, or a missing certificate file.
    """
    try:
        document = load_yaml(text, source)
    except InputError as error:
        raise ClusterConfigError(str(error)) from None
    if not isinstance(document, dict):
        raise ClusterConfigError(f'{source}: must be a mapping of settings, got '
                                 f'{excerpt(document)}')
    _check_keys(source, document, (*QUEUE_FIELDS, 'tls'))
    values = {name: _field_parser(name)(source, name, value)
              for name, value in document.items() if name != 'tls'}
    if 'tls' in document:
        values['tls'] = _tls_files(source, document['tls'])
    return ClusterConfig(source, **values)


def load_cluster_config(path: Path) -> ClusterConfig:
    """Read and parse the cluster YAML at `path`; see `parse_cluster_config`.

    Raises:
        ClusterConfigError: as `parse_cluster_config`, or when the file cannot be read.
    """
    try:
        text = read_text_file(path)
    except InputError as error:
        raise ClusterConfigError(f'cluster config {error}') from None
    return parse_cluster_config(text, str(path))


def check_queue_settings(config: ClusterConfig) -> None:
    """Raise unless `config` has what a batch-queue cluster needs.

    Raises:
        ClusterConfigError: naming a missing field, or processes above cores.
    """
    for name in REQUIRED_QUEUE_FIELDS:
        if getattr(config, name) is None:
            raise _fail(config.source, name, 'is required with --cluster')
    if config.processes is not None and config.processes > config.cores:
        raise _fail(config.source, 'processes',
                    f'must not exceed cores ({config.cores}), got {config.processes}')


def check_tls_only(config: ClusterConfig) -> None:
    """Raise if `config` sets batch-queue settings, which only --cluster uses.

    Raises:
        ClusterConfigError: naming the first such field.
    """
    given = config.queue_fields_given()
    if given:
        raise _fail(config.source, given[0], 'applies only to --cluster (with --scheduler, '
                    'the cluster config holds only tls)')

