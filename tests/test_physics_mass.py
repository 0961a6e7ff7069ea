import math

import numpy as np
import pytest
from scipy.integrate import quad

from wingctl.model.geometry import half_thickness, jacobian
from wingctl.model.mass import MassModel


def _m_I(s, params):
    h = half_thickness(s, params)
    m = 2 * params.rho * params.w * params.L_T * h
    return m, m * (2 * h) ** 2 / 12


def _mass_by_quadrature(theta, params):
    """Eq. (massmatrixequation) by adaptive quadrature of J^T diag(m, m, I) J."""

    def integrand(s):
        Jx, Jy, Ja = jacobian(s, theta, params)
        m, inertia = _m_I(s, params)
        return float(m * (Jx**2 + Jy**2) + inertia * Ja**2)

    return quad(integrand, 0.0, 1.0, epsabs=0.0, epsrel=1e-13, limit=200)[0]


def _g_derivatives(u):
    """g(u) = (u^2 + 2 - 2cos u - 2u sin u)/u^4 and g', g'' (independent of mass.py).

    Closed form for |u| >= 0.5; below, the Taylor series of g built here from
    the series of cos and sin with 30 terms.
    """
    if abs(u) >= 0.5:
        n = u * u + 2 - 2 * math.cos(u) - 2 * u * math.sin(u)
        dn = 2 * u + 2 * math.sin(u) - 2 * math.sin(u) - 2 * u * math.cos(u)
        d2n = 2 - 2 * math.cos(u) + 2 * u * math.sin(u)
        g = n / u**4
        dg = dn / u**4 - 4 * n / u**5
        d2g = d2n / u**4 - 8 * dn / u**5 + 20 * n / u**6
        return g, dg, d2g
    coeffs = {}
    for j in range(2, 32):
        c_cos = -2 * (-1) ** j / math.factorial(2 * j)  # from 2 - 2 cos u
        c_sin = -2 * (-1) ** (j - 1) / math.factorial(2 * j - 1)  # from -2 u sin u
        coeffs[2 * j - 4] = c_cos + c_sin
    g = sum(c * u**p for p, c in coeffs.items())
    dg = sum(p * c * u ** (p - 1) for p, c in coeffs.items() if p >= 1)
    d2g = sum(p * (p - 1) * c * u ** (p - 2) for p, c in coeffs.items() if p >= 2)
    return g, dg, d2g


def _derivs_by_quadrature(theta, params):
    # |J_xy|^2 = L^2 s^4 g(s theta): d/dtheta = L^2 s^5 g', d2/dtheta2 = L^2 s^6 g''
    L2 = params.L_T**2

    def d1(s):
        return float(_m_I(s, params)[0] * L2 * s**5 * _g_derivatives(s * theta)[1])

    def d2(s):
        return float(_m_I(s, params)[0] * L2 * s**6 * _g_derivatives(s * theta)[2])

    kw = dict(
        epsabs=0.0,
        epsrel=1e-13,
        limit=200,
        points=[0.5 / abs(theta)] if abs(theta) > 0.5 else None,
    )
    return quad(d1, 0, 1, **kw)[0], quad(d2, 0, 1, **kw)[0]


THETAS = np.r_[np.linspace(-1.5, 1.5, 13), -1e-6, 1e-6, 0.0]


@pytest.mark.parametrize("theta", THETAS)
def test_mass_equals_independent_quadrature(params, theta):
    M, dM, d2M = MassModel(params)(theta)
    assert M == pytest.approx(_mass_by_quadrature(theta, params), rel=1e-10)
    dM_ref, d2M_ref = _derivs_by_quadrature(theta, params)
    # dM is odd and vanishes at 0: compare on the scale of M''·|theta| as well
    assert dM == pytest.approx(dM_ref, rel=1e-10, abs=1e-10 * abs(d2M_ref) * abs(theta))
    assert d2M == pytest.approx(d2M_ref, rel=1e-10)


def test_mass_smooth_through_zero(params):
    mm = MassModel(params)
    th = np.linspace(-0.05, 0.05, 101)
    M, dM, d2M = mm(th)
    # second differences of M equal d2M across 0 (no kink): truncation
    # h^2 M(4)/12 ~ 1e-12 relative, rounding 1e-16 M / h^2 ~ 1e-10 relative
    h = th[1] - th[0]
    np.testing.assert_allclose(np.diff(M, 2) / h**2, d2M[1:-1], rtol=1e-6)
    assert np.all(np.isfinite(M)) and dM[50] == 0.0


def test_derivatives_consistent_with_finite_differences(params):
    mm = MassModel(params)
    h = 1e-5
    for theta in (-1.2, -0.3, 0.02, 0.7, 1.4):
        _M, dM, d2M = mm(theta)
        assert dM == pytest.approx((mm(theta + h)[0] - mm(theta - h)[0]) / (2 * h), rel=1e-6)
        assert d2M == pytest.approx((mm(theta + h)[1] - mm(theta - h)[1]) / (2 * h), rel=1e-6)


def test_scalar_path_equals_array_path(params):
    mm = MassModel(params)
    for theta in (-0.9, 0.0, 0.47):
        np.testing.assert_allclose(mm.scalar(theta), mm(theta), rtol=1e-14)


def test_mass_is_positive_and_even(params):
    mm = MassModel(params)
    th = np.linspace(-3, 3, 301)
    M, dM, _ = mm(th)
    assert np.all(M > 0)
    np.testing.assert_allclose(M, M[::-1], rtol=1e-13)
    np.testing.assert_allclose(dM, -dM[::-1], atol=1e-18)


def test_series_is_kept_per_geometry_and_follows_every_geometry_change(params):
    # the series is memoised on the fields it reads (h_poly, rho, w, L_T): a wing that
    # differs in anything else shares it, a wing that differs in any of them does not
    from wingctl.model.mass import mass_series

    base = mass_series(params)
    base[0] = -1.0  # a caller's copy: the kept series is not touched
    assert mass_series(params)[0] > 0.0
    stiffer = params.replace(E_w=2.0 * params.E_w)
    np.testing.assert_array_equal(mass_series(stiffer), mass_series(params))
    for field, factor in (("rho", 1.1), ("w", 0.9), ("L_T", 1.05)):
        other = params.replace(**{field: factor * getattr(params, field)})
        M_other = MassModel(other)(0.3)[0]
        assert M_other == pytest.approx(_mass_by_quadrature(0.3, other), rel=1e-10)
        assert not np.allclose(mass_series(other), mass_series(params), rtol=1e-6)
    h2, h1, h0 = params.h_poly
    thicker = params.replace(h_poly=(h2, h1, 1.1 * h0))
    assert MassModel(thicker)(0.3)[0] == pytest.approx(
        _mass_by_quadrature(0.3, thicker), rel=1e-10
    )
