"""The sampled loop: timing checks, the controller step, the simulation, the linearisation."""

import math

import numpy as np
import pytest

import wingctl
from wingctl.errors import ParameterError
from wingctl.sampled import (
    SampledAnalyser,
    Sampling,
    check_sampling,
    controller_step,
    min_sample_rate,
    simulate_sampled,
)
from wingctl.sampled.linear import _close_all


@pytest.fixture(scope="module")
def an100():
    """The paper's design at 100 Hz with 25 ms latency: 2.5 periods, a split hold."""
    return SampledAnalyser(None, Sampling(100.0, 0.025), check_rate=False)


# -- timing --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("rate", "latency", "what"),
    [
        (0.0, 0.0, "sample rate"),
        (-5.0, 0.0, "sample rate"),
        (math.nan, 0.0, "sample rate"),
        (100.0, -1e-3, "latency"),
        (100.0, math.inf, "latency"),
        (True, 0.0, "sample rate"),
    ],
)
def test_bad_sampling_names_the_quantity(rate, latency, what):
    with pytest.raises(ParameterError, match=what):
        Sampling(rate, latency)


def test_latency_splits_into_whole_samples_and_a_fraction():
    s = Sampling(100.0, 0.025)
    assert (s.whole_samples, s.queue_length) == (2, 3)
    assert s.fraction == pytest.approx(0.5, abs=1e-12)
    # a whole number of periods has no fraction and no extra held command
    s = Sampling(100.0, 0.02)
    assert (s.whole_samples, s.fraction, s.queue_length) == (2, 0.0, 2)


def test_a_rate_below_the_loops_crossover_is_refused(params):
    f_min = min_sample_rate(params)
    # the fastest gain crossover is the pressure sensor's, 22.17 rad/s (N-notes): f = w / pi
    assert 5.0 < f_min < 10.0
    check_sampling(Sampling(1.01 * f_min), params)
    with pytest.raises(ParameterError, match=r"sample rate = .* valid range \["):
        check_sampling(Sampling(0.99 * f_min), params)


# -- the controller step -------------------------------------------------------------------
def test_step_at_rest_is_a_fixed_point_and_holds_the_pressure(params):
    c = controller_step(params, Sampling(100.0))
    tp = wingctl.trim(params.F_ref, 0.0, params)
    x0 = c.x0(tp.theta, tp.P)
    x1, P_cmd, a_hat = (np.asarray(v, float).ravel() for v in c.step(x0, tp.theta, tp.P, 0.2))
    assert np.max(np.abs(x1 - x0) / np.maximum(np.abs(x0), 1e-6)) < 1e-9
    assert P_cmd[0] == pytest.approx(tp.P, rel=1e-9)
    assert abs(a_hat[0]) < 1e-12
    # the prior covariance is positive definite at the sampled Riccati fixed point
    S = wingctl.observers.covariance.covariance_from_states(x0[3:9])
    assert np.linalg.eigvalsh(S).min() > 0


def test_a_dropped_sample_skips_the_update_without_nan(params):
    c = controller_step(params, Sampling(100.0))
    tp = wingctl.trim(params.F_ref, 0.0, params)
    x0 = c.x0(tp.theta, tp.P)
    x0[0] += 0.01  # a prior the measurement would correct
    got = [np.asarray(v, float).ravel() for v in c.step(x0, math.nan, tp.P, 0.2)]
    meas = [np.asarray(v, float).ravel() for v in c.step(x0, tp.theta, tp.P, 0.2)]
    assert all(np.all(np.isfinite(v)) for v in got)
    # without the update alpha_hat keeps its prior (random walk) and Sigma grows by the
    # prediction only: its trace exceeds the updated one
    assert got[2][0] == x0[2]
    assert np.trace(_cov(got[0])) > np.trace(_cov(meas[0]))


def _cov(x):
    return wingctl.observers.covariance.covariance_from_states(x[3:9])


def test_tuning_changes_without_a_rebuild(params):
    c = controller_step(params, Sampling(100.0))
    p = c.params_with(kp=2.5e5, R=4e-6)
    a = c.p_slices["pi"][0]
    assert p[a] == 2.5e5 and p[c.p_slices["R"][0]] == 4e-6
    with pytest.raises(ParameterError, match="R"):
        c.params_with(R=-1.0)


# -- simulation -----------------------------------------------------------------------------
def test_sampled_run_starts_and_stays_at_its_own_trim(an100):
    t = np.linspace(0.0, 2.0, 201)
    r = simulate_sampled(None, an100.sampling, t, 0.0, loop=an100.loop, check_rate=False)
    X = r.states
    dev = np.abs(X - X[:, :1]) / an100.loop.scales()[:, None]
    assert dev.max() < 1e-9
    assert r.signal("F_l")[-1] == pytest.approx(0.2, abs=1e-9)


def test_sampled_run_at_1khz_follows_the_continuous_loop(params):
    """A lift step: the 1 kHz loop differs from the continuous one by O(T) (hold T/2 = 0.5 ms,
    the discrete filter); measured 0.25 mN on the 50 mN step, bounded at 1 mN (2 %)."""
    t = np.linspace(0.0, 4.0, 401)
    F = np.where(t >= 0.5, 0.25, 0.2)
    r = simulate_sampled(params, Sampling(1000.0), t, 0.0, F)
    rc = wingctl.simulate(wingctl.closed_loop(params), t, {"F_ref": F, "alpha": 0.0}, "trim")
    Fc = np.interp(r.time, t, rc.signal("F_l"))
    Fs = r.signal("F_l")
    assert np.max(np.abs(Fs - Fc)) < 1e-3
    assert Fs[-1] == pytest.approx(0.25, abs=1e-4)


