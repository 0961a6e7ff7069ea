"""Generalised mass M(theta) of the PCC tail and its derivatives.

Eq. (massmatrixequation) integrates J^T diag(m, m, I) J over the tail.  With
u = s theta the translational part of the integrand is

    |J_xy|^2 = L_T^2 (u^2 + 2 - 2 cos u - 2 u sin u) / theta^4
             = L_T^2 sum_{j>=2} a_j s^(2j) theta^(2j-4),
    a_j = 2 (-1)^(j+1) (1 - 2j) / (2j)!,

and the rotational part is I(s) s^2.  Because m(s) = 2 rho w L_T h(s) and
I(s) = m(s) (2 h(s))^2 / 12 are polynomials in s, the integral over s is exact
term by term, so M is a power series in theta^2 with closed-form
coefficients:

    M(theta) = sum_k c_k theta^(2k),
    c_k = L_T^2 a_(k+2) mu_(2k+4) + [k = 0] int_0^1 I(s) s^2 ds,
    mu_j = int_0^1 m(s) s^j ds.

The series is entire (no singularity at theta = 0 or anywhere), even in
theta, and converges factorially: 16 terms are exact to double precision for
|theta| <= pi.  M', M'' follow by differentiating term by term.  No
quadrature is done at run time.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import ArrayLike

from ..params import WingParams

__all__ = ["MassModel", "mass_series"]

#: Number of theta^2 terms kept: the first neglected term is below 1e-16 of
#: M for |theta| <= pi (and 1e-9 at 2 pi).
N_TERMS = 16


def _moments(h_poly, rho: float, w: float, L_T: float, j_max: int) -> np.ndarray:
    """mu_j = int_0^1 m(s) s^j ds for j = 0..j_max, kg (exact)."""
    h2, h1, h0 = h_poly
    scale = 2.0 * rho * w * L_T
    j = np.arange(j_max + 1, dtype=float)
    return scale * (h2 / (j + 3.0) + h1 / (j + 2.0) + h0 / (j + 1.0))


def _rotational(h_poly, rho: float, w: float, L_T: float) -> float:
    h = np.asarray(h_poly[::-1], dtype=float)  # ascending
    m = 2.0 * rho * w * L_T * h
    integrand = npoly.polymul(npoly.polymul(m, npoly.polymul(2.0 * h, 2.0 * h)), [0.0, 0.0, 1.0])
    antider = npoly.polyint(integrand)
    return float(npoly.polyval(1.0, antider)) / 12.0


def rotational_inertia(params: WingParams) -> float:
    """int_0^1 I(s) s^2 ds with I(s) = m(s)(2 h(s))^2/12, kg m^2 (Eq. inertiadistribution)."""
    return _rotational(tuple(params.h_poly), params.rho, params.w, params.L_T)


def mass_series(params: WingParams, n_terms: int = N_TERMS) -> np.ndarray:
    """Coefficients c_k of M(theta) = sum_k c_k theta^(2k), kg m^2 / rad^(2k).

    Parameters
    ----------
    params : WingParams
        Wing parameters.
    n_terms : int
        Number of coefficients (ascending powers of theta^2).

    Returns
    -------
    ndarray, shape (n_terms,)
    """
    geometry = (tuple(float(v) for v in params.h_poly), params.rho, params.w, params.L_T)
    return _series(geometry, int(n_terms)).copy()


@lru_cache(maxsize=64)
def _series(geometry: tuple, n_terms: int) -> np.ndarray:
    """:func:`mass_series` of a geometry (h_poly, rho, w, L_T: all it depends on), kept: a
    Monte Carlo varies the wing's stiffness and lift, not its shape, and computed the
    same series for every row (0.2 ms of a 3.8 ms row)."""
    h_poly, rho, w, L_T = geometry
    k = np.arange(n_terms)
    jj = k + 2
    a = np.array([2.0 * (-1.0) ** (j + 1) * (1.0 - 2.0 * j) / math.factorial(2 * j) for j in jj])
    mu = _moments(h_poly, rho, w, L_T, 2 * int(jj[-1]))
    c = L_T**2 * a * mu[2 * jj]
    c[0] += _rotational(h_poly, rho, w, L_T)
    c.flags.writeable = False
    return c


class MassModel:
    """M(theta), dM/dtheta and d2M/dtheta2 from the closed-form series.

    Parameters
    ----------
    params : WingParams
        Wing parameters; the coefficients are computed once here.
    n_terms : int
        Terms of the series in theta^2 (default exact to double precision for
        |theta| <= pi).

    Examples
    --------
    >>> from wingctl import WingParams
    >>> from wingctl.model.mass import MassModel
    >>> M, dM, d2M = MassModel(WingParams())(0.0)
    >>> print(f"{float(M):.4e} kg m^2")
    8.2036e-05 kg m^2
    """

    def __init__(self, params: WingParams, n_terms: int = N_TERMS) -> None:
        c = mass_series(params, n_terms)
        k = np.arange(n_terms, dtype=float)
        # Horner coefficients (highest power first) in z = theta^2
        self._c = c[::-1].copy()
        self._c1 = (k[1:] * c[1:])[::-1].copy()  # dM/dz
        self._c2 = (k[2:] * (k[2:] - 1.0) * c[2:])[::-1].copy()  # d2M/dz2
        self.coefficients = c

    def __call__(self, theta: ArrayLike):
        """Return (M, dM/dtheta, d2M/dtheta2) at theta (rad), in kg m^2 per rad^n."""
        th = np.asarray(theta, dtype=float)
        z = th * th
        M = np.polyval(self._c, z)
        Mz = np.polyval(self._c1, z)
        Mzz = np.polyval(self._c2, z)
        return M, 2.0 * th * Mz, 2.0 * Mz + 4.0 * z * Mzz

    def scalar(self, theta: float) -> tuple[float, float, float]:
        """Like ``__call__`` for one float, without array overhead (ODE inner loop)."""
        z = theta * theta
        M = Mz = Mzz = 0.0
        for ci in self._c:
            M = M * z + ci
        for ci in self._c1:
            Mz = Mz * z + ci
        for ci in self._c2:
            Mzz = Mzz * z + ci
        return M, 2.0 * theta * Mz, 2.0 * Mz + 4.0 * z * Mzz
