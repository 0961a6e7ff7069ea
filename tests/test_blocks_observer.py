import casadi as ca
import control as ct
import numpy as np
import pytest

import wingctl
from wingctl.model.dynamics import acceleration, wing_constants
from wingctl.observers.covariance import (
    DEFAULT_P0,
    covariance_from_states,
    covariance_to_states,
)
from wingctl.observers.ekf import FALLBACK_COVARIANCE_SCALE, steady_covariance


def _linear(obs, z, P):
    """(f, h, A, C) of the observer's extended model, from its own definition."""
    info = obs.model.info
    f, h, A, C = info["linear"](z, [P], info["process"].plant.param_values, info["leak_rate"])
    return (np.array(v, dtype=float) for v in (f, h, A, C))


def _f_extended(params, x, P):
    return np.array([x[1], acceleration(x[0], x[1], P, x[2], wing_constants(params)), 0.0])


@pytest.mark.parametrize(
    "x, P", [((0.47, 0.0, 0.0), 53582.0), ((0.3, 1.5, 0.2), 1e4), ((0.6, -3.0, -0.1), 7.5e4)]
)
def test_ad_system_matrix_equals_finite_differences(params, x, P):
    _, _, A, C = _linear(wingctl.observer(params), x, P)
    h = 1e-6
    fd = np.column_stack(
        [
            (
                _f_extended(params, np.add(x, h * e), P)
                - _f_extended(params, np.subtract(x, h * e), P)
            )
            / (2 * h)
            for e in np.eye(3)
        ]
    )
    np.testing.assert_allclose(A, fd, rtol=1e-6, atol=1e-6)
    np.testing.assert_array_equal(C, [[1.0, 0.0, 0.0]])


def test_covariance_derivative_is_the_riccati_equation(params):
    obs = wingctl.observer(params, Q=[[1e-2, 1e-3, 0], [1e-3, 2e-2, 0], [0, 0, 1.0]])
    Q, R = obs.model.info["Q"], obs.model.info["R"]
    rng = np.random.default_rng(3)
    L = rng.normal(size=(3, 3)) * 0.1
    S = L @ L.T + 1e-3 * np.eye(3)
    x = np.r_[0.45, 0.2, 0.05, covariance_to_states(S)]
    y, P = 0.46, 4e4
    d = np.asarray(obs.dynamics(0, x, [y, P]))
    f, _, A, C = _linear(obs, [0.45, 0.2, 0.05], P)
    Sdot = A @ S + S @ A.T + Q - S @ C.T @ C @ S / R
    np.testing.assert_allclose(covariance_from_states(d[3:]), Sdot, rtol=1e-12, atol=1e-12)
    K = S @ C.T / R
    np.testing.assert_allclose(d[:3], f.ravel() + K.ravel() * (y - 0.45), rtol=1e-12)


def test_dropped_sample_predicts_without_correcting(params):
    obs = wingctl.observer(params)
    x = np.r_[0.45, 0.0, 0.05, covariance_to_states(DEFAULT_P0)]
    d = np.asarray(obs.dynamics(0, x, [np.nan, 4e4]))
    assert np.all(np.isfinite(d))
    _, _, A, _ = _linear(obs, [0.45, 0.0, 0.05], 4e4)
    Q = obs.model.info["Q"]
    np.testing.assert_allclose(
        covariance_from_states(d[3:]), A @ DEFAULT_P0 + DEFAULT_P0 @ A.T + Q, rtol=1e-12
    )
    assert d[2] == 0.0


def test_second_derivatives_come_from_the_same_definition(params):
    # the covariance rows' Jacobian needs second derivatives of the wing model: AD of the
    # one definition gives them exactly; check against central differences of dynamics()
    obs = wingctl.observer(params)
    x0 = np.r_[0.45, 0.3, 0.05, covariance_to_states(DEFAULT_P0)]
    u0 = np.array([0.46, 4e4])
    bm = obs.model
    J = ca.Function("J", [bm.x, bm.u, bm.m, bm.p], [ca.jacobian(bm.dx, bm.x)])
    A = np.array(J(x0, u0, [1.0], bm.param_values))
    h = 2.0**-20
    fd = np.column_stack(
        [
            (
                np.asarray(obs.dynamics(0, x0 + h * e, u0))
                - np.asarray(obs.dynamics(0, x0 - h * e, u0))
            )
            / (2 * h)
            for e in np.eye(9)
        ]
    )
    np.testing.assert_allclose(A, fd, rtol=1e-6, atol=1e-6 * np.abs(A).max())


@pytest.mark.parametrize("wing", [wingctl.WingParams(), wingctl.WingParams(E_w=2e5, d=0.2)])
def test_steady_gain_is_sqrt_q_over_r_and_matches_lqe(wing):
    tp = wingctl.trim(0.2, 0.03, wing)
    S = steady_covariance(wing, tp.theta, tp.P, 0.03)
    assert S[0, 2] / wing.R == pytest.approx(np.sqrt(wing.Q_diag[2] / wing.R), rel=1e-9)
    _, _, A, _ = _linear(wingctl.observer(wing), [tp.theta, 0.0, 0.03], tp.P)
    L, _, E = ct.lqe(A, np.eye(3), [[1.0, 0, 0]], wing.Q, wing.R)
    np.testing.assert_allclose(L.ravel(), S[:, 0] / wing.R, rtol=1e-6)
    assert np.all(E.real < 0)


