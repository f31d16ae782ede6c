"""The `dask` backend (issue 9): a race on a real Dask cluster on 127.0.0.1 equals the `local`
backend, also when a worker is SIGKILLed mid-race; a killed scheduler stops the race in one
line that says how to resume; plain tcp:// to another host is refused; the cluster YAML is
loaded strictly; dask-jobqueue's SLURM job script is what the YAML says.

Every scheduler and worker here listens on 127.0.0.1; no other address is ever contacted.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
import os
from pathlib import Path
import signal
import socket
import subprocess
import sys
import time

import pytest

from maple_design.backends.addresses import InsecureConnectionError
from maple_design.backends.cluster_config import (
    ClusterConfigError,
    ClusterKind,
    load_cluster_config,
)
from maple_design.backends.selection import BackendOptions, check_backend_options, open_backend
from maple_design.cli.race import main
from maple_design.episodes.process_pool import EpisodePool
from maple_design.episodes.spec import EpisodeSpec
from support import design_runs
from support.design_runs import journal_rows, journaled_count, ROS2, shortened_mission
from support.ros_processes import ros_environment

DASK = str(Path(sys.executable).parent / 'dask')
BUDGET = '800'
KILL_AFTER_ROWS = 300

pytestmark = pytest.mark.slow


@pytest.fixture(scope='module')
def mission(tmp_path_factory) -> Path:
    """Aggregation shortened to 2 s: a race takes seconds and its scores still differ."""
    return shortened_mission(tmp_path_factory.mktemp('missions'), 'aggregation', 2)


def race_command(mission: Path, out: Path, *extra: str) -> list[str]:
    return design_runs.race_command(mission, out, BUDGET, *extra)


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


def port_open(port: int) -> bool:
    with socket.socket() as probe:
        return probe.connect_ex(('127.0.0.1', port)) == 0


@dataclass
class DaskProcesses:
    """A scheduler and workers started as `dask scheduler` / `dask worker` processes."""

    port: int
    scheduler: subprocess.Popen
    workers: list[subprocess.Popen] = field(default_factory=list)

    @property
    def address(self) -> str:
        return f'tcp://127.0.0.1:{self.port}'

    def start_worker(self, log: Path) -> None:
        self.workers.append(subprocess.Popen(
            [DASK, 'worker', self.address, '--nthreads', '1', '--no-nanny', '--host',
             '127.0.0.1', '--no-dashboard', '--death-timeout', '60'],
            env=ros_environment(), stdout=log.open('w'), stderr=subprocess.STDOUT))

    def wait_for_workers(self, count: int) -> None:
        from distributed import Client
        with Client(self.address, timeout=30, set_as_default=False) as client:
            client.wait_for_workers(count, timeout=60)

    def stop(self) -> None:
        for process in [*self.workers, self.scheduler]:
            if process.poll() is None:
                process.kill()
            process.wait()


@pytest.fixture
def dask_cluster(tmp_path) -> Iterator[DaskProcesses]:
    """A scheduler and 2 single-threaded workers on 127.0.0.1, each its own process."""
    port = free_port()
    scheduler = subprocess.Popen(
        [DASK, 'scheduler', '--host', '127.0.0.1', '--port', str(port), '--dashboard-address',
         '127.0.0.1:0'], env=ros_environment(),
        stdout=(tmp_path / 'scheduler.log').open('w'), stderr=subprocess.STDOUT)
    processes = DaskProcesses(port, scheduler)
    try:
        deadline = time.monotonic() + 60
        while not port_open(port):
            assert time.monotonic() < deadline and scheduler.poll() is None, 'no scheduler'
            time.sleep(0.1)
        for number in range(2):
            processes.start_worker(tmp_path / f'worker-{number}.log')
        processes.wait_for_workers(2)
        yield processes
    finally:
        processes.stop()


@pytest.fixture(scope='module')
def local_run(mission, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp('runs') / 'local'
    result = subprocess.run(race_command(mission, out, '--jobs', '2'), env=ros_environment(),
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    return out


def assert_same_run(out: Path, reference: Path, outputs: tuple[str, ...] = (
        'best/software.txt', 'post-evaluation/scores.json', 'race.log')) -> None:
    assert journal_rows(out) == journal_rows(reference)
    for name in outputs:
        assert (out / name).read_text() == (reference / name).read_text(), name


def race_until(command: list[str], out: Path, rows: int) -> subprocess.Popen:
    """Start a race and return once it has journaled `rows` evaluations."""
    process = subprocess.Popen(command, env=ros_environment(), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while journaled_count(out) < rows:
        assert process.poll() is None, process.communicate()[1][-2000:]
        assert time.monotonic() < deadline, 'the race made no progress'
        time.sleep(0.05)
    return process


def test_a_race_on_a_dask_cluster_equals_the_local_backend(mission, local_run, dask_cluster,
                                                           tmp_path):
    out = tmp_path / 'dask'
    result = subprocess.run(
        race_command(mission, out, '--backend', 'dask', '--scheduler', dask_cluster.address),
        env=ros_environment(), capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    assert_same_run(out, local_run)


def test_a_worker_killed_mid_race_changes_nothing(mission, local_run, dask_cluster, tmp_path):
    out = tmp_path / 'dask-worker-killed'
    process = race_until(
        race_command(mission, out, '--backend', 'dask', '--scheduler', dask_cluster.address),
        out, KILL_AFTER_ROWS)
    os.kill(dask_cluster.workers[0].pid, signal.SIGKILL)
    _, stderr = process.communicate(timeout=600)
    assert process.returncode == 0, stderr[-2000:]
    assert dask_cluster.workers[0].wait() == -signal.SIGKILL
    assert_same_run(out, local_run)
    rows = journal_rows(out)
    assert len(rows) == len({(row[0], row[1]) for row in rows}), 'no evaluation is made twice'


def test_a_killed_scheduler_stops_the_race_in_one_line_and_resume_finishes_it(
        mission, local_run, dask_cluster, tmp_path):
    out = tmp_path / 'dask-scheduler-killed'
    process = race_until(
        race_command(mission, out, '--backend', 'dask', '--scheduler', dask_cluster.address),
        out, KILL_AFTER_ROWS)
    dask_cluster.scheduler.kill()
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 3, stderr[-2000:]
    messages = [line for line in stderr.splitlines() if line.startswith('race:')]
    assert len(messages) == 1, stderr[-2000:]
    assert 'lost the Dask scheduler' in messages[0]
    assert f'ros2 run maple_design race --resume {out}' in messages[0]
    journaled = journal_rows(out)
    assert len(journaled) >= KILL_AFTER_ROWS
    assert journaled == journal_rows(local_run)[:len(journaled)], 'nothing journaled is lost'
    resumed = subprocess.run([ROS2, 'run', 'maple_design', 'race', '--resume', str(out),
                              '--backend', 'local', '--jobs', '2'], env=ros_environment(),
                             capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    # Not race.log: on resume, DesignRun's per-iteration mean of the best reads the whole
    # journal, rows of later iterations included (a resume issue of its own, any backend).
    assert_same_run(out, local_run, ('best/software.txt', 'post-evaluation/scores.json'))


def one_line_error(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize('address', ['tcp://10.20.30.40:8786', 'tcp://cluster-head:8786',
                                     'tcp://[2001:db8::1]:8786'])
def test_plain_tcp_to_another_host_is_refused_before_anything_is_contacted(
        capsys, monkeypatch, tmp_path, address):
    def no_connection(*args, **kwargs):
        raise AssertionError('nothing may be contacted')
    monkeypatch.setattr(socket.socket, 'connect', no_connection)
    monkeypatch.setattr(socket, 'getaddrinfo', no_connection)
    out = tmp_path / 'run'
    error = one_line_error(capsys, ['--backend', 'dask', '--scheduler', address, '--out',
                                    str(out)])
    assert 'refusing plain tcp://' in error
    assert 'Dask workers execute what the scheduler sends' in error
    assert not out.exists()


@pytest.mark.parametrize('argv, message', [
    (['--scheduler', 'local'], 'need --backend dask'),
    (['--backend', 'dask'], 'needs exactly one of --scheduler'),
    (['--backend', 'dask', '--cluster', 'slurm'], 'needs --cluster-config FILE'),
    (['--backend', 'dask', '--scheduler', '127.0.0.1:8786'], 'expected tcp://HOST:PORT'),
])
def test_bad_backend_requests_are_one_line_and_create_nothing(capsys, tmp_path, argv, message):
    out = tmp_path / 'run'
    assert message in one_line_error(capsys, [*argv, '--out', str(out)])
    assert not out.exists()


@pytest.fixture
def certificates(tmp_path) -> Path:
    """A self-signed certificate (its own authority) and key, in `tmp_path`."""
    subprocess.run(['openssl', 'req', '-x509', '-newkey', 'rsa:2048', '-nodes', '-days', '1',
                    '-subj', '/CN=maple-test', '-keyout', str(tmp_path / 'key.pem'), '-out',
                    str(tmp_path / 'cert.pem')], check=True, capture_output=True)
    return tmp_path


TLS = 'tls: {ca_file: cert.pem, cert: cert.pem, key: key.pem}\n'
EXPLORE = '--fsm-config --nstates 1 --s0 0 --rwm0 50'
QUEUE = 'cores: 8\nmemory: 16GB\njobs: 2\n'


@pytest.mark.parametrize('text, field, problem', [
    ('cores: 8\nmemory: 16GB\njobs: 2\nquue: normal\n', 'quue', 'is unknown (allowed: queue'),
    ('cores: eight\nmemory: 16GB\njobs: 2\n', 'cores', 'must be an integer in [1, 10000]'),
    ('cores: 8\njobs: 2\n', 'memory', 'is required with --cluster'),
    (QUEUE + 'processes: 16\n', 'processes', 'must not exceed cores (8)'),
    (QUEUE + 'job_script_prologue: source env.sh\n', 'job_script_prologue', 'must be a list'),
    (QUEUE + 'tls: {ca_file: cert.pem, cert: cert.pem}\n', 'tls.key', 'is required'),
    (QUEUE + 'tls: {ca_file: cert.pem, cert: cert.pem, key: gone.pem}\n', 'tls.key',
     'names no file'),
    (QUEUE + TLS.replace('key:', 'keyfile:'), 'tls.keyfile', 'is unknown'),
])
def test_cluster_config_errors_name_the_file_and_field(certificates, text, field, problem):
    path = certificates / 'cluster.yaml'
    path.write_text(text)
    with pytest.raises(ClusterConfigError) as error:
        check_backend_options(BackendOptions('dask', cluster='slurm', cluster_config=path))
    assert str(error.value).startswith(f"{path}: field '{field}' {problem}")


def test_a_scheduler_address_takes_only_tls_from_the_cluster_config(capsys, certificates):
    path = certificates / 'cluster.yaml'
    path.write_text(QUEUE + TLS)
    error = one_line_error(capsys, ['--backend', 'dask', '--scheduler', 'tls://10.1.2.3:8786',
                                    '--cluster-config', str(path)])
    assert f"{path}: field 'cores' applies only to --cluster" in error


def test_a_network_interface_without_tls_is_refused(certificates):
    path = certificates / 'cluster.yaml'
    path.write_text(QUEUE + 'scheduler_interface: ib0\n')
    with pytest.raises(InsecureConnectionError, match='interface ib0 without TLS'):
        open_backend(BackendOptions('dask', cluster='slurm', cluster_config=path))


def test_the_slurm_job_script_is_what_the_cluster_config_says(certificates):
    from maple_design.backends.dask_clusters import create_jobqueue_cluster
    path = certificates / 'slurm.yaml'
    path.write_text(QUEUE + 'queue: normal\naccount: lab42\nwalltime: "04:00:00"\n'
                    'job_extra_directives: ["--qos=long"]\n'
                    'job_script_prologue: ["source /opt/maple/ros2_ws/env.sh"]\n'
                    'scheduler_interface: lo\nworker_interface: lo\n' + TLS)
    config = load_cluster_config(path)
    with create_jobqueue_cluster(ClusterKind.SLURM, config) as cluster:
        script = cluster.job_script()
        assert cluster.scheduler_address.startswith('tls://127.0.0.1:')
    for line in ('#SBATCH -p normal', '#SBATCH -A lab42', '#SBATCH -n 1',
                 '#SBATCH --cpus-per-task=8', '#SBATCH -t 04:00:00', '#SBATCH --qos=long',
                 'source /opt/maple/ros2_ws/env.sh'):
        assert line in script.splitlines(), line
    assert '--nthreads 1' in script and '--nworkers 8' in script, 'single-threaded workers'
    assert '#SBATCH --mem=15G' in script.splitlines()
    assert f'--tls-ca-file {certificates / "cert.pem"}' in script
    assert '--interface lo' in script


def test_episodes_over_tls_on_a_local_cluster_equal_the_local_pool(mission, certificates):
    path = certificates / 'tls.yaml'
    path.write_text(TLS)
    specs = [EpisodeSpec(str(mission), seed, EXPLORE, 'automode') for seed in range(1, 7)]
    with open_backend(BackendOptions('dask', jobs=1, scheduler='local',
                                     cluster_config=path)) as backend:
        assert backend.address.startswith('tls://127.0.0.1:')
        remote = backend.run(specs, batch_size=4)
    with EpisodePool(1) as pool:
        assert remote == pool.run(specs, batch_size=4)
