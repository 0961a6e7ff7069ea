"""Break margins (gain range, phase, delay, disk) against closed forms, poles and delays.

Every closed form below is derived in its test's docstring.  Tolerances: the
crossovers are polished by Brent's method to ~1e-14 relative and the disk peak
by a bounded optimiser to 1e-10 in log w (quadratic at a maximum), so 1e-8
relative is many orders above the numerics and far below any modelling claim.
"""

import json
import math

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wingctl.analysis import Analyser, break_margins, disk_margin, minimal_tf
from wingctl.analysis.robust import delay_destabilises
from wingctl.errors import ParameterError

RTOL = 1e-8


def _stable(sys) -> bool:
    """Stability from python-control's own feedback, independent of wingctl's pole code."""
    p = ct.feedback(sys, 1).poles()
    if sys.isdtime(strict=True):
        return bool(np.all(np.abs(p) < 1.0))
    return bool(np.all(p.real < 0.0))


def _assert_range_is_exact(L, m, eps=1e-6):
    """Stable just inside each finite end of the gain range, unstable just outside."""
    lo, hi = m.gain_range
    if lo > 0:
        assert _stable(lo * (1 + eps) * L) and not _stable(lo * (1 - eps) * L)
    if math.isfinite(hi):
        assert _stable(hi * (1 - eps) * L) and not _stable(hi * (1 + eps) * L)


def _pade_delayed(L, tau, order=6):
    num, den = ct.pade(tau, order)
    return L * ct.tf(num, den)


def _assert_delay_margin_flips_stability(L, m, frac=0.02):
    tau = m.delay_margin_s
    assert _stable(_pade_delayed(L, (1 - frac) * tau))
    assert not _stable(_pade_delayed(L, (1 + frac) * tau))


@settings(max_examples=30, deadline=None)
@given(k=st.floats(0.1, 100.0), a=st.floats(0.05, 20.0))
def test_second_order_integrator_loop_closed_forms(k, a):
    """L = k/(s(s + a)): |L| = 1 at w_c^2 = (sqrt(a^4 + 4k^2) - a^2)/2, PM = atan(a/w_c),
    no phase crossover (gain range (0, inf)); the closed loop is the standard
    second-order system, wn = sqrt(k), zeta = a/(2 sqrt k), and
    S - 1/2 = (s^2 + 2 zeta wn s - wn^2) / (2 (s^2 + 2 zeta wn s + wn^2)) peaks at
    w = wn with 1/alpha = sqrt(1 + 1/zeta^2)/2."""
    L = ct.tf([k], [1.0, a, 0.0])
    m = break_margins(L, "u")
    wc = math.sqrt((math.sqrt(a**4 + 4 * k * k) - a * a) / 2)
    pm = math.atan(a / wc)
    zeta = a / (2 * math.sqrt(k))
    assert m.stable and m.gain_range == (0.0, math.inf)
    assert m.crossover_rad_s == pytest.approx(wc, rel=RTOL)
    assert m.phase_margin_deg == pytest.approx(math.degrees(pm), rel=RTOL)
    assert m.delay_margin_s == pytest.approx(pm / wc, rel=RTOL)
    assert m.disk_alpha == pytest.approx(2 * zeta / math.sqrt(1 + zeta * zeta), rel=RTOL)
    if zeta < 0.7:  # for heavy damping the peak of |S - 1/2| is flat; the value still holds
        assert m.disk_freq_rad_s == pytest.approx(math.sqrt(k), rel=1e-4)
    assert m.disk_certified


@settings(max_examples=30, deadline=None)
@given(k=st.floats(1.1, 7.9))
def test_triple_lag_closed_forms_and_exact_range(k):
    """L = k/(s + 1)^3: the phase is -180 deg at w = sqrt 3 (60 deg per pole), where
    |L| = k/8, so the gain range is (0, 8/k); |L| = 1 at w_c = sqrt(k^(2/3) - 1),
    PM = 180 - 3 atan(w_c) deg."""
    L = ct.tf([k], [1.0, 3.0, 3.0, 1.0])
    m = break_margins(L, "u")
    wc = math.sqrt(k ** (2 / 3) - 1)
    pm = math.pi - 3 * math.atan(wc)
    assert m.gain_range[0] == 0.0 and m.gain_range[1] == pytest.approx(8 / k, rel=RTOL)
    assert m.phase_crossovers_rad_s == pytest.approx((math.sqrt(3),), rel=RTOL)
    assert m.phase_margin_deg == pytest.approx(math.degrees(pm), rel=RTOL)
    assert m.delay_margin_s == pytest.approx(pm / wc, rel=RTOL)
    assert m.gain_margin_db[1] == pytest.approx(20 * math.log10(8 / k), rel=RTOL)
    _assert_range_is_exact(L, m)
    _assert_delay_margin_flips_stability(L, m)


