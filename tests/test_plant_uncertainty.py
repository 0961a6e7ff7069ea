"""The Monte Carlo yield over plant uncertainty, and the mismatched steady state."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import wingctl
from wingctl.studies import scenarios
from wingctl.studies.montecarlo import Uncertainty, uncertain_loop
from wingctl.studies.plant_uncertainty import (
    PER_RUN_LINES,
    mismatched_steady_state,
    uncertainty_study,
)
from wingctl.system import trim_state

P = wingctl.WingParams()


def test_no_mismatch_no_steady_error():
    for alpha in (-0.05, 0.0, 0.08):
        ss = mismatched_steady_state(P, P, 0.2, alpha)
        assert ss["error"] == pytest.approx(0.0, abs=1e-12)
        assert ss["alpha_hat"] == pytest.approx(alpha, abs=1e-12)


@settings(max_examples=6, deadline=None)
@given(
    e_w=st.floats(0.95, 1.05),
    tau_0=st.floats(0.98, 1.02),
    f_alpha=st.floats(0.98, 1.02),
    alpha=st.floats(-0.05, 0.05),
)
def test_mismatched_steady_state_is_the_nonlinear_loops(e_w, tau_0, f_alpha, alpha):
    plant = P.replace(E_w=P.E_w * e_w, tau_0=P.tau_0 * tau_0, F_alpha=P.F_alpha * f_alpha)
    ss = mismatched_steady_state(plant, P, 0.2, alpha)
    if not np.isfinite(ss["error"]):
        return  # saturated: no unsaturated rest exists
    loop = uncertain_loop(plant, P)
    u = [0.2, alpha, 0.0]
    x = trim_state(loop, u)
    y = dict(zip(loop.output_labels, loop.output(0.0, x, u), strict=True))
    # two independent routes (closed form + Brent, Newton on 13 states) to 1e-9
    assert y["F_l"] == pytest.approx(ss["F_l"], abs=1e-9)
    assert y["alpha_hat"] == pytest.approx(ss["alpha_hat"], abs=1e-9)


def test_without_spread_every_run_is_the_nominal_design():
    study = uncertainty_study(P, n=3, uncertainty=Uncertainty(spread={}), workers=1)
    ref = scenarios.gust_study(P, dt=0.02)
    # the Monte Carlo runs at rtol 1e-5, the study at 1e-6: the Monte Carlo's metrics are
    # within 2e-5 relative of converged ones (measured, montecarlo.runs._RTOL)
    np.testing.assert_allclose(study.runs["ratio"], ref.metrics["ratio"], rtol=2e-5)
    np.testing.assert_allclose(study.runs["steady_lift_error"], 0.0, atol=1e-12)
    assert study.runs["pass_steady"].all() and study.runs["pass_ratio"].all()


def test_runs_are_judged_line_by_line_and_reproducible():
    a = uncertainty_study(P, n=12, seed=3, workers=1)
    b = uncertainty_study(P, n=12, seed=3, workers=1)
    assert a.runs.equals(b.runs)
    df = a.runs
    np.testing.assert_allclose(df["ratio"], df["lift_rmse"] / df["rmse_uncontrolled"])
    assert (df["meets_spec"] == df[list(PER_RUN_LINES)].all(axis=1)).all()
    assert a.pass_fraction == pytest.approx(df["meets_spec"].mean())
    assert set(a.line_fractions()) == set(PER_RUN_LINES)
    # the observer reads a plant/model mismatch as a wrong alpha: the steady error of a
    # few percent of model error is tens of mN (paper-notes L4's amplification)
    assert df["steady_lift_error"].abs().median() > 5e-3
