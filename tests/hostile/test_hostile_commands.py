"""Issue 24: hostile and careless input to the real commands ends in one line, never more.

Each case runs a command's entry point in a child process (forked from the test, so that
nothing is imported again) under a memory limit and a timeout, and must end with a non-zero
exit status, exactly one line on stderr, no traceback, and no run folder left behind. The
`slow` variant runs a few cases as fresh `python -m` processes under an absolute 1 GiB limit.
"""

from __future__ import annotations

from collections.abc import Callable
import json
import os
from pathlib import Path
import resource
import signal
import subprocess
import sys
import traceback

import pytest

from maple_design.cli import episode, race, study
from maple_design.ros import replay_node
from support.hostile_files import (
    ALIAS_BOMB,
    chatter_recording,
    chunk_bomb,
    flipped,
    run_folder,
    write,
)

MEMORY_LIMIT_BYTES = 1 << 30
"""What a case may map beyond what the test process has mapped already (1 GiB)."""
TIMEOUT_S = 30
COMMANDS: dict[str, Callable[[list[str]], int]] = {
    'race': race.main, 'episode': episode.main, 'study': study.main,
    'replay': replay_node.main}
MODULES = {'race': 'maple_design.cli.race', 'episode': 'maple_design.cli.episode',
           'study': 'maple_design.cli.study', 'replay': 'maple_design.ros.replay_node'}
GRAMMAR = 'NumStates "--nstates " i (1, 4)\n'
DEEP_PARENTHESES = 'a "--a " i (1, "' + '(' * 20_000 + '2' + ')' * 20_000 + '")\n'
CONFIG = '{H}/run/config.json'

