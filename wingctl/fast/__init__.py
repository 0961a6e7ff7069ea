"""The fast simulation path: a wingctl loop compiled into one numba right-hand side.

:func:`compile_system` turns a loop of wingctl blocks into a
:class:`~wingctl.fast.program.Program` (checked against the blocks' Python
kernels); :func:`integrate` runs it on a piecewise-linear input grid with an
adaptive Radau IIA method (:mod:`wingctl.fast._radau`).  Most users reach
this through ``wingctl.simulate(..., fast=True)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError
from . import _radau
from .program import FastPathError, Program, compile_system, wing_model_params
from .steady import steady_state

__all__ = [
    "FastPathError",
    "FastResult",
    "Program",
    "compile_system",
    "integrate",
    "steady_state",
    "wing_model_params",
]

#: Newton stops when its predicted remaining correction is below this fraction of the
#: error tolerance (Hairer's default is 1e-3 at rtol 1e-6; tighter costs ~one
#: iteration per step and keeps the stages far below the error estimate).
NEWTON_TOL = 1e-4


@dataclass
class FastResult:
    """States and outputs on the grid, with the integrator's counters."""

    states: np.ndarray
    outputs: np.ndarray
    stats: dict


def integrate(
    program: Program,
    t: np.ndarray,
    U: np.ndarray,
    x0: np.ndarray,
    rtol: float,
    atol: np.ndarray,
    params: np.ndarray | None = None,
    name: str = "system",
    state_labels=None,
    max_steps: int = 10_000_000,
) -> FastResult:
    """Integrate a compiled loop on the time grid ``t`` with inputs ``U`` (linear between).

    Parameters
    ----------
    program : Program
        From :func:`compile_system`.
    t : ndarray (N,)
        Strictly increasing times, s: every one is a step end and an output time.
    U : ndarray (ninputs, N)
        Input samples; linear in between.
    x0 : ndarray (nstates,)
        Initial state.
    rtol : float
        Relative tolerance.
    atol : ndarray (nstates,)
        Absolute tolerance per state (its typical size times rtol).
    params : ndarray, optional
        Parameters replacing ``program.params`` (same layout).
    name, state_labels : optional
        For error messages.
    max_steps : int
        Bound on accepted steps.

    Returns
    -------
    FastResult

    Raises
    ------
    SimulationError
        If the step size underflows or a state diverges (beyond 1e9 times its
        typical size, or not finite), with the time reached.
    """
    t = np.ascontiguousarray(t, float)
    U = np.ascontiguousarray(np.atleast_2d(U), float).reshape(program.ninputs, t.size)
    x0 = np.ascontiguousarray(x0, float)
    atol = np.ascontiguousarray(np.broadcast_to(atol, x0.shape), float)
    prm = program.params if params is None else np.ascontiguousarray(params, float)
    X = np.empty((program.nstates, t.size))
    X[:, 0] = x0
    counts = (0, 0, 0, 0, 0)
    if np.any(~(np.abs(x0) <= 1e9 * atol / rtol)):  # beyond the divergence bound, or NaN
        status, k = _radau.DIVERGED, 0
    else:
        status, k, *counts = _radau.integrate(
            t,
            U,
            x0,
            float(rtol),
            atol,
            program.prog,
            program.feed,
            prm,
            program.n_y,
            program.n_u,
            X,
            int(max_steps),
            NEWTON_TOL,
        )
    if status != _radau.OK:
        t_stop = float(t[min(k, t.size - 1)])
        if status == _radau.DIVERGED:
            x = X[:, min(k, t.size - 1)]
            scales = atol / rtol
            worst = int(np.argmax(np.where(np.isfinite(x), np.abs(x) / scales, np.inf)))
            label = state_labels[worst] if state_labels is not None else str(worst)
            raise SimulationError(
                f"state {label!r} diverged (beyond 1e+09 times its typical size "
                f"{scales[worst]:g}, or not finite)",
                t_stop,
                name,
            )
        raise SimulationError(
            "Radau step size underflow (the equations may be discontinuous or not finite)",
            t_stop,
            name,
        )
    Y = np.empty((program.noutputs, t.size))
    _radau.outputs_on_grid(
        X, U, program.prog, program.feed, program.outs, prm, program.n_y, program.n_u, Y
    )
    stats = dict(zip(("steps", "rejected", "nfev", "njev", "nlu"), counts, strict=True))
    return FastResult(X, Y, stats)
