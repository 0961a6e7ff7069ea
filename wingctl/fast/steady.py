"""Steady states of a compiled loop by Newton's method.

Used where no closed-form trim exists, e.g. a loop whose observer and
controller believe in another wing than the plant (:mod:`wingctl.montecarlo`):
the estimate is then biased at rest and the steady state couples all 13
states.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import OperatingPointError
from ._loop import rhs
from ._radau import _lu, _lu_solve
from .program import Program

__all__ = ["jacobian", "steady_state"]


@nb.njit(cache=True)
def _norm(f, scales):
    s = 0.0
    for i in range(f.shape[0]):
        r = f[i] / scales[i]
        s += r * r
    return math.sqrt(s)


@nb.njit(cache=True)
def _newton_nb(x, u, prog, feed, prm, n_y, n_u, scales, max_iter):
    """Damped Newton on the compiled right-hand side; returns (converged, x, |f|)."""
    n = x.shape[0]
    yw = np.empty(n_y)
    uw = np.empty(n_u)
    f = np.empty(n)
    fp = np.empty(n)
    fn = np.empty(n)
    xp = np.empty(n)
    xn = np.empty(n)
    J = np.empty((n, n))
    piv = np.empty(n, np.int64)
    dx = np.empty(n)
    x = x.copy()
    rhs(x, u, prog, feed, prm, yw, uw, f)
    norm0 = _norm(f, scales)
    for _ in range(max_iter):
        if norm0 == 0.0:
            return True, x, norm0
        for j in range(n):
            h = 1e-7 * max(abs(x[j]), scales[j])
            for i in range(n):
                xp[i] = x[i]
            xp[j] += h
            rhs(xp, u, prog, feed, prm, yw, uw, fp)
            for i in range(n):
                J[i, j] = (fp[i] - f[i]) / h
        if not _lu(J, piv):
            return False, x, norm0
        for i in range(n):
            dx[i] = -f[i]
        _lu_solve(J, piv, dx)
        step = 1.0
        norm1 = norm0
        while True:
            for i in range(n):
                xn[i] = x[i] + step * dx[i]
            rhs(xn, u, prog, feed, prm, yw, uw, fn)
            norm1 = _norm(fn, scales)
            if norm1 == norm1 and norm1 < norm0 * (1.0 - 1e-4 * step):
                break
            step *= 0.5
            if step < 1e-4:
                break
        small = True
        for i in range(n):
            if abs(step * dx[i]) >= 1e-10 * scales[i]:
                small = False
        if small:
            return True, x, norm0
        if step < 1e-4:
            return False, x, norm0  # no descent: not near a root
        for i in range(n):
            x[i] = xn[i]
            f[i] = fn[i]
        norm0 = norm1
    return False, x, norm0


def _newton(program: Program, u, guess, scales, params, max_iter: int) -> np.ndarray:
    ok, x, res = _newton_nb(
        np.ascontiguousarray(guess, float),
        np.ascontiguousarray(u, float),
        program.prog,
        program.feed,
        program.params if params is None else np.ascontiguousarray(params, float),
        program.n_y,
        program.n_u,
        np.ascontiguousarray(scales, float),
        max_iter,
    )
    if not ok or not np.all(np.isfinite(x)):
        raise OperatingPointError(
            f"no steady state found near the guess (Newton did not converge; |f| = {res:.3g} "
            "in typical units)",
            float(res),
        )
    return x


def jacobian(program: Program, x, u, scales, params: np.ndarray | None = None) -> np.ndarray:
    """df/dx of the compiled loop at (x, u) by forward differences (relative step 1e-7)."""
    x = np.asarray(x, dtype=float)
    f0 = program.rhs(x, u, params)
    J = np.empty((x.size, x.size))
    for j in range(x.size):
        h = 1e-7 * max(abs(x[j]), scales[j])
        xp = x.copy()
        xp[j] += h
        J[:, j] = (program.rhs(xp, u, params) - f0) / h
    return J


def steady_state(
    program: Program,
    u,
    guess,
    scales,
    params: np.ndarray | None = None,
    max_iter: int = 40,
    settle: float = 200.0,
) -> np.ndarray:
    """The state x with f(x, u) = 0 near ``guess``, or that the loop settles to from it.

    Damped Newton from ``guess`` first; if it fails, the loop is integrated
    with the constant inputs for ``settle`` seconds from ``guess`` (loosely:
    rtol 1e-4, Newton polishes) and Newton resumes from the state it reached.

    Parameters
    ----------
    program : Program
        The compiled loop.
    u : array_like (ninputs,)
        Constant inputs.
    guess : array_like (nstates,)
        Starting point (e.g. the nominal loop's trim).
    scales : array_like (nstates,)
        Typical size of each state (:func:`wingctl.simulate.state_scales`):
        convergence is a Newton step below 1e-12 scale in every state.
    params : ndarray, optional
        Parameters replacing ``program.params``.
    max_iter : int
        Newton iterations allowed (each attempt).
    settle : float
        Settling time, s, of the fallback (0: no fallback).

    Returns
    -------
    ndarray (nstates,)

    Raises
    ------
    OperatingPointError
        If neither attempt converges (e.g. the loop oscillates in a limit
        cycle: it has no steady state it can rest at).
    """
    try:
        return _newton(program, u, guess, scales, params, 8)
    except OperatingPointError:
        if not settle > 0:
            raise
    from . import integrate

    t = np.linspace(0.0, settle, 21)
    U = np.repeat(np.asarray(u, dtype=float).reshape(-1, 1), t.size, axis=1)
    res = integrate(program, t, U, np.asarray(guess, float), 1e-4, 1e-4 * scales, params)
    return _newton(program, u, res.states[:, -1], scales, params, max_iter)
