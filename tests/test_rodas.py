"""RODAS4 in C (wingctl.sim.rodas), the compiled path's default integrator: against closed
forms, against CasADi's own Rosenbrock method, and the C it is compiled with."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scalar_blocks import one_block_loop, scalar_block

import wingctl
from wingctl.disturbances import gusts
from wingctl.errors import SimulationError
from wingctl.sim import Simulator
from wingctl.sim.compiler import compile_functions
from wingctl.system import loop_model


def _linear_exact(lam: float, t: np.ndarray, w: np.ndarray, x0: float) -> np.ndarray:
    """x' = lam x + w(t), w linear between samples: the exact solution at the samples
    (per interval, the particular solution of a ramp plus the decaying homogeneous one)."""
    x = [x0]
    for k in range(t.size - 1):
        h = t[k + 1] - t[k]
        a, b = w[k], (w[k + 1] - w[k]) / h
        start = -a / lam - b / lam**2
        end = -(a + b * h) / lam - b / lam**2
        x.append((x[-1] - start) * np.exp(lam * h) + end)
    return np.array(x)


@pytest.mark.parametrize("rtol", [1e-4, 1e-6, 1e-8])
def test_the_error_on_a_linear_system_is_proportional_to_the_tolerance(rtol):
    """x' = -50 x + w with a sinusoidal input, sampled at 100 Hz, against its closed form.
    The scaled state is of size 1 (atol = rtol), the system contracts, so the global error
    stays within a small multiple of the local tolerance: 10 rtol."""
    blk = scalar_block("linear", lambda x, w: -50.0 * x + w)
    t = np.linspace(0.0, 2.0, 201)
    w = 10.0 * np.sin(5.0 * t)
    r = wingctl.simulate(one_block_loop(blk), t, {"w": w}, {"x": 1.0}, rtol=rtol)
    err = np.max(np.abs(np.asarray(r.outputs).ravel() - _linear_exact(-50.0, t, w, 1.0)))
    assert err < 10.0 * rtol


def test_a_stiff_linear_system_with_a_ramp_is_integrated_exactly():
    """x' = -1e5 x + w, w a ramp: h lambda is -1000 per sample, where an explicit method
    diverges; RODAS4 is L-stable and exact for a linear system with an affine input (its
    conditions of order 1 make it so), so the error is rounding: 1e-12 of |x| ~ 0.06."""
    blk = scalar_block("stiff", lambda x, w: -1e5 * x + w)
    t = np.linspace(0.0, 2.0, 201)
    w = 2000.0 * (1.0 + t)
    r = wingctl.simulate(one_block_loop(blk), t, {"w": w}, {"x": 1.0})
    exact = _linear_exact(-1e5, t, w, 1.0)
    assert np.max(np.abs(np.asarray(r.outputs).ravel() - exact)) < 1e-12


def test_steps_over_many_samples_use_the_dense_output():
    """x' = -x over 100 s at 100 Hz: the steps span many samples (affine input groups of
    256), so nearly every sample comes from the order-3 dense output; it is exp(-t) to
    the same 10 rtol."""
    blk = scalar_block("decay", lambda x, w: -x + w)
    t = np.linspace(0.0, 100.0, 10001)
    r = wingctl.simulate(one_block_loop(blk), t, {"w": 0.0}, {"x": 1.0})
    assert np.max(np.abs(np.asarray(r.outputs).ravel() - np.exp(-t))) < 1e-5


def test_it_converges_to_casadis_rosenbrock_on_the_closed_loop():
    """The paper's gusts: at rtol 1e-9 the two methods (orders 4 and 5) agree on the lift
    to 1e-8 N, far below the default tolerance's errors.  At the default RODAS4 is within
    1e-6 N of that (measured 1.1e-7 N on these 8 s).  CasADi's method takes larger steps
    for the same tolerance and is less accurate: 1.8e-6 N, against the scipy baseline's
    1.6e-6 N over the whole gust run (benchmarks/run.py), so its bound is 2.5e-6 N."""
    p = wingctl.WingParams()
    t = gusts.PAPER_GUSTS.time(0.01)[:801]
    inputs = {"F_ref": p.F_ref, "alpha": gusts.PAPER_GUSTS.alpha(t)}
    loop = wingctl.closed_loop(p)
    iF = loop.output_labels.index("F_l")
    fine = {
        s: wingctl.simulate(loop, t, inputs, "trim", solver=s, rtol=1e-9).outputs[iF]
        for s in ("rodas4", "rosenbrock")
    }
    assert np.max(np.abs(fine["rodas4"] - fine["rosenbrock"])) < 1e-8
    for s, bound in (("rodas4", 1e-6), ("rosenbrock", 2.5e-6)):
        default = wingctl.simulate(loop, t, inputs, "trim", solver=s).outputs[iF]
        assert np.max(np.abs(default - fine["rosenbrock"])) < bound


def test_without_compiling_it_runs_casadis_method_in_the_virtual_machine():
    """RODAS4 exists only as C: a simulator that may not compile runs CasADi's Rosenbrock
    in its virtual machine, and says so (also in a failure's message); both meet the
    tolerance on a closed form."""
    blk = scalar_block("ramp", lambda x, w: -50.0 * x + w)
    loop = one_block_loop(blk)
    t = np.linspace(0.0, 1.0, 101)
    w = 10.0 * np.sin(5.0 * t)
    exact = _linear_exact(-50.0, t, w, 1.0)
    for compile_ in (True, False):
        sim = Simulator(loop_model(loop), solver="rodas4", compile=compile_)
        assert sim.compiled is compile_
        assert sim.method == ("rodas4" if compile_ else "rosenbrock (rodas4 needs a C compiler)")
        r = wingctl.simulate(loop, t, {"w": w}, {"x": 1.0}, simulator=sim)
        assert np.max(np.abs(np.asarray(r.outputs).ravel() - exact)) < 1e-5
    blow_up = one_block_loop(scalar_block("blowup", lambda x, w: x**2 + 0.0 * w))
    sim = Simulator(loop_model(blow_up), solver="rodas4", compile=False)
    with pytest.raises(SimulationError, match=r"the rosenbrock \(rodas4 needs a C compiler\)"):
        wingctl.simulate(
            blow_up, np.linspace(0.0, 2.0, 201), {"w": 0.0}, {"x": 1.0}, simulator=sim
        )


def test_the_compiled_fmax_and_fmin_are_libms_bit_for_bit(tmp_path, monkeypatch):
    """The libraries define fmax and fmin inline (compiler.PROLOGUE); their values must be
    C99's, as the virtual machine computes them: NaN gives the other argument, and of two
    equal zeros the second."""
    monkeypatch.setenv("WINGCTL_CACHE", str(tmp_path))
    monkeypatch.delenv("WINGCTL_NO_COMPILE", raising=False)
    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    f = ca.Function("t_minmax", [a, b], [ca.fmax(a, b), ca.fmin(a, b)])
    (cf,), compiled = compile_functions([f], "t_minmax")
    assert compiled
    nan = float("nan")
    pairs = [(1.0, 2.0), (2.0, 1.0), (nan, 1.0), (1.0, nan), (-0.0, 0.0), (0.0, -0.0)]
    pairs += [(-np.inf, 3.0), (nan, nan)]
    for x, y in pairs:
        for got, want in zip(cf(x, y), f(x, y), strict=True):
            g, w = float(got), float(want)
            assert (np.isnan(g) and np.isnan(w)) or (g == w and np.signbit(g) == np.signbit(w))
