"""Command lines of the suite's commands: one-line usage errors and the bounds of counts."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from contextlib import contextmanager
import signal
from typing import NoReturn

MAX_JOBS = 256
"""Most worker processes (or local Dask workers) a command starts."""
MAX_BATCH_SIZE = 4096
"""Most episodes stepped together in one batch (memory grows with it)."""


class CountError(ValueError):
    """A count given on the command line outside its bounds; names the option and them."""


class ArgumentParser(argparse.ArgumentParser):
    """An `argparse` parser whose usage errors are one line on stderr (exit status 2)."""

    def error(self, message: str) -> NoReturn:
        """Print `<prog>: <message> (see --help)` and exit with status 2."""
        self.exit(2, f'{self.prog}: {message} (see --help)\n')


def check_count(option: str, value: int, low: int, high: int) -> int:
    """Return `value` if `option`'s value lies in [low, high].

    Raises:
        CountError: naming the option and the bounds.
    """
    if not low <= value <= high:
        raise CountError(f'{option} must be in [{low}, {high}], got {value}')
    return value




def _interrupt(signum: int, frame: object) -> NoReturn:
    raise KeyboardInterrupt


@contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """While the context lasts, SIGTERM stops the command as Ctrl-C does: cleanly.

    `timeout`, systemd and batch schedulers end a command with SIGTERM; as an interrupt, the
    command stops its workers and says what it kept instead of dying mid-write.
    """
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
