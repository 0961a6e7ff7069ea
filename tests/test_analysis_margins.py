"""Margins, bandwidths and rejection measures on loops whose answers are known in closed form."""

import math

import control as ct
import numpy as np
import pytest

from wingctl.analysis import (
    Analyser,
    bandwidth,
    damping,
    frequency_response,
    loop_margins,
    minimal_tf,
    rejection,
)


def test_margins_of_a_third_order_lag():
    # L = K/(s+1)^3: phase -180 deg at w = sqrt(3), where |L| = K/8
    K = 2.0
    m = loop_margins(ct.ss(ct.tf([K], [1, 3, 3, 1])))
    assert m.gain_margin_freq == pytest.approx(math.sqrt(3), rel=1e-9)
    assert m.gain_margin == pytest.approx(8 / K, rel=1e-9)
    assert m.gain_upper == m.gain_margin and m.gain_lower == 0.0
    wc = math.sqrt(K ** (2 / 3) - 1)  # |L| = 1
    assert m.crossover == pytest.approx(wc, rel=1e-9)
    assert m.phase_margin_deg == pytest.approx(180 - 3 * math.degrees(math.atan(wc)), rel=1e-9)
    assert m.upper_gain_margin_db == pytest.approx(20 * math.log10(8 / K))


def test_infinite_gain_margin_when_the_phase_never_crosses():
    m = loop_margins(ct.ss(ct.tf([4.0], [1.0, 4.0, 0.0])))
    assert m.gain_margin == math.inf and math.isnan(m.gain_margin_freq)
    assert m.upper_gain_margin_db == math.inf and m.lower_gain_margin_db == -math.inf


def test_minimal_tf_is_the_same_response_and_drops_exact_cancellations():
    # (s+2)/((s+2)(s+5)) built non-minimally in state space
    sys = ct.ss(ct.tf([1, 2], [1, 7, 10]))
    T, cancelled = minimal_tf(sys)
    assert cancelled and cancelled[0] == pytest.approx(-2.0)
    assert len(T.poles()) == 1 and T.poles()[0] == pytest.approx(-5.0)
    w = np.logspace(-2, 3, 50)
    np.testing.assert_allclose(T(1j * w), frequency_response(sys, w), rtol=1e-12)


def test_bandwidth_equals_ct_bandwidth_on_the_wing_loops():
    res = Analyser().analyse(0.2, 0.05)
    for sys in (res.actuated_wing, res.curvature_loop):
        assert bandwidth(sys) == pytest.approx(ct.bandwidth(ct.tf(sys)), rel=1e-7)
    assert math.isnan(bandwidth(ct.ss(ct.tf([1.0], [1.0, 0.0]))))  # infinite DC gain
    assert bandwidth(ct.ss([], [], [], [[2.0]])) == math.inf  # never drops
    with pytest.raises(ValueError, match="dbdrop"):
        bandwidth(res.actuated_wing, dbdrop=3)


def test_rejection_of_a_known_ratio():
    # closed = open * s/(s+1): |S_d| = w/sqrt(1+w^2) -> 1/sqrt(2) at w = 1, never 1
    open_ = ct.ss(ct.tf([1.0], [1.0, 3.0]))
    closed = ct.ss(ct.tf([1.0, 0.0], [1.0, 4.0, 3.0]))
    r = rejection(closed, open_)
    assert r.bandwidth == pytest.approx(1.0, rel=1e-9)
    assert r.limit == math.inf and r.dc == pytest.approx(0.0, abs=1e-15)
    assert r.peak < 1.0


def test_damping():
    np.testing.assert_allclose(damping([-1.0, -1 + 1j, 2j]), [1.0, 1 / math.sqrt(2), 0.0])


def test_loop_margins_rejects_mimo():
    with pytest.raises(ValueError, match="SISO"):
        loop_margins(ct.ss(np.eye(2) * -1, np.eye(2), np.eye(2), np.zeros((2, 2))))


def test_frequency_response_with_a_repeated_pole():
    # 1/(s+1)^2 in companion form: A is a Jordan block, so the modal form is
    # ill-conditioned and the solve fallback is used
    sys = ct.ss(ct.tf([1.0], [1.0, 2.0, 1.0]))
    w = np.logspace(-2, 2, 40)
    np.testing.assert_allclose(frequency_response(sys, w), 1 / (1j * w + 1) ** 2, rtol=1e-10)
