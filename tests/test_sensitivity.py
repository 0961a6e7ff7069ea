"""Forward sensitivities by AD (wingctl.sim.sensitivity) against a closed form."""

from __future__ import annotations

import control as ct
import numpy as np

import wingctl
from wingctl.blocks import actuator
from wingctl.sim import Simulator
from wingctl.sim.sensitivity import sensitivity_model, split_sensitivities
from wingctl.system import loop_model


def test_the_actuators_step_response_and_its_sensitivity_to_tau_p_are_the_closed_forms():
    """P' = (P_c - P) / tau_p from rest: P = P_c (1 - exp(-t / tau_p)) and
    dP/dtau_p = -P_c (t / tau_p^2) exp(-t / tau_p).  The sensitivity model integrates both
    with its default scales (the loop's, repeated: a unit direction), to a small multiple
    of the tolerance on each (rtol 1e-8 of the scales, the system contracts)."""
    p = wingctl.WingParams()
    blk = actuator(p)
    loop = ct.interconnect(
        [blk], inputs=["P_cmd"], outputs=["P"], states=list(blk.state_labels), name="act"
    )
    lm = loop_model(loop)
    s = sensitivity_model(lm, 1)
    assert s.scales.shape == (2,) and np.array_equal(s.scales, np.tile(lm.scales, 2))
    assert not s.scales.flags.writeable
    tau, Pc = p.tau_p, 0.5 * p.P_max
    t = np.linspace(0.0, 5.0 * tau, 501)
    v = np.zeros(s.p.numel() - lm.p.numel())
    v[0] = 1.0  # the direction: tau_p itself, 1 s
    run = Simulator(s, rtol=1e-8).integrate(
        t, np.full((1, t.size), Pc), np.ones((0, t.size)), np.zeros(2), params=np.r_[lm.p0, v]
    )
    y, dy = split_sensitivities(run.outputs, 1, 1)
    e = np.exp(-t / tau)
    assert np.max(np.abs(y[0] - Pc * (1.0 - e))) < 10 * 1e-8 * s.scales[0]
    assert np.max(np.abs(dy[0, 0] + Pc * t / tau**2 * e)) < 10 * 1e-8 * s.scales[1]