@settings(max_examples=30, deadline=None)
@given(k=st.floats(1.2, 50.0))
def test_open_loop_unstable_first_order(k):
    """L = k/(s - 1): closed-loop pole 1 - k' for a gain k', so the range is (1/k, inf),
    its lower end a DC phase crossover (L(0) = -k).  |L| = 1 at w_c = sqrt(k^2 - 1),
    arg L = -(pi - atan w_c), so PM = atan(w_c); S - 1/2 = (s - 1 - k)/(2 (s - 1 + k))
    peaks at DC: alpha = 2 (k - 1)/(k + 1)."""
    L = ct.tf([k], [1.0, -1.0])
    m = break_margins(L, "u")
    wc = math.sqrt(k * k - 1)
    assert m.stable and m.open_loop_unstable_poles == 1
    assert m.gain_range[0] == pytest.approx(1 / k, rel=RTOL) and m.gain_range[1] == math.inf
    assert m.gain_margin_db[0] == pytest.approx(20 * math.log10(k), rel=RTOL)  # > 0, not < 0
    assert m.phase_margin_deg == pytest.approx(math.degrees(math.atan(wc)), rel=RTOL)
    assert m.delay_margin_s == pytest.approx(math.atan(wc) / wc, rel=RTOL)
    assert m.disk_alpha == pytest.approx(2 * (k - 1) / (k + 1), rel=RTOL)
    assert m.disk_freq_rad_s == 0.0
    _assert_range_is_exact(L, m)
    _assert_delay_margin_flips_stability(L, m)


@pytest.mark.parametrize("k", [0.1, 0.5, 1.2, 1.5])  # k = 1: exactly one sample, marginal
@pytest.mark.parametrize("dt", [0.01, 0.1])
def test_discrete_integrator_closed_forms(k, dt):
    """L = k/(z - 1): closed-loop pole z = 1 - k', stable for 0 < k' < 2, so the range is
    (0, 2/k) (the phase crossover is at Nyquist, L(-1) = -k/2).  On the unit circle
    z - 1 = 2j sin(t/2) e^{jt/2}: |L| = 1 at t_c = 2 asin(k/2), PM = pi/2 - t_c/2,
    delay = PM/(t_c/dt).  S - 1/2 = (z - 1 - k)/(2 (z - 1 + k)) peaks at z = -1:
    alpha = 2 (2 - k)/(2 + k)."""
    L = ct.tf([k], [1.0, -1.0], dt)
    m = break_margins(L, "u")
    tc = 2 * math.asin(k / 2)
    pm = math.pi / 2 - tc / 2
    assert m.dt == dt and m.stable
    assert m.gain_range[0] == 0.0 and m.gain_range[1] == pytest.approx(2 / k, rel=RTOL)
    assert m.phase_crossovers_rad_s == pytest.approx((math.pi / dt,), rel=RTOL)
    assert m.crossover_rad_s == pytest.approx(tc / dt, rel=RTOL)
    assert m.phase_margin_deg == pytest.approx(math.degrees(pm), rel=RTOL)
    assert m.delay_margin_s == pytest.approx(pm * dt / tc, rel=RTOL)
    assert m.disk_alpha == pytest.approx(2 * (2 - k) / (2 + k), rel=RTOL)
    assert m.disk_freq_rad_s == pytest.approx(math.pi / dt, rel=RTOL)
    _assert_range_is_exact(L, m)
    # whole samples: the roots of z^m (z - 1) + k, independent of wingctl's realisation
    n = m.delay_margin_samples
    assert n == math.ceil(m.delay_margin_s / dt)

    def unstable(mm):
        return np.abs(np.roots(np.r_[1.0, -1.0, np.zeros(mm)] + np.r_[np.zeros(mm + 1), k])).max()

    assert unstable(n) > 1.0 > unstable(n - 1)
    assert delay_destabilises(L, n) and not delay_destabilises(L, n - 1)


