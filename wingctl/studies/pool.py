"""A local process pool for independent tasks: forked workers, Ctrl-C stops them all.

Shared by the Monte Carlo study (:mod:`wingctl.studies.montecarlo`) and the tuner
(:mod:`wingctl.design.search`).  Workers are forked, so whatever the parent built
before the pool starts (a compiled loop, an evaluator) is inherited, not rebuilt.
They ignore SIGINT: Ctrl-C reaches the parent, which terminates them (queued tasks
are dropped, running ones killed) and re-raises.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from collections.abc import Callable, Iterable, Iterator
from typing import Any

__all__ = ["local_map"]


def _quiet_worker() -> None:
    """Pool workers leave Ctrl-C to the parent, which terminates them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def local_map(
    fn: Callable[[Any], Any], tasks: Iterable[Any], workers: int, *, ordered: bool = False
) -> Iterator[Any]:
    """Yield ``fn(task)`` for every task, in this process or in ``workers`` forked ones.

    Parameters
    ----------
    fn : callable
        A module-level function (picklable by name).
    tasks : iterable
        Its arguments (picklable).
    workers : int
        1: run here, in order; more: a forked pool of that many processes.
    ordered : bool
        Yield in task order (default: as they complete).

    Yields
    ------
    object
        Each result.
    """
    tasks = list(tasks)
    if workers == 1 or len(tasks) <= 1:
        for task in tasks:
            yield fn(task)
        return
    pool = mp.get_context("fork").Pool(min(workers, len(tasks)), initializer=_quiet_worker)
    try:
        it = pool.imap(fn, tasks) if ordered else pool.imap_unordered(fn, tasks)
        yield from it
        pool.close()
    except BaseException:
        # Ctrl-C (or any failure): queued tasks are dropped, running ones killed
        pool.terminate()
        raise
    finally:
        pool.join()