CASES = [
    # race: command-line values
    ('race', ['--budget', '0']),
    ('race', ['--budget', '-5']),
    ('race', ['--budget', '727']),
    ('race', ['--budget', '1000000000000']),
    ('race', ['--post-eval', '1000000000']),
    ('race', ['--post-eval', '-1']),
    ('race', ['--record', '-1']),
    ('race', ['--record', '100000']),
    ('race', ['--jobs', '0']),
    ('race', ['--jobs', '100000']),
    ('race', ['--batch-size', '1000000000']),
    ('race', ['--lookahead', '1000000000000']),
    ('race', ['--seed', '-1']),
    ('race', ['--seed', str(2**64)]),
    ('race', ['--substeps', '1000000']),
    ('race', ['--iterations', '0']),
    ('race', ['--iterations', '100000000']),
    ('race', ['--digits', '99']),
    ('race', ['--budget', 'abc']),
    ('race', ['--budget', '1e3']),
    ('race', ['--method', 'magic']),
    ('race', ['--profile', 'nope']),
    ('race', ['--mission', '/dev/zero']),
    ('race', ['--mission', '{H}/missing.yaml']),
    ('race', ['--mission', '{H}/bomb.yaml']),
    # race: parameter files
    ('race', ['--method', 'chocolate', '--parameters', '{H}/utf16.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/latin1.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/nul.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/huge.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '/dev/zero']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}'],),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/deep.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/long-expression.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/fixed.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/forbid-all.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/no-software.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/empty.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/many-parameters.txt']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/many-rules.txt']),
    ('race', ['--method', 'evostick', '--parameters', '{H}/grammar.txt']),
    # race: cluster configurations
    ('race', ['--backend', 'dask', '--cluster', 'slurm', '--cluster-config', '{H}/no-tls.yaml']),
    ('race', ['--backend', 'dask', '--cluster', 'slurm', '--cluster-config', '{H}/bomb.yaml']),
    ('race', ['--backend', 'dask', '--cluster', 'slurm', '--cluster-config', '{H}/deep.yaml']),
    ('race', ['--backend', 'dask', '--cluster', 'slurm', '--cluster-config',
              '{H}/many-jobs.yaml']),
    ('race', ['--backend', 'dask', '--cluster', 'slurm', '--cluster-config', '{H}/utf16.txt']),
    ('race', ['--backend', 'dask', '--cluster', 'slurm', '--cluster-config', '{H}/list.yaml']),
    ('race', ['--backend', 'dask', '--cluster', 'slurm', '--cluster-config', '/dev/zero']),
    ('race', ['--backend', 'dask', '--scheduler', 'tcp://10.1.2.3:8786']),
    # race --resume: edited config.json, journals, flags it cannot honour
    ('race', ['--resume', '{H}/string-budget']),
    ('race', ['--resume', '{H}/negative-post-eval']),
    ('race', ['--resume', '{H}/huge-post-eval']),
    ('race', ['--resume', '{H}/unknown-key']),
    ('race', ['--resume', '{H}/deep-json']),
    ('race', ['--resume', '{H}/not-json']),
    ('race', ['--resume', '{H}/list-json']),
    ('race', ['--resume', '{H}/long-int']),
    ('race', ['--resume', '{H}/empty-config']),
    ('race', ['--resume', '{H}/bool-seed']),
    ('race', ['--resume', '{H}/parameters-dev-zero']),
    ('race', ['--resume', '{H}/empty-journal']),
    ('race', ['--resume', '{H}/text-journal']),
    ('race', ['--resume', '{H}/directory-journal']),
    ('race', ['--resume', '{H}/run', '--budget', '3000']),
    ('race', ['--resume', '{H}/run', '--method', 'maple']),
    ('race', ['--resume', '{H}/run', '--mission', 'foraging']),
    ('race', ['--resume', '{H}/run', '--post-eval', '7']),
    ('race', ['--resume', '{H}/run', '--out', '{H}/elsewhere']),
    ('race', ['--resume', '{H}/nowhere']),
    ('race', ['--resume', '{H}/bomb-mission']),
    ('race', ['--resume', '{H}/fixed-parameters']),
    ('race', ['--resume', '{H}/long-method']),
    ('race', ['--mission', '/tmp']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/missing.txt']),
    ('race', ['--backend', 'dask', '--scheduler', 'tls://127.0.0.1:1', '--cluster-config',
              '{H}/tls-missing.yaml']),
    ('race', ['--backend', 'dask', '--scheduler', 'tls://[::1']),
    ('race', ['--backend', 'dask', '--scheduler', 'local', '--cluster-config',
              '{H}/long-key.yaml']),
    ('race', ['--resume', '/dev/null']),
    # episode
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--seeds',
                 '1-1000000000']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--seeds', '5-1',
                 '--record', 'records']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--record',
                 'records', '--render', 'drawings/out.bmp']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--seeds', 'x']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--jobs', '0']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--jobs',
                 '1000000']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--batch-size',
                 '1000000000']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--substeps',
                 '1000000']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt',
                 '--robots-per-process', '0']),
    ('episode', ['--mission', 'foraging', '--software', '/dev/zero']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--record',
                 '{H}/software.txt']),
    ('episode', ['--mission', 'foraging', '--software', '--fsm-config ' + 'x' * 100_000]),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--seeds',
                 '1-' + '9' * 5000]),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--seeds',
                 ','.join(['1'] * 10_000)]),
    ('episode', ['--mission', 'foraging', '--software', '{H}/utf16.txt']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/bomb.yaml']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/deep.yaml']),
    ('episode', ['--mission', 'foraging', '--software', '--fsm-config ' + '--nstates 4 ' * 5000]),
    ('episode', ['--mission', '{H}/bomb.yaml', '--software', '{H}/software.txt']),
    ('episode', ['--mission', '{H}/long-mission.yaml', '--software', '{H}/software.txt']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/software.txt', '--render',
                 '{H}/out.bmp']),
    # study
    ('study', ['4']),
    ('study', ['1', '--scale', 'galactic']),
    ('study', ['1', '--jobs', '0']),
    ('study', ['1', '--batch-size', '1000000000']),
    ('study', ['1', '--scale', 'tiny', '--records', '{H}/study/records-file']),
    ('study', ['1', '--scale', 'tiny', '--records', '{H}/study/deep', '--status']),
    ('study', ['1', '--scale', 'tiny', '--records', '{H}/study/types', '--report',
               '--out', '{H}/study/out']),
    ('study', ['1', '--scale', 'tiny', '--records', '{H}/study/partial']),
    ('study', ['1', '--scale', 'tiny', '--records', '{H}/study/deep', '--verify', '1']),
    ('study', ['1', '--scale', 'paper']),
    ('study', ['1', '--for', 'soon']),
    ('study', ['1', '--for', '0m']),
    ('study', ['1', '--units', '0']),
    ('study', []),
    ('study', ['1', '--missions', 'atlantis']),
    ('study', ['1', '--missions', *(['foraging'] * 3000)]),
    # replay
    ('replay', ['{H}/chatter.mcap', '--render', '{H}/out.png', '--mission', 'foraging']),
    ('replay', ['{H}/flipped-header.mcap', '--info']),
    ('replay', ['{H}/flipped-chunks.mcap', '--render', '{H}/out.png']),
    ('replay', ['{H}/bomb-claimed.mcap', '--render', '{H}/out.png']),
    ('replay', ['{H}/bomb-lying.mcap', '--render', '{H}/out.png']),
    ('replay', ['{H}/bomb-honest.mcap', '--render', '{H}/out.png']),
    ('replay', ['/dev/zero', '--info']),
    ('replay', ['{H}', '--info']),
    ('replay', ['{H}/missing.mcap', '--info']),
    ('replay', ['{H}/software.txt', '--info']),
    ('replay', ['{H}/empty.txt', '--info']),
    ('replay', ['{H}/chatter.mcap', '--rate', 'nan']),
    ('replay', ['{H}/chatter.mcap', '--rate', '0']),
    ('replay', ['{H}/chatter.mcap', '--rate', '1e12']),
    ('replay', ['{H}/chatter.mcap', '--wait', '-1']),
    ('replay', ['{H}/chatter.mcap', '--wait', 'inf']),
    ('replay', ['{H}/chatter.mcap', '--render', '{H}/out.bmp']),
]


