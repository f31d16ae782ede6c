from __future__ import annotations

import platform
import subprocess
import sys
import textwrap

import pytest

# Allocate, write and free an 8 MiB array five times after the first; print the page faults.
REUSE = textwrap.dedent("""
    import resource, sys
    import numpy as np
    from maple_controller.allocator import keep_freed_memory
    applied = keep_freed_memory() if sys.argv[1] == 'keep' else None
    np.ones(1 << 20)  # the first time, the pages are new
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(5):
        array = np.ones(1 << 20)
        del array
    print(applied, resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
""")


def reuse_faults(mode: str) -> tuple[str, int]:
    out = subprocess.run([sys.executable, '-c', REUSE, mode], check=True, capture_output=True,
                         text=True, timeout=60).stdout.split()
    return out[0], int(out[1])


@pytest.mark.skipif(platform.libc_ver()[0] != 'glibc', reason="mallopt is glibc's")
def test_freed_arrays_are_reused_without_page_faults():
    applied, faults = reuse_faults('keep')
    assert applied == 'True'
    assert faults < 64  # 5 x 2048 pages were written
    # glibc's defaults map such an array afresh (here: about 500 faults for the five).
    assert reuse_faults('default')[1] > faults
