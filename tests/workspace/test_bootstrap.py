"""The bootstrap is idempotent, and a failed set-up names its cause and leaves nothing trusted."""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import subprocess

import pytest

from support.repository import ROOT, SRC, WORKSPACE

BOOTSTRAP = str(WORKSPACE / 'bootstrap')


def run(command: list[str], **env_overrides: str) -> subprocess.CompletedProcess:
    env = {**os.environ, **env_overrides}
    return subprocess.run(command, capture_output=True, text=True, env=env, timeout=600)


def test_a_second_run_changes_nothing():
    venv = Path(os.environ.get('MAPLE_VENV', WORKSPACE / '.venv'))
    stamps = [venv / '.maple-deps-stamp', WORKSPACE / '.maple-packages-stamp',
              ROOT / 'tests' / 'foxglove' / 'node_modules' / '.maple-npm-stamp']
    before = [(p.read_text(), p.stat().st_mtime_ns) for p in stamps]
    result = run([BOOTSTRAP])
    assert result.returncode == 0, result.stderr
    assert result.stderr == ''
    assert [(p.read_text(), p.stat().st_mtime_ns) for p in stamps] == before


@pytest.mark.slow
def test_a_package_that_fails_to_build_is_named_and_nothing_is_left_trusted(tmp_path):
    source = tmp_path / 'src'
    shutil.copytree(SRC, source, ignore=shutil.ignore_patterns('__pycache__'))
    (source / 'maple_sim' / 'setup.py').write_text('this is not python\n')
    build_dir = tmp_path / 'ws'
    result = run([BOOTSTRAP], MAPLE_SRC=str(source), MAPLE_BUILD_DIR=str(build_dir))
    assert result.returncode != 0
    assert "package 'maple_sim' failed to build" in result.stderr
    assert not (build_dir / '.maple-packages-stamp').exists()
    assert not (build_dir / 'install').exists()
    entered = run(['bash', '-c', f'source {WORKSPACE / "env.sh"}'], MAPLE_BUILD_DIR=str(build_dir))
    assert entered.returncode != 0
    assert 'run ros2_ws/bootstrap' in entered.stderr


@pytest.mark.slow
def test_a_failed_dependency_install_removes_the_half_made_environment(tmp_path):
    requirements = tmp_path / 'requirements.txt'
    requirements.write_text('maple-no-such-distribution==0.0.0\n')
    venv = tmp_path / 'venv'
    result = run([BOOTSTRAP], MAPLE_REQUIREMENTS=str(requirements), MAPLE_VENV=str(venv),
                 MAPLE_BUILD_DIR=str(tmp_path / 'ws'), PIP_NO_INDEX='1')
    assert result.returncode != 0
    assert 'installing the pinned Python dependencies failed' in result.stderr
    assert not venv.exists()


@pytest.mark.slow
def test_a_removed_package_does_not_linger_in_the_install(tmp_path):
    source = tmp_path / 'src'
    shutil.copytree(SRC, source, ignore=shutil.ignore_patterns('__pycache__'))
    build_dir = tmp_path / 'ws'
    overrides = dict(MAPLE_SRC=str(source), MAPLE_BUILD_DIR=str(build_dir))
    assert run([BOOTSTRAP], **overrides).returncode == 0
    assert (build_dir / 'install' / 'share' / 'maple_design').is_dir()
    shutil.rmtree(source / 'maple_design')
    result = run([BOOTSTRAP], **overrides)
    assert result.returncode == 0, result.stderr
    assert not (build_dir / 'install' / 'share' / 'maple_design').exists()
    assert (build_dir / 'install' / 'share' / 'maple_tracking').is_dir()


def test_a_failed_npm_install_is_one_line_and_leaves_no_node_modules(tmp_path):
    packages = tmp_path / 'node'
    (packages / 'node_modules').mkdir(parents=True)
    (packages / 'package.json').write_text('{"name": "broken", "private": true}\n')
    (packages / 'package-lock.json').write_text('this is not a lock file\n')
    result = run([BOOTSTRAP], MAPLE_NODE_PACKAGES=str(packages))
    assert result.returncode != 0
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith(f'bootstrap: npm ci of {packages}/package-lock.json failed')
    assert not (packages / 'node_modules').exists()