def test_linearisation_predicts_a_small_nonlinear_transient(an100):
    """A 100 Pa kick of the integral at 25 ms latency: the discrete linear loop (exact ZOH,
    split hold, AD step Jacobian) gives the pressure transient to 1 % of its peak (second
    order: 100 Pa on 5e4 Pa)."""
    lp = an100.loop
    X = an100.fixed_point(0.2, 0.0)
    G = an100.torn(0.2, 0.0)
    A = _close_all(G)
    labels = G.state_labels
    S = lp.scales()
    keep = [lp.state_labels.index(s) for s in labels]
    i_int = labels.index("controller_P_i")
    d = np.zeros(len(labels))
    d[i_int] = 100.0 / S[keep[i_int]]
    X0 = X.copy()
    X0[keep[i_int]] += 100.0
    n = 300
    t = np.arange(n + 1) * lp.sampling.period_s
    r = simulate_sampled(None, lp.sampling, t, 0.0, loop=lp, x0=X0, check_rate=False)
    P_nl = r.signal("P") - X[0]
    P_lin = np.empty(n + 1)
    for k in range(n + 1):
        P_lin[k] = d[0] * S[0]
        d = A @ d
    assert np.max(np.abs(P_nl - P_lin)) < 0.01 * np.max(np.abs(P_lin))


# -- the discrete margins --------------------------------------------------------------------
def test_latency_shifts_the_pressure_command_delay_margin_by_itself(an100):
    """Whole periods of latency are a pure delay at the P_cmd break: the delay margin drops by
    exactly L (to the root finder's 1e-6 s).  A fraction phi of a period also changes the
    sampled plant (the split hold sees the fast wing modes, 610 rad/s, next to the 628 rad/s
    sampling frequency): measured 1.04 ms at phi = 0.5, so within T/8; and the fraction's
    effect repeats with every whole period added."""
    dm = {}
    for L in (0.0, 0.005, 0.02):
        an = SampledAnalyser(None, Sampling(100.0, L), check_rate=False)
        dm[L] = an.margins(breaks=("P_cmd",))["P_cmd"].delay_margin_s
    dm[0.025] = an100.margins(breaks=("P_cmd",))["P_cmd"].delay_margin_s
    assert dm[0.02] == pytest.approx(dm[0.0] - 0.02, abs=1e-6)
    assert dm[0.025] == pytest.approx(dm[0.005] - 0.02, abs=1e-6)
    assert abs(dm[0.005] - (dm[0.0] - 0.005)) < 0.01 / 8


def test_margins_approach_the_continuous_ones_as_the_rate_grows(params):
    """The e-skin loop L(e^{jwT}) at its crossover tends to the continuous L(jw) with error
    O(T): halving T about halves it (ratio in [1.6, 2.4])."""
    from wingctl.analysis import Analyser
    from wingctl.analysis.point import loop_transfer

    Lc = loop_transfer(Analyser(params).analyse().torn, "theta_meas")
    w = 3.68  # rad/s, the continuous crossover
    ref = complex(Lc(1j * w))
    errs = []
    for f in (250.0, 500.0, 1000.0):
        an = SampledAnalyser(params, Sampling(f), check_rate=False)
        Ld = an.loop_transfer("theta_meas")
        errs.append(abs(complex(Ld(np.exp(1j * w / f))) - ref))
    assert errs[0] / errs[1] == pytest.approx(2.0, abs=0.4)
    assert errs[1] / errs[2] == pytest.approx(2.0, abs=0.4)
    assert errs[2] < 0.02 * abs(ref)


def test_static_divergence_limit_is_the_continuous_one(an100, params):
    """The lower end of the e-skin gain range is static (1/(1 + a_alpha F_theta/F_alpha)):
    sampling and latency cannot move it."""
    m = an100.margins(breaks=("theta_meas",))["theta_meas"]
    assert m.dt == 0.01
    assert m.gain_range[0] == pytest.approx(0.950547, abs=1e-5)


def test_noisy_run_with_a_dropout_keeps_the_covariance_positive_definite(an100):
    """e-skin noise at the filter's own R_d = R f_s (0.01 rad at 100 Hz) and a 0.5 s dropout:
    the Joseph-form update keeps the prior covariance positive definite throughout."""
    from wingctl.disturbances.noise import eskin_noise

    t = np.linspace(0.0, 4.0, 401)
    noise = eskin_noise(t, 0.01, rate=100.0, seed=3, dropouts=[(1.0, 1.5)])
    r = simulate_sampled(None, an100.sampling, t, 0.0, noise=noise, loop=an100.loop)
    assert np.isnan(r.signal("theta_meas")).sum() == 51  # the instants in [1.0, 1.5] s
    assert r.min_covariance_eigenvalue > 0
    assert np.all(np.isfinite(r.signal("alpha_hat")))


def test_the_unsteady_wing_runs_sampled_from_its_own_trim():
    p = wingctl.WingParams(hydro="unsteady")
    t = np.linspace(0.0, 1.0, 101)
    r = simulate_sampled(p, Sampling(100.0, 0.02), t, 0.0, check_rate=False)
    assert "wing_lag_W1" in r.state_labels
    assert np.max(np.abs(r.signal("F_l") - p.F_ref)) < 1e-9