@pytest.mark.parametrize(
    "kw, fragment",
    [
        (dict(R=0.0), "R = 0.0"),
        (dict(R=-1e-6), "R = -1e-06"),
        (dict(Q=[[1, 2, 0], [0, 1, 0], [0, 0, 1]]), "symmetric"),
        (dict(Q=[-1.0, 1.0, 1.0]), "positive semi-definite"),
        (dict(Q=np.ones((2, 2))), "3x3"),
        (dict(P0=[1.0, 0.0, 1.0]), "positive definite"),
        (dict(Q=[np.nan, 1, 1]), "finite"),
    ],
)
def test_bad_tuning_is_refused(kw, fragment):
    with pytest.raises(ValueError, match=fragment):
        wingctl.observer(**kw)


def test_covariance_state_round_trip():
    S = np.array([[1.0, 2, 3], [2, 4, 5], [3, 5, 6]])
    np.testing.assert_array_equal(covariance_from_states(covariance_to_states(S)), S)
    S5 = np.arange(25.0).reshape(5, 5)
    S5 = S5 + S5.T
    np.testing.assert_array_equal(covariance_from_states(covariance_to_states(S5)), S5)


def test_observer_alone_converges_on_a_constant_alpha(params):
    # the observer block simulated on its own, fed by the true equilibrium curvature
    obs = wingctl.observer(params)
    th = float(wingctl.equilibrium_theta(4e4, 0.15, params))
    t = np.linspace(0, 5, 501)
    r = wingctl.simulate(obs, t, {"theta_meas": th, "P": 4e4}, {"theta_hat": th})
    assert r.outputs[2, -1] == pytest.approx(0.15, abs=1e-5)
    assert acceleration(th, 0.0, 4e4, 0.15, wing_constants(params)) == pytest.approx(0.0, abs=1e-9)


def test_covariance_scales_make_the_steady_covariance_a_correlation_matrix():
    # Sigma_ij in units of sqrt(S_ii S_jj), S the steady covariance of the wing at rest
    # (P = 0, alpha = 0): S becomes a correlation matrix (unit diagonal, |entries| <= 1
    # by Cauchy-Schwarz), whatever the states' units
    p = wingctl.WingParams()
    obs = wingctl.observer(p)
    scale = dict(zip(obs.model.state_names, obs.model.scales, strict=True))
    S = steady_covariance(p, float(wingctl.equilibrium_theta(0.0, 0.0, p)), 0.0, 0.0)
    C = np.array(
        [[S[i, j] / scale[f"Sigma_{min(i, j)}{max(i, j)}"] for j in range(3)] for i in range(3)]
    )
    np.testing.assert_allclose(np.diag(C), 1.0, rtol=1e-9)
    assert np.all(np.abs(C) <= 1.0)
    assert np.linalg.eigvalsh(C).min() > 0.0
    # the steady covariance hardly depends on the operating point: at the paper's trim
    # its standard deviations are within 5 % of the reference's
    tp = wingctl.trim(0.2, 0.0, p)
    S1 = steady_covariance(p, tp.theta, tp.P, 0.0)
    np.testing.assert_allclose(np.sqrt(np.diag(S1) / np.diag(S)), 1.0, atol=0.05)
    # an observer of seven states (the wing in water) scales its covariance alike
    big = wingctl.observer(p, hydro="unsteady").model
    sc = dict(zip(big.state_names, big.scales, strict=True))
    n = big.info["process"].size
    for i in range(n):
        for j in range(i, n):
            assert sc[f"Sigma_{i}{j}"] ** 2 == pytest.approx(
                sc[f"Sigma_{i}{i}"] * sc[f"Sigma_{j}{j}"], rel=1e-12
            )
            assert 0.0 < sc[f"Sigma_{i}{j}"] < np.inf


def test_covariance_scales_fall_back_without_a_steady_covariance():
    # Q = 0 unfloored: the CARE's solution is 0, no scale can come from it
    obs = wingctl.observer(Q=np.zeros(3), q_floor=0.0)
    sc = obs.model.scales[3:]
    np.testing.assert_array_equal(sc, FALLBACK_COVARIANCE_SCALE)
    # floored, the scales follow the (small) steady covariance
    with pytest.warns(wingctl.errors.CovarianceWarning):
        floored = wingctl.observer(Q=np.zeros(3))
    assert 1e-8 < floored.model.scales[3] < 1e-6


def test_the_smallest_covariance_eigenvalue_is_computed_when_first_read(params):
    """A run whose covariance an elimination certifies positive definite at every sample
    keeps the smallest eigenvalue unread; read, it is the exact one (LAPACK's, at its
    sample), also after a pickle round trip."""
    import pickle
    import warnings

    from wingctl.blocks.signals import LazyMapping
    from wingctl.observers.covariance import smallest_covariance_eigenvalue

    loop = wingctl.closed_loop(params)
    t = np.linspace(0.0, 4.0, 401)
    alpha = np.where(t < 1.0, 0.0, 0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a healthy run: no warning of any kind
        r = wingctl.simulate(loop, t, {"F_ref": params.F_ref, "alpha": alpha}, "trim")
    (f,) = [f for f in r.findings if "min_covariance_eigenvalue" in f.data]
    assert isinstance(f.data, LazyMapping) and not f.data._got  # not computed yet
    labels = list(loop.state_labels)
    names = [k for k in labels if k.startswith("observer_Sigma_")]
    s = np.stack([r.states[labels.index(k)] for k in names], axis=1)
    value, k = smallest_covariance_eigenvalue(s)
    copy = pickle.loads(pickle.dumps(r))
    assert r.min_covariance_eigenvalue == value > 0.0
    assert f.data["min_covariance_eigenvalue"] == (value, float(t[k]))
    assert copy.min_covariance_eigenvalue == value
