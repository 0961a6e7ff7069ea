"""The leak on the observer's alpha model, alpha' = -alpha / T_alpha (docs/paper-notes.md L8)."""

import math

import control as ct
import numpy as np
import pytest

import wingctl
from wingctl import WingParams
from wingctl.analysis import Analyser
from wingctl.analysis.break_sweep import margins_at
from wingctl.errors import ParameterError
from wingctl.system import closed_loop, loop_model, trim_state

LEAKY = dict(T_alpha=1.0, Q_diag=(1e-2, 1e-2, 1e-2))


def test_inf_is_the_paper_and_finite_values_are_checked(tmp_path):
    assert WingParams().T_alpha == math.inf
    assert WingParams(T_alpha=math.inf) == WingParams()
    obs = wingctl.observer()
    np.testing.assert_array_equal(obs.model.info["leak_rate"], [0.0])
    for bad in (0.0, -1.0, 2e6, math.nan, -math.inf):
        with pytest.raises(ParameterError, match=r"T_alpha .*\(0, 1e\+06\] or inf"):
            WingParams(T_alpha=bad)
    path = tmp_path / "leak.toml"
    WingParams(T_alpha=2.5).to_toml(path)
    assert WingParams.from_toml(path).T_alpha == 2.5
    WingParams().to_toml(path)  # inf is a TOML float: it reads back as the paper
    assert WingParams.from_toml(path) == WingParams()


def test_the_leak_rate_is_a_block_parameter_not_a_rebuild():
    # the paper's observer with its leak_rate parameter set to 1/T gives the same
    # derivative as an observer built with that T_alpha
    T = 0.7
    base, leaky = wingctl.observer(), wingctl.observer(WingParams(T_alpha=T))
    fb, fl = base.model.functions(), leaky.model.functions()
    p = base.model.param_values.copy()
    a = next(a for n, a, _ in base.model.param_slices if n == "leak_rate")
    p[a] = 1.0 / T
    rng = np.random.default_rng(3)
    x = np.r_[0.45, 0.1, 0.05, 1e-3 * rng.random(6)]
    u = [0.47, 53582.0]
    m = np.ones(base.model.m.numel())
    dx_b = np.array(fb(x, u, m, p)[0]).ravel()
    dx_l = np.array(fl(x, u, m, leaky.model.param_values)[0]).ravel()
    np.testing.assert_allclose(dx_b, dx_l, rtol=1e-14, atol=1e-14)
    assert dx_l[2] != pytest.approx(np.array(fb(x, u, m, base.model.param_values)[0])[2])


def test_steady_alpha_estimate_is_the_closed_form_of_the_leaky_kalman_filter():
    # at a steady state the EKF sees its model's error: the true extended state z
    # satisfies f(z) = (0, 0, -alpha/T), so the estimate error e = z - z_hat solves
    # (A - K C) e = (0, 0, -alpha/T), with K the steady gain of the leaky model
    # (ct.lqe of its linearisation).  The EKF's A is taken at z_hat, not z: the
    # difference is second order in e_theta (~1e-4 rad), hence rtol 1e-3.
    p = WingParams(**LEAKY)
    loop = closed_loop(p)
    alpha = 0.05
    x = trim_state(loop, [p.F_ref, alpha, 0.0])
    lab = list(loop.state_labels)
    theta, P = x[lab.index("wing_theta")], x[lab.index("actuator_P")]
    a_hat = x[lab.index("observer_alpha_hat")]
    obs = wingctl.observer(p)
    info = obs.model.info
    _, _, A, C = (
        np.array(v, float)
        for v in info["linear"](
            [theta, 0.0, alpha], [P], info["process"].plant.param_values, info["leak_rate"]
        )
    )
    K, _, _ = ct.lqe(A, np.eye(3), C, p.Q, p.R)
    e = np.linalg.solve(A - K @ C, [0.0, 0.0, -alpha / p.T_alpha])
    assert alpha - a_hat == pytest.approx(e[2], rel=1e-3)
    # the leak biases the estimate strongly: most of alpha is not seen at DC
    assert a_hat / alpha < 0.2


def test_the_leak_widens_the_eskin_margins():
    # paper-notes L4/L8: the random walk's e-skin loop is stable only for a gain in
    # [0.951, 2.17] with a disk margin 0.047; the leak moves the lower end below 0.5
    # and multiplies the disk margin by more than 10
    paper = margins_at(Analyser().analyse(0.2, 0.0))["theta_meas"]
    leaky = margins_at(Analyser(WingParams(**LEAKY)).analyse(0.2, 0.0))["theta_meas"]
    assert paper.gain_range[0] == pytest.approx(0.9505, abs=5e-4)
    assert leaky.gain_range[0] < 0.5 < 1.0 < 50.0 < leaky.gain_range[1]
    assert leaky.disk_alpha > 10 * paper.disk_alpha
    assert leaky.delay_margin_s > 10 * paper.delay_margin_s


def test_a_compiled_loop_takes_a_new_leak_through_its_parameters():
    # the tuner's path: one compiled loop, the leak changed in the parameter vector,
    # gives the rebuilt loop's steady state
    from wingctl.design.evaluate import loop_parameters

    loop = closed_loop(WingParams())
    lm = loop_model(loop)
    pv = loop_parameters(lm, WingParams(**LEAKY))
    u = [0.2, 0.05, 0.0]
    x_param = trim_state(loop, u, params=pv, model=lm)
    x_built = trim_state(closed_loop(WingParams(**LEAKY)), u)
    np.testing.assert_allclose(x_param, x_built, rtol=1e-8, atol=1e-12)


def test_steady_lift_sweep_of_a_leaky_design_is_the_loops_own_steady_state():
    """With a leak alpha_hat is biased towards 0 at rest, so the closed form of the paper's
    sweep (alpha_hat = alpha, the trim reached) would claim zero steady error: the sweep
    must take the loop's own steady state, which a long simulation reaches."""
    import warnings

    from wingctl.studies import scenarios

    p = WingParams(T_alpha=1.0)
    a = math.radians(4.0)
    sweep = scenarios.steady_state_sweep(p, [0.0, a])
    assert abs(sweep["error_controlled"][0]) < 1e-9  # at alpha = 0 the leak changes nothing
    # a leak leaves a steady error, smaller than without control (some rejection remains)
    err = sweep["error_controlled"][1]
    assert 1e-3 < abs(err) < abs(sweep["error_uncontrolled"][1])
    loop = wingctl.closed_loop(p)
    t = np.linspace(0.0, 60.0, 601)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", wingctl.SaturationWarning)
        r = wingctl.simulate(loop, t, {"F_ref": p.F_ref, "alpha": a}, initial_state="trim")
    F_end = r.outputs[loop.output_labels.index("F_l")][-1]
    # 60 s is > 50 time constants of the slowest closed-loop mode (about 1 s): the run has
    # settled to the solver's tolerance (rtol 1e-6 of the lift's scale)
    assert F_end - p.F_ref == pytest.approx(err, abs=1e-5)