def _write_run_folders(folder: Path) -> None:
    run_folder(folder / 'run')
    run_folder(folder / 'string-budget', {'budget': '2000'})
    run_folder(folder / 'negative-post-eval', {'post_eval': -1})
    run_folder(folder / 'huge-post-eval', {'post_eval': 1_000_000_000})
    run_folder(folder / 'unknown-key', {'colour': 'red'})
    run_folder(folder / 'bool-seed', {'seed': True})
    run_folder(folder / 'parameters-dev-zero', {'parameters': '/dev/zero'})
    run_folder(folder / 'deep-json', raw='[' * 100_000)
    run_folder(folder / 'not-json', raw='method: chocolate\n')
    run_folder(folder / 'list-json', raw='[1, 2, 3]')
    run_folder(folder / 'long-int', raw='{"budget": ' + '9' * 5000 + '}')
    run_folder(folder / 'empty-config', raw='')
    (run_folder(folder / 'empty-journal') / 'journal.sqlite').write_bytes(b'')
    (run_folder(folder / 'text-journal') / 'journal.sqlite').write_text('evaluations\n' * 99)
    (run_folder(folder / 'directory-journal') / 'journal.sqlite').mkdir()
    run_folder(folder / 'bomb-mission', {'mission': str(folder / 'bomb.yaml')})
    run_folder(folder / 'fixed-parameters', {'parameters': str(folder / 'fixed.txt')})
    run_folder(folder / 'long-method', {'method': 'm' * 100_000})
    write(folder, 'study/records-file', 'not a folder\n')
    unit = 'dummy-foraging-100-seed1.json'  # Study 1's first unit at the tiny scale
    write(folder, f'study/deep/{unit}', '{"version": ' + '[' * 50_000)
    write(folder, f'study/types/{unit}', '{"version": 1, "unit": "dummy"}')
    write(folder, f'study/partial/{unit}', json.dumps(
        {'version': 1, 'unit': {'method': 'maple', 'mission': 'foraging', 'budget': 5,
                                'seed': 1}}))