def test_a_sharp_resonance_missed_by_a_coarse_grid_is_found():
    """zeta = 1e-4 at 10 rad/s (L = 100/(s(s + 0.002))): the peak of |S - 1/2| is 1e-3 rad/s
    wide.  ct.disk_margins on a coarse grid misses it; disk_margin on that grid does not."""
    zeta, wn = 1e-4, 10.0
    L = ct.tf([wn * wn], [1.0, 2 * zeta * wn, 0.0])
    coarse = np.logspace(-2, 3, 100)
    alpha_coarse = ct.disk_margins(L, coarse)[0]
    exact = 2 * zeta / math.sqrt(1 + zeta * zeta)
    assert alpha_coarse > 100 * exact  # the grid is blind to the resonance
    dm = disk_margin(L, omega=coarse)
    assert dm.alpha == pytest.approx(exact, rel=RTOL) and dm.certified
    assert dm.freq_rad_s == pytest.approx(wn, rel=1e-8)
    lo, hi = dm.gain_range
    assert lo == pytest.approx((1 - exact / 2) / (1 + exact / 2), rel=RTOL)
    assert hi == pytest.approx(1 / lo, rel=RTOL)
    assert dm.phase_deg == pytest.approx(math.degrees(2 * math.atan(exact / 2)), rel=1e-6)


def test_a_cancelled_unstable_mode_is_internally_unstable():
    """(s - 3)/(s + 1) * (s + 1)/(s - 3) * 2/(s (s + 2)): the transfer function is
    2/(s(s + 2)), but the realisation keeps the mode at +3, so the closed loop is not
    internally stable.  With stable cancelled modes the margins are the minimal loop's."""
    G = ct.tf([2.0], [1.0, 2.0, 0.0])

    def cancelled(z):
        return ct.series(ct.ss(ct.tf([1.0, z], [1.0, 1.0])), ct.ss(ct.tf([1.0, 1.0], [1.0, z])))

    bad = ct.series(cancelled(-3.0), ct.ss(G))
    assert bad.nstates == 4 and not break_margins(bad, "u").stable
    assert break_margins(bad, "u").delay_margin_s == 0.0
    ref = break_margins(G, "u")
    for good in (ct.series(cancelled(3.0), ct.ss(G)), ct.tf([2.0, 6.0], [1.0, 5.0, 6.0, 0.0])):
        m = break_margins(good, "u")
        assert m.stable and m.gain_range == ref.gain_range
        assert m.phase_margin_deg == pytest.approx(ref.phase_margin_deg, rel=RTOL)
        assert m.delay_margin_s == pytest.approx(ref.delay_margin_s, rel=RTOL)
        assert m.disk_alpha == pytest.approx(ref.disk_alpha, rel=RTOL)


@pytest.mark.parametrize("at", ["P_cmd", "theta_meas"])
@pytest.mark.parametrize("dt", [1e-3, 1e-2])
def test_tustin_discretisation_keeps_every_margin_on_the_warped_axis(paper_loops, at, dt):
    """A Tustin (bilinear, unwarped) discretisation has L_d(e^{jwT}) = L(j (2/T) tan(wT/2)):
    the same gain range, phase and disk margins, at frequencies (2/T) atan(w T/2)."""
    L = paper_loops[at]
    c, d = break_margins(L, at), break_margins(ct.c2d(L, dt, "tustin"), at)
    assert d.dt == dt and d.stable == c.stable
    # A lower end of 0 (no lower limit: the loop keeps an integrator at DC) comes back from
    # the discretisation as O(1e-10): c2d rounds the pole at z = 1 by O(eps * cond), which
    # leaves a finite DC gain of ~1e9 and a critical gain of its reciprocal (-190 dB).
    np.testing.assert_allclose(d.gain_range, c.gain_range, rtol=1e-6, atol=1e-8)
    assert d.phase_margin_deg == pytest.approx(c.phase_margin_deg, rel=1e-6)
    assert d.crossover_rad_s == pytest.approx(
        2 / dt * math.atan(c.crossover_rad_s * dt / 2), rel=1e-6
    )
    assert d.disk_alpha == pytest.approx(c.disk_alpha, rel=1e-6)


@pytest.fixture(scope="module")
def paper_loops():
    res = Analyser().analyse(0.2, 0.0)
    return {"P_cmd": res.loop_P, "theta_meas": res.loop_theta}


def test_pressure_command_break_has_the_readme_margins(paper_loops):
    """docs/README: PM 51.6 deg at 3.15 rad/s, GM 43.7 dB at the paper's point."""
    L = paper_loops["P_cmd"]
    m = break_margins(L, "P_cmd")
    assert m.stable and round(m.phase_margin_deg, 1) == 51.6
    assert round(m.crossover_rad_s, 2) == 3.15
    assert m.gain_range[0] == 0.0 and round(m.gain_margin_db[1], 1) == 43.7
    # independent: python-control's margins on the minimal transfer function
    gm, pm, _, _, wgc, _ = ct.stability_margins(minimal_tf(L)[0])
    assert m.gain_range[1] == pytest.approx(gm, rel=1e-6)
    assert m.phase_margin_deg == pytest.approx(pm, rel=1e-6)
    assert m.crossover_rad_s == pytest.approx(wgc, rel=1e-6)
    _assert_range_is_exact(L, m)
    _assert_delay_margin_flips_stability(L, m)


