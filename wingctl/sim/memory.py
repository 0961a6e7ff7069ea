"""Heap memory kept by the C allocator between runs, so a run's arrays need no new pages.

A 60 s run at 100 Hz allocates about 4.5 MB of arrays (states, outputs, the
covariance check's matrices) and frees them.  glibc's ``malloc`` gives memory
that large back to the kernel on ``free`` once the free top of the heap exceeds
its trim threshold, and the next run's arrays then fault every page in again:
1117 minor page faults per run of the paper's 60 s of steps, about 4 ms of a
13 ms run on the project's virtual machine, where a fault costs some 3 µs
(benchmarks/run.py).  :func:`keep_heap_pad` asks glibc to keep
:data:`TOP_PAD` bytes at the top of the heap when it trims (``mallopt(M_TOP_PAD)``,
glibc manual, "Malloc Tunable Parameters"), which takes the faults to zero.

The setting belongs to the process, not to wingctl: it is made once, by the
first :class:`~wingctl.sim.Simulator`, and costs at most :data:`TOP_PAD` bytes of
resident memory.  ``WINGCTL_TOP_PAD`` (bytes) changes the amount; ``0`` leaves
the allocator untouched, and so does a pad the user gave glibc itself
(``MALLOC_TOP_PAD_``).  On a C library other than glibc nothing is done.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import platform
from functools import lru_cache

__all__ = ["TOP_PAD", "keep_heap_pad"]

#: Bytes kept at the top of the heap: 16 MiB took the faults of the 60 s run to zero
#: (8 MiB left some on the gust runs of a Monte Carlo worker).
TOP_PAD = 16 * 2**20

_M_TOP_PAD = -2  # glibc's malloc.h


@lru_cache(maxsize=1)
def keep_heap_pad() -> int:
    """Set glibc's ``M_TOP_PAD`` once per process (module notes).

    Returns
    -------
    int
        The pad set, bytes; 0 when nothing was set (``WINGCTL_TOP_PAD=0``, the user's
        own ``MALLOC_TOP_PAD_``, or not glibc).

    Raises
    ------
    ValueError
        ``WINGCTL_TOP_PAD`` is not an integer in [0, 2**30].
    """
    raw = os.environ.get("WINGCTL_TOP_PAD")
    pad = TOP_PAD
    if raw is not None:
        try:
            pad = int(raw)
        except ValueError:
            pad = -1
        if not 0 <= pad <= 2**30:
            raise ValueError(
                f"WINGCTL_TOP_PAD = {raw!r} must be an integer number of bytes in [0, 2**30]"
            )
    if pad == 0 or "MALLOC_TOP_PAD_" in os.environ or platform.libc_ver()[0] != "glibc":
        return 0
    libc = ctypes.CDLL(ctypes.util.find_library("c"))
    return pad if libc.mallopt(_M_TOP_PAD, ctypes.c_int(pad)) == 1 else 0