def _write_inputs(folder: Path) -> None:
    write(folder, 'utf16.txt', GRAMMAR.encode('utf-16'))
    write(folder, 'latin1.txt', 'caf\u00e9 "--c " c (a)\n'.encode('latin-1'))
    write(folder, 'nul.txt', GRAMMAR + '\x00\n')
    write(folder, 'huge.txt', '# ' + 'x' * (2 << 20) + '\n')
    write(folder, 'deep.txt', DEEP_PARENTHESES)
    write(folder, 'long-expression.txt', 'a "--a " i (1, "' + '+'.join(['1'] * 5000) + '")\n')
    write(folder, 'fixed.txt', 'NumStates "--nstates " c (1)\n')
    write(folder, 'forbid-all.txt', 'NumStates "--nstates " i (1, 4)\n[forbidden]\n'
          'NumStates >= 1\n')
    write(folder, 'no-software.txt', 'NumStates "--fsm-config --nstates " c (1)\n'
          'S0 "--s0 " c (0, 1)\n')
    write(folder, 'empty.txt', '')
    write(folder, 'many-parameters.txt', ''.join(f'p{i} "--p{i} " i (1, 10)\n'
                                                 for i in range(30_000)))
    write(folder, 'many-rules.txt', GRAMMAR + '[forbidden]\n' + 'NumStates > 9\n' * 30_000)
    write(folder, 'grammar.txt', GRAMMAR)
    write(folder, 'bomb.yaml', ALIAS_BOMB)
    write(folder, 'deep.yaml', 'a: ' + '[' * 5000)
    write(folder, 'list.yaml', '- cores\n- 8\n')
    write(folder, 'no-tls.yaml', 'cores: 8\nmemory: 16GB\njobs: 2\nscheduler_interface: ib0\n')
    write(folder, 'many-jobs.yaml', 'cores: 8\nmemory: 16GB\njobs: 200000000\n')
    write(folder, 'tls-missing.yaml', 'tls: {ca_file: nope.pem, cert: c.pem, key: k.pem}\n')
    write(folder, 'long-key.yaml', 'k' * 5000 + ': 1\n')
    write(folder, 'software.txt', '--fsm-config --nstates 1 --s0 0 --rwm0 50\n')
    shipped = Path(__file__).parents[2] / 'src/maple_sim/maple_sim/missions/foraging.yaml'
    write(folder, 'long-mission.yaml', shipped.read_text().replace('duration_s: 120',
                                                                   'duration_s: 1000000000'))


