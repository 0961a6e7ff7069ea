"""Frequency responses and bandwidths of SISO state-space systems, vectorised.

:func:`frequency_response` evaluates ``C (jw I - A)^-1 B + D`` in modal form
(one eigen-decomposition, then sums), so a sweep over hundreds of
frequencies, or a root search on the gain, costs microseconds per point.
:func:`bandwidth` has the definition of ``ct.bandwidth``; the tests check
it against ``ct.bandwidth``.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
from scipy.optimize import brentq

__all__ = ["OMEGA", "bandwidth", "dc_gain", "frequency_response"]

#: Frequency grid used to bracket crossings, rad/s (the loop's poles span
#: 1 to 1300 rad/s; two decades beyond on each side).
OMEGA = np.logspace(-3, 5, 801)


class _Response:
    """Vectorised SISO frequency response, evaluated in modal form.

    ``G(jw) = D + sum_i r_i / (jw - lambda_i)`` with the residues ``r_i``
    from one eigen-decomposition, so each evaluation is a sum, not a linear
    solve per frequency.  When the eigenvectors are ill-conditioned (nearly
    repeated poles) it falls back to solving ``(jw I - A) x = B``.
    """

    def __init__(self, sys: ct.StateSpace) -> None:
        A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        if B.shape[1] != 1 or C.shape[0] != 1:
            raise ValueError(f"a SISO system is needed, got {C.shape[0]}x{B.shape[1]}")
        self.A, self.B, self.C, self.d = A, B, C, complex(D[0, 0])
        self.modal = False
        if A.shape[0]:
            lam, V = np.linalg.eig(A)
            if np.linalg.cond(V) < 1e8:
                self.lam = lam
                self.r = (C @ V)[0] * np.linalg.solve(V, B)[:, 0]
                self.modal = True

    def __call__(self, omega) -> np.ndarray:
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        n = self.A.shape[0]
        if n == 0:
            return np.full(w.shape, self.d)
        if self.modal:
            z = 1j * w[:, None] - self.lam
            if z.all():  # off the poles: no division by zero to silence (errstate costs)
                return self.d + (self.r / z).sum(axis=1)
            with np.errstate(divide="ignore", invalid="ignore"):
                return self.d + (self.r / z).sum(axis=1)
        M = 1j * w[:, None, None] * np.eye(n) - self.A
        X = np.linalg.solve(M, np.broadcast_to(self.B, (w.size, n, 1)))
        return (self.C @ X)[:, 0, 0] + self.d


def frequency_response(sys: ct.StateSpace, omega) -> np.ndarray:
    """SISO frequency response ``C (j w I - A)^-1 B + D`` at each omega (rad/s), complex.

    Parameters
    ----------
    sys : control.StateSpace
        SISO system.
    omega : array_like
        Frequencies, rad/s.

    Returns
    -------
    ndarray of complex
        One value per frequency (inf at a pole on the imaginary axis).
    """
    return _Response(sys)(omega)


def _first_crossing(f, level: float, omega: np.ndarray, rising: bool) -> float:
    """First omega where f (vectorised, real) crosses ``level``; inf if never."""
    v = f(omega) - level
    bad = v > 0 if rising else v < 0
    idx = np.flatnonzero(bad)
    if idx.size == 0:
        return math.inf
    i = int(idx[0])
    if i == 0:
        return float(omega[0])
    lo, hi = math.log(omega[i - 1]), math.log(omega[i])
    g = lambda lw: float(f(np.array([math.exp(lw)]))[0]) - level  # noqa: E731
    return math.exp(brentq(g, lo, hi, xtol=1e-12, rtol=1e-12))


def bandwidth(sys: ct.StateSpace, dbdrop: float = -3.0) -> float:
    """First frequency at which the gain is ``dbdrop`` dB below the DC gain, rad/s.

    The definition of ``ct.bandwidth`` (nan for an infinite DC gain, inf if
    the gain never drops that far), evaluated on a vectorised frequency
    response so that an envelope sweep stays fast.

    Parameters
    ----------
    sys : control.StateSpace
        SISO system.
    dbdrop : float
        Negative, dB.

    Returns
    -------
    float
        rad/s.
    """
    if not (np.isscalar(dbdrop) and dbdrop < 0):
        raise ValueError(f"dbdrop = {dbdrop!r} dB must be a negative number")
    G = _Response(sys)
    dc = abs(complex(G([0.0])[0]))
    if not math.isfinite(dc):
        return math.nan
    level = dc * 10 ** (dbdrop / 20)
    return _first_crossing(lambda w: np.abs(G(w)), level, OMEGA, False)


def dc_gain(sys: ct.StateSpace) -> float:
    """|G(0)| of a SISO system; inf when it has a pole at the origin."""
    return float(abs(complex(_Response(sys)([0.0])[0])))
