"""Regression for issue 22 (item 6): `colcon test` runs each package's linters (test/), so that
`colcon test-result` counts real tests, not 0, and none fails."""

from __future__ import annotations

import re
import subprocess

import pytest

from support.repository import PACKAGES, ROOT, SRC

pytestmark = pytest.mark.slow


def test_every_package_has_linters_that_colcon_test_runs():
    for package in PACKAGES:
        assert (SRC / package / 'test' / 'test_linters.py').is_file(), package
        assert "tests_require=['pytest']" in (SRC / package / 'setup.py').read_text(), package


def test_colcon_test_runs_a_packages_linters_and_test_result_counts_them(tmp_path):
    colcon = ['colcon', '--log-base', str(tmp_path / 'log')]
    tested = subprocess.run(
        [*colcon, 'test', '--base-paths', 'src', '--packages-select', 'maple_tracking',
         '--build-base', str(tmp_path / 'build'), '--install-base', str(tmp_path / 'install'),
         '--event-handlers', 'console_direct-'],
        cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert tested.returncode == 0, tested.stdout + tested.stderr
    result = subprocess.run(
        [*colcon, 'test-result', '--test-result-base', str(tmp_path / 'build')],
        cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = re.search(r'Summary: (\d+) tests, (\d+) errors, (\d+) failures, (\d+) skipped',
                        result.stdout)
    assert summary is not None, result.stdout
    tests, errors, failures, _ = map(int, summary.groups())
    assert tests > 0 and errors == 0 and failures == 0, result.stdout
