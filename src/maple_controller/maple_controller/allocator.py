"""Keep freed memory in the process's heap: glibc's default trimming costs batches page faults.

A step of a batch (the controller's input processing, the simulator's sensors) allocates and
frees arrays of a few hundred kB: a 64-episode batch's messages are 20 senders x 2 x 1 280
float64. glibc's malloc adapts its thresholds as a process runs: such an array may be mapped
afresh, or the free top of the heap handed back to the system, at any step, and the next step
then faults its pages in again, at a cost `bench/bench_mixed_controller.py --glibc-defaults`
shows (docs/benchmarks.md). Fixed thresholds keep arrays up to `MMAP_THRESHOLD_BYTES` in the
heap, and up to `TRIM_THRESHOLD_BYTES` of free heap in the process.

The setting is process-wide, so no library import makes it: the project's entry points do
(the episode, race and study commands, their worker processes, and the benches).
"""

from __future__ import annotations

import ctypes
import sys

MMAP_THRESHOLD_BYTES = 16 << 20
"""Allocations up to this size come from the heap, not from a mapping of their own."""

TRIM_THRESHOLD_BYTES = 64 << 20
"""The heap keeps up to this much free memory at its top instead of returning it."""

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # mallopt's parameters, glibc's malloc.h


def keep_freed_memory() -> bool:
    """Fix glibc's heap thresholds in this process (see the module docstring).

    Returns:
        True if both thresholds are set; False where the C library is not glibc (no
        `mallopt`), which leaves the process's allocator as it is.
    """
    if not sys.platform.startswith('linux'):
        return False
    libc = ctypes.CDLL(None)  # the C library the interpreter runs on
    if not hasattr(libc, 'gnu_get_libc_version') or not hasattr(libc, 'mallopt'):
        return False
    mallopt = libc.mallopt
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return (mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES) == 1
            and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES) == 1)
