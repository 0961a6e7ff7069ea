"""Single-threaded BLAS while wingctl computes: small matrices, no spinning helper threads.

wingctl's linear algebra works on tiny matrices (3 x 3 Riccati equations, 13 x 13
Jacobians, stacks of 3 x 3 covariances).  OpenBLAS's helper threads gain nothing on
them, and after each call they spin, waiting for more work, on the other core:
measured on the project's 2-core machine, a 60 s closed-loop simulation took three
times as long with numpy's default threads (the compiled integrator shared its core
with the spinning thread, and scipy's Riccati solver took 12 ms instead of 0.3 ms).
:func:`single_threaded_blas` limits the BLAS libraries to one thread for the duration
of a computation, through threadpoolctl (the standard way to do so at run time),
and restores the user's setting afterwards.

Finding the BLAS libraries means reading the process's memory map (about 2.5 ms,
more than a short simulation's own overhead), so the scan is kept and redone only
when modules have been imported since (a new module may bring a new library).
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from functools import lru_cache

__all__ = ["single_threaded_blas"]


@contextmanager
def single_threaded_blas():
    """A context in which BLAS (and the LAPACK built on it) uses one thread."""
    with _controller(len(sys.modules)).limit(limits=1, user_api="blas"):
        yield


@lru_cache(maxsize=1)
def _controller(n_modules: int):
    """The process's thread pools, scanned once per set of loaded modules (module notes)."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()
