"""The compiled RODAS4 run function of the simulation engine, called on a run's arrays.

:class:`RunCall` wraps the plain C function of :func:`.rodas.rodas_unit` (loaded with
``ctypes``, which releases the GIL for the call).  It hands the C the run's own samples,
sample by sample, and the list of groups, and the C writes the states, the outputs and
their validity straight into the arrays of the :class:`~.engine.Trajectory`: nothing is
copied group by group.  The groups go to the C in chunks of at most :data:`CHUNK`
sample intervals, so that Ctrl-C (Python's signal handlers run between calls) stops a
long run within one chunk, about 50 ms of integration on the paper's loops.  Every group
starts afresh, so the chunks do not change the numbers.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

__all__ = ["CHUNK", "Failure", "RunCall"]

#: Sample intervals integrated by one call at most (module notes).
CHUNK = 2048

_INT, _PTR = ctypes.c_longlong, ctypes.c_void_p


@dataclass(frozen=True)
class Failure:
    """Why a run stopped early: ``kind`` "integrator" (no step met the tolerance, or a
    derivative was not finite) with the failed group's first and end intervals ``a``,
    ``b``; or "diverged" with the first sample ``a`` where a state passed the bound and
    that state's index ``b``.  ``text`` says what the integrator reported."""

    kind: str
    a: int
    b: int
    text: str = (
        "no step size met the tolerance within the step limit of a sample interval (a "
        "blow-up, or a discontinuity the solver cannot pass), or a derivative was not finite"
    )


class RunCall:
    """The compiled run function of one loop (module notes).

    Parameters
    ----------
    fn : ctypes function
        :data:`.rodas.RUN_SYMBOL` of the loop's library.
    n : int
        States of the loop.
    max_group : int
        The largest group, in intervals (the C's work array holds its states).
    """

    def __init__(self, fn, n: int, max_group: int) -> None:
        fn.restype = ctypes.c_int
        fn.argtypes = [_INT, *[_PTR] * 8, _INT, *[_PTR] * 4]
        self._fn, self.n, self.max_group = fn, n, max_group

    def __call__(self, t, U, M, Mi, groups, z, pp, X, Y, V) -> tuple[int, Failure | None]:
        """Integrate every group from the scaled state ``z``; fill ``X``, ``Y``, ``V``
        (C-ordered (rows, N+1)) at the samples 1..N.  Returns the number of calls and the
        failure that stopped the run, if any.

        ``t`` (N+1,), ``U`` (nu, N+1), ``M`` (nm, N+1), ``Mi`` (nm, N) are the run's
        times, inputs, sample masks and interval masks; ``groups`` the engine's
        (first interval, size, affine) triples.
        """
        g = np.asarray(groups, dtype=np.int64).reshape(-1, 3)
        ts = np.ascontiguousarray(t, dtype=float)
        Us = np.ascontiguousarray(U.T, dtype=float)  # sample by sample
        Ms = np.ascontiguousarray(M.T, dtype=float)
        Mis = np.ascontiguousarray(Mi.T, dtype=float)
        ppc = np.ascontiguousarray(pp, dtype=float)
        zc = np.array(z, dtype=float)
        work = np.empty(self.n * self.max_group)
        where = np.zeros(2, dtype=np.int64)
        for arr in (X, Y, V):
            if not (arr.flags.c_contiguous and arr.dtype == float):
                raise ValueError("the run's output arrays must be C-ordered float arrays")
        ld = X.shape[1]
        # chunks of consecutive groups covering at most CHUNK intervals each
        bounds = np.searchsorted(g[:, 0], np.arange(0, ts.size - 1, CHUNK))
        bounds = np.append(np.unique(bounds), g.shape[0])
        calls = 0
        for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True):
            if b <= a:
                continue
            code = self._fn(
                b - a,
                g[a:].ctypes.data,
                ts.ctypes.data,
                Us.ctypes.data,
                Mis.ctypes.data,
                Ms.ctypes.data,
                ppc.ctypes.data,
                zc.ctypes.data,
                work.ctypes.data,
                ld,
                X.ctypes.data,
                Y.ctypes.data,
                V.ctypes.data,
                where.ctypes.data,
            )
            calls += 1
            if code == 3:
                return calls, Failure("diverged", int(where[0]), int(where[1]))
            if code:
                first, size = int(g[a + where[0], 0]), int(g[a + where[0], 1])
                return calls, Failure("integrator", first, first + size)
        return calls, None
