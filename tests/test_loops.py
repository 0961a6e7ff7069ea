import control as ct
import numpy as np
import pytest

import wingctl
from wingctl.disturbances.gusts import PAPER_GUSTS
from wingctl.system import config, default_state, loop_model, part, trim_state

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
    # what ct.interconnect returns, not a subclass or a swapped class
    assert type(loop) is ct.InterconnectedSystem


@pytest.mark.parametrize(
    "factory",
    [
        wingctl.closed_loop,
        wingctl.constant_pressure_loop,
        wingctl.observer_test_loop,
        wingctl.open_loop,
    ],
)
def test_composed_equations_equal_python_controls_evaluation(factory):
    """The loop's equations composed symbolically along the connection maps give what
    python-control's own evaluation of the interconnect gives (its signal sweep through
    each block's update and output functions)."""
    loop = factory()
    lm = loop_model(loop)
    f, g = lm.function("f"), lm.function("g")
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = default_state(loop) + rng.normal(size=loop.nstates) * 1e-2
        x[0] = rng.uniform(0, 8e4)
        u = rng.normal(size=loop.ninputs) * 0.1
        m = np.ones(lm.m.numel())
        np.testing.assert_allclose(
            np.asarray(f(x, u, m, lm.p0)).ravel(), loop.dynamics(0.0, x, u), rtol=1e-13
        )
        y, valid = g(x, u, m, lm.p0)
        np.testing.assert_allclose(np.asarray(y).ravel(), loop.output(0.0, x, u), rtol=1e-13)
        assert np.all(np.asarray(valid) == 1.0)


def test_loops_of_other_systems_are_not_composed_but_still_simulate():
    plain = ct.nlsys(
        lambda t, x, u, p: -x + u,
        lambda t, x, u, p: x,
        inputs=["P_cmd"],
        states=["P"],
        outputs=["P"],
        name="actuator",
    )
    sys = ct.interconnect(
        [plain, wingctl.wing()], inputs=["P_cmd", "alpha"], outputs=["theta", "F_l"]
    )
    with pytest.raises(TypeError, match="not a wingctl block"):
        loop_model(sys)
    # simulate hands such systems to python-control's input_output_response
    t = np.linspace(0.0, 1.0, 11)
    r = wingctl.simulate(sys, t, {"P_cmd": 2e4, "alpha": 0.1}, [1e4, 0.4, 0.0])
    assert r.outputs.shape == (2, 11) and np.all(np.isfinite(r.outputs))


def _assert_at_rest(sys, u):
    x = trim_state(sys, u)
    dx = np.asarray(sys.dynamics(0.0, x, u))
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
    ctrl = part(loop, "controller")
    assert ctrl.model.param("kp")[0] == 1e5 and ctrl.model.param("P_max")[0] == 6e4
    assert config(loop).P_max == 6e4


def test_constant_pressure_outside_limits_is_refused():
    with pytest.raises(ValueError, match="outside the pressure range"):
        wingctl.constant_pressure_loop(P=9e4)


def test_default_state_starts_the_covariance_at_P0():
    loop = wingctl.closed_loop()
    x = dict(zip(loop.state_labels, default_state(loop), strict=True))
    assert x["observer_Sigma_22"] == pytest.approx(0.25) and x["observer_Sigma_02"] == 0.0


def test_python_controls_own_simulation_agrees_with_wingctl_simulate():
    """ct.input_output_response on the same loop (python-control's own evaluation, LSODA at
    a tight tolerance) gives what wingctl.simulate's compiled path gives, to 1e-6 N of lift
    and 1e-6 rad of alpha_hat through one of the paper's gusts (the compiled path's error at
    rtol 1e-7 is ~2e-7).  The pressure carries kp = 5e5 Pa/rad times the curvature error:
    0.5 Pa is 1e-6 rad of it."""
    loop = wingctl.closed_loop()
    gust = PAPER_GUSTS.replace(signs=(1,))
    t = gust.time(0.01)
    alpha = gust.alpha(t)
    U = np.vstack([np.full_like(t, 0.2), alpha, np.zeros_like(t)])
    x0 = trim_state(loop, {"F_ref": 0.2, "alpha": 0.0})
    scales = loop_model(loop).scales
    ref = ct.input_output_response(
        loop,
        t,
        U,
        x0,
        solve_ivp_method="LSODA",
        solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-8 * scales, "max_step": 0.01},
    )
    with pytest.warns(wingctl.SaturationWarning):  # the paper's gusts saturate by design
        ours = wingctl.simulate(loop, t, {"F_ref": 0.2, "alpha": alpha}, x0, rtol=1e-7)
    assert ref.success
    for label, tol in (("F_l", 1e-6), ("alpha_hat", 1e-6), ("P", 0.5)):
        i = loop.output_labels.index(label)
        np.testing.assert_allclose(ours.outputs[i], ref.outputs[i], atol=tol)


def test_state_scales_are_the_blocks_and_the_loops_own_cannot_be_changed():
    # the loop model builds its scales once (read-only); state_scales hands out a copy
    loop = wingctl.closed_loop()
    lm = loop_model(loop)
    own = lm.scales
    assert own is lm.scales and not own.flags.writeable
    with pytest.raises(ValueError):
        own[0] = 1.0
    mine = wingctl.sim.state_scales(loop)
    mine[0] = -1.0
    expected = np.concatenate([s.model.scales for s in loop.syslist if s.nstates])
    np.testing.assert_array_equal(lm.scales, expected)
