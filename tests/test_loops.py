import control as ct
import numpy as np
import pytest

import wingctl
from wingctl.interconnect import FlatInterconnect, interconnect

EXPECTED_WIRING = {  # block input <- block output, as drawn in the paper's Fig. 6
    ("actuator", "P_cmd"): ("controller", "P_cmd"),
    ("wing", "P"): ("actuator", "P"),
    ("wing", "alpha"): ("input", "alpha"),
    ("eskin", "theta"): ("wing", "theta"),
    ("eskin", "theta_noise"): ("input", "theta_noise"),
    ("observer", "theta_meas"): ("eskin", "theta_meas"),
    ("observer", "P"): ("actuator", "P"),
    ("reference", "F_ref"): ("input", "F_ref"),
    ("reference", "alpha_hat"): ("observer", "alpha_hat"),
    ("controller", "theta_ref"): ("reference", "theta_ref"),
    ("controller", "theta_meas"): ("eskin", "theta_meas"),
    ("controller", "theta_hat"): ("observer", "theta_hat"),  # dropout fallback (issue 7)
}


def _wiring(sys):
    outs = [(s.name, y) for s in sys.syslist for y in s.output_labels]
    ins = [(s.name, u) for s in sys.syslist for u in s.input_labels]
    wiring = {}
    for r, dest in enumerate(ins):
        src_y = np.flatnonzero(sys.connect_map[r])
        src_u = np.flatnonzero(sys.input_map[r])
        assert len(src_y) + len(src_u) == 1, dest
        wiring[dest] = outs[src_y[0]] if len(src_y) else ("input", sys.input_labels[src_u[0]])
    return wiring


def test_closed_loop_is_the_papers_block_diagram():
    loop = wingctl.closed_loop()
    assert isinstance(loop, ct.InterconnectedSystem)
    assert [s.name for s in loop.syslist] == [
        "actuator",
        "wing",
        "eskin",
        "observer",
        "reference",
        "controller",
    ]
    assert all(isinstance(s, ct.NonlinearIOSystem) for s in loop.syslist)
    assert loop.input_labels == ["F_ref", "alpha", "theta_noise"]
    assert loop.output_labels[:6] == ["theta", "F_l", "alpha_hat", "theta_ref", "P", "P_cmd"]
    assert _wiring(loop) == EXPECTED_WIRING
    assert loop.flat, loop.flat_reason


@pytest.mark.parametrize(
    "factory",
    [
        wingctl.closed_loop,
        wingctl.constant_pressure_loop,
        wingctl.observer_test_loop,
        wingctl.open_loop,
    ],
)
def test_direct_evaluation_equals_python_controls(factory):
    loop = factory()
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = loop.default_state() + rng.normal(size=loop.nstates) * 1e-2
        x[0] = rng.uniform(0, 8e4)
        u = rng.normal(size=loop.ninputs) * 0.1
        np.testing.assert_allclose(
            loop._rhs(0.0, x, u), ct.InterconnectedSystem._rhs(loop, 0.0, x, u), rtol=1e-13
        )
        np.testing.assert_allclose(
            loop._out(0.0, x, u), ct.InterconnectedSystem._out(loop, 0.0, x, u), rtol=1e-13
        )


def test_fallback_for_blocks_without_kernels():
    plain = ct.nlsys(
        lambda t, x, u, p: -x + u,
        lambda t, x, u, p: x,
        inputs=["P_cmd"],
        states=["P"],
        outputs=["P"],
        name="actuator",
    )
    sys = interconnect(
        [plain, wingctl.wing()], inputs=["P_cmd", "alpha"], outputs=["theta", "F_l"]
    )
    assert isinstance(sys, FlatInterconnect) and not sys.flat
    assert "kernel" in sys.flat_reason
    x, u = np.array([1e4, 0.4, 0.0]), np.array([2e4, 0.1])
    np.testing.assert_allclose(sys._rhs(0, x, u), ct.InterconnectedSystem._rhs(sys, 0, x, u))


def _assert_at_rest(sys, u):
    x = sys.trim_state(dict(zip(sys.input_labels, u, strict=True)))
    dx = sys._rhs(0.0, x, u)
    cov = np.array(["Sigma" in s for s in sys.state_labels])
    # plant, estimates and integrator at rest to rounding; the covariance to the
    # accuracy of the Riccati solution (its terms are ~Sigma^2/R ~ 0.1, so 1e-9
    # absolute is 1e-8 relative)
    scale = np.abs(x) + 1.0
    assert np.max(np.abs(dx[~cov]) / scale[~cov]) < 1e-9
    assert np.max(np.abs(dx[cov]), initial=0.0) < 1e-9


@pytest.mark.parametrize("alpha", [0.0, 0.08, -0.2, 0.25])  # the last two saturate
def test_trim_state_is_an_equilibrium(alpha):
    _assert_at_rest(wingctl.closed_loop(), [0.2, alpha, 0.0])
    _assert_at_rest(wingctl.constant_pressure_loop(), [alpha, 0.0])
    _assert_at_rest(wingctl.observer_test_loop(), [3e4, alpha, 0.0])
    _assert_at_rest(wingctl.open_loop(), [3e4, alpha])


def test_overrides_reach_the_controller():
    loop = wingctl.closed_loop(kp=1e5, P_max=6e4)
    ctrl = next(s for s in loop.syslist if s.name == "controller")
    assert ctrl.kernel.kp == 1e5 and ctrl.kernel.P_max == 6e4
    assert loop.wing_params.P_max == 6e4


def test_constant_pressure_outside_limits_is_refused():
    with pytest.raises(ValueError, match="outside the pressure range"):
        wingctl.constant_pressure_loop(P=9e4)


def test_default_state_starts_the_covariance_at_P0():
    loop = wingctl.closed_loop()
    x = dict(zip(loop.state_labels, loop.default_state(), strict=True))
    assert x["observer_Sigma_22"] == pytest.approx(0.25) and x["observer_Sigma_02"] == 0.0


def test_python_controls_own_simulation_agrees_with_wingctl_simulate():
    # the loops are ordinary python-control systems: input_output_response on them gives
    # what wingctl.simulate gives (which drives the same _rhs/_out through odeint)
    loop = wingctl.closed_loop()
    t = np.linspace(0.0, 6.0, 301)
    alpha = np.where(t < 1.0, 0.0, 0.05)
    U = np.vstack([np.full_like(t, 0.2), alpha, np.zeros_like(t)])
    x0 = loop.trim_state({"F_ref": 0.2, "alpha": 0.0, "theta_noise": 0.0})
    scales = wingctl.simulate.__globals__["state_scales"](loop)
    ref = ct.input_output_response(
        loop,
        t,
        U,
        x0,
        solve_ivp_method="LSODA",
        solve_ivp_kwargs={"rtol": 1e-9, "atol": 1e-9 * scales, "max_step": 0.02},
    )
    ours = wingctl.simulate(loop, t, {"F_ref": 0.2, "alpha": alpha}, x0, rtol=1e-9)
    assert ref.success
    for label in ("F_l", "alpha_hat", "P"):
        i = loop.output_labels.index(label)
        scale = 1e4 if label == "P" else 1.0
        np.testing.assert_allclose(ours.outputs[i], ref.outputs[i], atol=1e-6 * scale)