def _write_recordings(folder: Path, small_recording: Path) -> None:
    chatter_recording(folder / 'chatter.mcap')
    flipped(small_recording, folder / 'flipped-header.mcap', (9, 10, 11, 12))
    size = small_recording.stat().st_size
    flipped(small_recording, folder / 'flipped-chunks.mcap',
            tuple(range(size // 4, size // 4 + 64)))
    chunk_bomb(folder / 'bomb-claimed.mcap', 1 << 20, 3 << 30)
    chunk_bomb(folder / 'bomb-lying.mcap', 200 << 20, 1 << 20)
    chunk_bomb(folder / 'bomb-honest.mcap', 200 << 20, 200 << 20)


@pytest.fixture(scope='module')
def hostile_folder(tmp_path_factory, small_recording) -> Path:
    """Every hostile file of the table, in one folder."""
    folder = tmp_path_factory.mktemp('hostile')
    _write_inputs(folder)
    _write_run_folders(folder)
    _write_recordings(folder, small_recording)
    return folder


def mapped_bytes() -> int:
    """The virtual memory this process has mapped (VmSize)."""
    for line in Path('/proc/self/status').read_text().splitlines():
        if line.startswith('VmSize:'):
            return int(line.split()[1]) * 1024
    raise AssertionError('no VmSize in /proc/self/status')


def run_forked(command: str, argv: list[str], cwd: Path) -> tuple[int, str]:
    """Run `command`'s main(argv) in a forked child, bounded; return (status, stderr).

    The child's stdout is `cwd/stdout.txt`.
    """
    errors = cwd / 'stderr.txt'
    output = cwd / 'stdout.txt'
    limit = mapped_bytes() + MEMORY_LIMIT_BYTES
    pid = os.fork()
    if pid == 0:  # the child: never returns
        status = 70
        try:
            os.chdir(cwd)
            error_fd = os.open(errors, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(error_fd, 2)
            os.dup2(os.open(output, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), 1)
            sys.stderr = os.fdopen(2, 'w', closefd=False)
            sys.stdout = os.fdopen(1, 'w', closefd=False)
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
            signal.alarm(TIMEOUT_S)
            status = COMMANDS[command](argv)
        except SystemExit as stop:
            status = stop.code if isinstance(stop.code, int) else 1
        except BaseException:  # noqa: B036 - reported as the traceback the test looks for
            traceback.print_exc()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(status)
    _, wait_status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(wait_status):
        signal_number = os.WTERMSIG(wait_status)
        return -signal_number, errors.read_text(errors='replace')
    return os.WEXITSTATUS(wait_status), errors.read_text(errors='replace')


def expand(argv: list[str], folder: Path) -> list[str]:
    """The arguments with {H} replaced by the hostile folder."""
    return [argument.replace('{H}', str(folder)) for argument in argv]


def assert_one_line_failure(status: int, stderr: str) -> None:
    """A non-zero status (not a signal), one line on stderr, no traceback."""
    assert 'Traceback' not in stderr, stderr[-2000:]
    assert status > 0, f'exit status {status}: {stderr[-500:]}'
    lines = stderr.strip('\n').split('\n')
    assert len(lines) == 1 and lines[0], stderr[-1000:]
    assert len(lines[0]) < 600, lines[0][:600]


@pytest.mark.parametrize('command, argv', CASES,
                         ids=[f'{c}-{i}' for i, (c, _) in enumerate(CASES)])
def test_a_hostile_input_is_one_line_and_a_failure(hostile_folder, tmp_path, command, argv):
    out = tmp_path / 'out'
    arguments = expand(argv, hostile_folder)
    if command == 'race' and '--resume' not in argv:
        arguments += ['--out', str(out)]
    before = {path: path.stat().st_mtime_ns for path in hostile_folder.rglob('*')}
    status, stderr = run_forked(command, arguments, tmp_path)
    assert_one_line_failure(status, stderr)
    assert not out.exists(), 'a run folder was made for a refused request'
    assert not (tmp_path / 'records').exists() and not (tmp_path / 'drawings').exists()
    after = {path: path.stat().st_mtime_ns for path in hostile_folder.rglob('*')}
    assert after == before, 'a refused request changed or added files'


@pytest.mark.parametrize('name', ['bomb-claimed', 'bomb-lying', 'flipped-chunks'])
def test_info_of_a_damaged_recording_names_the_damage_in_bounded_memory(hostile_folder,
                                                                         tmp_path, name):
    path = hostile_folder / f'{name}.mcap'
    status, stderr = run_forked('replay', [str(path), '--info'], tmp_path)
    assert status == 0 and 'Traceback' not in stderr, stderr[-2000:]
    problem = next(line for line in (tmp_path / 'stdout.txt').read_text().splitlines()
                   if line.startswith('problem: '))
    assert str(path) in problem and 'truncated or corrupted' in problem


def test_an_option_equal_to_the_run_s_own_is_accepted_with_resume(hostile_folder):
    args = race.parser().parse_args(['--resume', str(hostile_folder / 'run'), '--budget', '2000',
                                     '--method', 'chocolate', '--jobs', '2'])
    config, folder = race.prepare(args, race.given_options(
        ['--budget', '2000', '--method', 'chocolate', '--jobs', '2']))
    assert folder == hostile_folder / 'run' and config.budget == 2000


@pytest.mark.slow
@pytest.mark.parametrize('command, argv', [
    ('race', ['--budget', '0']),
    ('race', ['--resume', '{H}/huge-post-eval']),
    ('race', ['--method', 'chocolate', '--parameters', '{H}/deep.txt']),
    ('replay', ['{H}/bomb-claimed.mcap', '--render', '{H}/out.png']),
    ('replay', ['{H}/bomb-lying.mcap', '--render', '{H}/out.png']),
    ('episode', ['--mission', 'foraging', '--software', '{H}/bomb.yaml']),
])
def test_a_hostile_input_to_a_fresh_command_is_one_line_under_one_gib(
        hostile_folder, tmp_path, command, argv):
    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT_BYTES, MEMORY_LIMIT_BYTES))

    arguments = expand(argv, hostile_folder)
    if command == 'race':
        arguments += ['--out', str(tmp_path / 'out')]
    result = subprocess.run([sys.executable, '-m', MODULES[command], *arguments], cwd=tmp_path,
                            capture_output=True, text=True, timeout=TIMEOUT_S,
                            preexec_fn=limit)  # noqa: PLW1509 - only setrlimit
    assert_one_line_failure(result.returncode, result.stderr)
    assert not (tmp_path / 'out').exists()


def show_cases(folder: Path, scratch: Path) -> None:  # pragma: no cover - a reviewing aid
    """Print how every case ends (run by hand: not collected)."""
    for index, (command, argv) in enumerate(CASES):
        case = scratch / str(index)
        case.mkdir()
        arguments = expand(argv, folder)
        if command == 'race' and '--resume' not in argv:
            arguments += ['--out', str(case / 'out')]
        status, stderr = run_forked(command, arguments, case)
        print(f'{index:3} {command} {status}: {stderr.strip()[:300]}')