def test_eskin_break_is_fragile_as_issue_12_says(paper_loops):
    """Issue 12 / L4: PM 2-8 deg, a gain range starting at 0.9506, about 14 ms of delay."""
    L = paper_loops["theta_meas"]
    m = break_margins(L, "theta_meas")
    assert m.stable and m.open_loop_unstable_poles == 1
    assert 2.0 < m.phase_margin_deg < 8.0
    assert m.gain_range[0] == pytest.approx(0.9506, abs=1e-4)
    assert m.gain_range[1] == pytest.approx(2.168, abs=1e-3)
    assert 0.013 < m.delay_margin_s < 0.015
    assert m.delay_margin_s == pytest.approx(
        math.radians(m.phase_margin_deg) / m.crossover_rad_s, rel=RTOL
    )
    assert m.disk_alpha < 0.05 and m.disk_certified
    gm = ct.stability_margins(minimal_tf(L)[0], returnall=True)[0]
    np.testing.assert_allclose(sorted(gm), m.critical_gains, rtol=1e-6)
    _assert_range_is_exact(L, m)
    _assert_delay_margin_flips_stability(L, m)


@pytest.mark.parametrize("dt", [1e-3, 1e-2])
def test_sampled_paper_loop_whole_sample_delay_is_exact(paper_loops, dt):
    """ZOH-sampled e-skin loop: m samples of extra delay, realised as 1/z^m by
    python-control, destabilise first at delay_margin_samples."""
    Ld = ct.c2d(paper_loops["theta_meas"], dt, "zoh")
    m = break_margins(Ld, "theta_meas")
    n = m.delay_margin_samples
    assert m.stable and n >= 1
    assert n == math.ceil(m.delay_margin_s / dt)
    assert not _stable(Ld * ct.tf([1.0], [1.0] + [0.0] * n, dt))
    assert _stable(Ld * ct.tf([1.0], [1.0] + [0.0] * (n - 1), dt))


def test_summary_is_json_with_units_in_the_keys(paper_loops):
    s = break_margins(paper_loops["P_cmd"], "P_cmd").summary()
    text = json.dumps(s, allow_nan=False)
    assert s["gain_range"][1] is not None and s["gain_range"][0] == 0.0
    assert s["gain_reduction_margin_db"] is None  # -20 log10(0) = inf
    assert set(s["disk_margins"]) == {"alpha", "gain_range", "phase_deg", "freq_rad_s"}
    assert s["dt_s"] is None and "delay_margin_s" in text
    none = break_margins(ct.tf([0.5], [1.0, 1.0]), "u").summary()  # |L| < 1: no crossover
    assert none["phase_margin_deg"] is None and none["delay_margin_s"] is None


def test_unstable_nominal_loop_reports_no_margin():
    m = break_margins(ct.tf([4.0], [1.0, 1.0, 1.0, 0.0]), "u")  # k = 4 > 1: unstable
    assert not m.stable and math.isnan(m.gain_range[0])
    assert m.delay_margin_s == 0.0 and m.disk_alpha == 0.0
    ((lo, hi),) = m.stable_gain_intervals
    assert lo == 0.0 and hi == pytest.approx(0.25, rel=RTOL)


@pytest.mark.parametrize(
    ("bad", "match"),
    [
        (np.eye(2), "control.StateSpace or TransferFunction"),
        (ct.ss(np.eye(2), np.eye(2), np.eye(2), 0), "SISO"),
        (ct.tf([1.0], [1.0, 1.0], True), "numeric sample time"),
        (ct.tf([-1.0, 0.0], [1.0, 1.0]), "D = -1"),
    ],
)
def test_bad_loops_are_refused(bad, match):
    with pytest.raises(ParameterError, match=match):
        break_margins(bad, "u")


def test_bad_names_and_grids_are_refused():
    L = ct.tf([1.0], [1.0, 1.0, 0.0])
    with pytest.raises(ParameterError, match="break name"):
        break_margins(L, "")
    with pytest.raises(ParameterError, match="omega"):
        break_margins(L, "u", omega=[-1.0, 2.0])
    with pytest.raises(ParameterError, match="whole number"):
        delay_destabilises(ct.tf([0.5], [1.0, -1.0], 0.1), 1.5)
    with pytest.raises(ParameterError, match="discrete"):
        delay_destabilises(L, 1)
    with pytest.raises(ParameterError, match="Nyquist"):
        break_margins(ct.tf([0.5], [1.0, -1.0], 0.1), "u", omega=[100.0])
