"""The compiled path's grouping of samples, its failure report and its exactness."""

import warnings

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scalar_blocks import one_block_loop, scalar_block

import wingctl
from wingctl.blocks import Block
from wingctl.disturbances import gusts
from wingctl.errors import SimulationError
from wingctl.observers.covariance import (
    covariance_from_states,
    covariance_to_states,
    smallest_covariance_eigenvalue,
    smallest_eigenvalue,
)
from wingctl.params import STEP_TEST
from wingctl.sim import Simulator
from wingctl.sim.samples import AFFINE_TOL, affine_kinks, batch_calls, sample_groups
from wingctl.system import loop_model


def _tile(groups, N):
    """The groups cover [0, N) once, in order."""
    k = 0
    for start, size, _ in groups:
        assert start == k
        k += size
    assert k == N


def test_constant_stretches_become_affine_groups_and_curves_piecewise_ones():
    N = 1000
    t = np.arange(N + 1) * 0.01
    u = np.where(t < 4.0, 0.0, np.sin(t))  # constant, then curved from sample 400
    U = u[None, :]
    jump = np.zeros(N + 1, bool)
    groups = sample_groups(jump, (1, 4, 16), affine_kinks(U), (256,))
    _tile(groups, N)
    for start, size, affine in groups:
        inner = affine_kinks(U)[start + 1 : start + size]
        if affine:
            assert size == 256 and not inner.any()  # no slope change inside
        else:
            assert size in (1, 4, 16)
    assert groups[groups[:, 2] == 1, :2].tolist() == [[0, 256]]  # 256..400 holds no other


def test_groups_end_at_jumps_whatever_the_input():
    N = 700
    jump = np.zeros(N + 1, bool)
    jump[[300, 301, 650]] = True
    groups = sample_groups(jump, (1, 4, 16), np.zeros(N + 1, bool), (256,))
    _tile(groups, N)
    edges = {s for s, _, _ in groups} | {N}
    assert {300, 301, 650} <= edges  # the solver restarts at every jump


@settings(max_examples=200, deadline=None)
@given(
    N=st.integers(1, 1500),
    seed=st.integers(0, 2**31 - 1),
    p_jump=st.sampled_from([0.0, 0.002, 0.05, 0.9]),
    p_kink=st.sampled_from([0.0, 0.002, 0.05, 0.9]),
)
def test_groups_are_greedy_the_largest_that_fits_from_left_to_right(N, seed, p_jump, p_kink):
    """The grouping's rule, checked group by group: the groups tile the run, none crosses
    a jump, an affine group holds no kink, and each group is the largest allowed at its
    start (an affine one first, else the largest piecewise shape that fits its run)."""
    rng = np.random.default_rng(seed)
    jump, kink = rng.random((2, N + 1)) < np.array([[p_jump], [p_kink]])
    jump[[0, N]] = kink[[0, N]] = False
    groups = sample_groups(jump, (1, 4, 16), kink, (64, 256))
    _tile(groups, N)
    cuts = [0, *np.flatnonzero(jump[1:N]) + 1, N]
    for start, size, affine in groups:
        end = cuts[int(np.searchsorted(cuts, start, side="right"))]
        assert start + size <= end  # within its run

        fits = [start + G <= end and not kink[start + 1 : start + G].any() for G in (64, 256)]
        if affine:
            assert fits[(64, 256).index(size)] and not (size == 64 and fits[1])
        else:
            assert not any(fits)
            assert size == max(G for G in (1, 4, 16) if start + G <= end)


def test_a_call_takes_consecutive_groups_of_one_shape_up_to_its_batch_size():
    a, b = (16, False), (256, True)
    keys = [a, a, a, b, b, b, a]
    assert batch_calls(keys, {a: 2, b: 2}) == [(0, 2), (2, 3), (3, 5), (5, 6), (6, 7)]
    assert batch_calls(keys, {a: 64, b: 1}) == [(0, 3), (3, 4), (4, 5), (5, 6), (6, 7)]
    assert batch_calls([], {a: 2}) == []


def test_a_rounded_ramp_is_affine_and_a_bent_one_is_not():
    ramp = np.linspace(0.2, -0.7, 801)[None, :]
    assert not affine_kinks(ramp).any()
    k = np.arange(801.0)
    scale = 0.9  # the ramp's range, larger than its magnitude
    # a parabola's second difference is twice its coefficient, at every sample
    assert affine_kinks(ramp + 0.05 * AFFINE_TOL * scale * k**2)[1:-1].sum() == 0
    assert affine_kinks(ramp + 5.0 * AFFINE_TOL * scale * k**2)[1:-1].all()


def test_affine_groups_agree_with_python_controls_own_integration(params):
    """A run of constant stretches and one-sample ramps (the paper's steps) on affine
    groups against python-control's LSODA at tight tolerances: the affine input is the
    samples' interpolant, so they differ by the solvers' tolerances only."""
    t = np.linspace(0.0, 12.0, 1201)
    alpha = gusts.schedule(t, STEP_TEST.alpha_schedule)
    loop = wingctl.closed_loop(params)
    u = {"F_ref": params.F_ref, "alpha": alpha}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", wingctl.SaturationWarning)
        fast = wingctl.simulate(loop, t, u, "trim")
    assert fast.stats["affine_groups"] >= 3
    x0 = fast.states[:, 0]
    U = np.array([np.broadcast_to(u.get(k, 0.0), t.shape) for k in loop.input_labels])
    ref = ct.input_output_response(
        loop, t, U, x0, solve_ivp_method="LSODA", solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12}
    )
    iF = loop.output_labels.index("F_l")
    # rtol 1e-6 on states of size ~1 and a lift of 0.2 N: 1e-6 N is the tolerance's scale
    assert np.max(np.abs(fast.outputs[iF] - ref.outputs[iF])) < 1e-6


def _blow_up() -> Block:
    """x' = x^2: from x(0) = 1 it reaches infinity at t = 1 s."""
    return scalar_block("blowup", lambda x, w: x**2 + 0.0 * w)


def test_a_failed_integration_is_an_error_with_its_time_span():
    """The compiled function reports a failure only by a return code; before it was read,
    a blow-up ran on with garbage states (and took 10,000 steps per failed interval)."""
    blk = _blow_up()
    t = np.linspace(0.0, 2.0, 201)
    with pytest.raises(SimulationError, match=r"integrator failed between t = [0-9.]+ and"):
        wingctl.simulate(blk, t, {"w": 0.0}, {"x": 1.0})


def test_a_diverging_state_is_an_error_at_the_time_it_passes_the_bound():
    """x' = 40 x grows smoothly (the integrator follows it) past 1e9 times its scale 1 at
    t = ln(1e9) / 40 = 0.518 s: the engine stops there and names the state."""
    blk = scalar_block("growth", lambda x, w: 40.0 * x + 0.0 * w)
    t = np.linspace(0.0, 2.0, 2001)
    with pytest.raises(SimulationError, match=r"state 'x' diverged") as info:
        wingctl.simulate(blk, t, {"w": 0.0}, {"x": 1.0})
    assert info.value.t_stop == pytest.approx(np.log(1e9) / 40.0, abs=1e-3)


def test_a_state_beyond_the_bound_between_batch_ends_is_an_error_at_its_first_sample():
    """x' = w, w = A sin(2 pi t / T) for t < T = 0.2 s, then 0: x = A T / (2 pi)
    (1 - cos(2 pi t / T)) rises to 2e9 and falls back to 0 by t = T, passing 1e9 (the
    bound, scale 1) at t = T / 4 = 0.05 s.  The whole excursion lies inside the first
    batch of groups, whose last state is back below the bound: the engine stops early
    only on a batch's last state, so the check of every sample must find it."""
    blk = scalar_block("spike", lambda x, w: w)
    T, A = 0.2, 2e9 * np.pi / 0.2
    t = np.linspace(0.0, 1.0, 1001)
    w = np.where(t < T, A * np.sin(2.0 * np.pi * t / T), 0.0)
    with pytest.raises(SimulationError, match=r"state 'x' diverged") as info:
        wingctl.simulate(blk, t, {"w": w}, {"x": 0.0})
    assert info.value.t_stop == pytest.approx(T / 4.0, abs=2e-3)


@settings(max_examples=80, deadline=None)
@given(
    n=st.integers(1, 4),
    N=st.integers(1, 400),
    seed=st.integers(0, 2**31 - 1),
    noise=st.sampled_from([0.0, 1e-3, 1.0]),
    shift=st.sampled_from([0.0, 0.5]),
    rest=st.sampled_from([0.0, 0.3]),
    spread=st.sampled_from([1.0, 1e3]),
)
def test_smallest_eigenvalue_is_eigvalsh_exactly(n, N, seed, noise, shift, rest, spread):
    """Exact value and first index, also where the series rests (ties) and where it moves
    along a large eigenvalue far above the smallest (the screening's hard cases)."""
    rng = np.random.default_rng(seed)
    A, B = rng.normal(size=(2, n, n))
    s = np.linspace(0.0, 1.0, N)
    s = np.where(s < rest, 0.0, s)[:, None, None]  # at rest over the first part: ties
    X = A + np.sin(7.0 * s) * B + noise * rng.normal(size=(N, n, n))
    S = X @ np.swapaxes(X, 1, 2) - shift * np.eye(n)
    v = np.zeros(n)
    v[0] = 1.0
    S = S + (spread - 1.0) * (1.0 + np.cos(3.0 * s)) * np.outer(v, v)
    S = covariance_from_states(covariance_to_states(S))  # exactly symmetric
    lam = np.linalg.eigvalsh(S)[:, 0]
    value, k = smallest_eigenvalue(S, stride=8)
    assert value == lam.min() and k == int(np.argmin(lam))
    # the same from the unique entries (the EKF's covariance states)
    assert smallest_covariance_eigenvalue(covariance_to_states(S), stride=8) == (value, k)


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(1, 7), seed=st.integers(0, 2**31 - 1), gap=st.sampled_from([0.0, 1e-14, 1e-6])
)
def test_the_screening_certifies_only_matrices_above_the_shift(n, seed, gap):
    """_certainly_above never says lambda_min > mu wrongly, also for a gap at rounding
    level and for singular shifted matrices (gap 0), and says it where the gap is clear."""
    from wingctl.observers.covariance import _certainly_above

    rng = np.random.default_rng(seed)
    Q = np.linalg.qr(rng.normal(size=(64, n, n)))[0]
    lam = np.sort(rng.uniform(0.0, 1e3, size=(64, n)), axis=1)
    mu = 0.37
    lam = lam - lam[:, :1] + mu + gap  # smallest eigenvalue mu + gap, the others spread
    S = Q @ (lam[:, :, None] * np.swapaxes(Q, 1, 2))
    S = 0.5 * (S + np.swapaxes(S, 1, 2))
    ok = _certainly_above(covariance_to_states(S), mu)
    exact = np.linalg.eigvalsh(S)[:, 0]
    assert np.all(exact[ok] > mu)
    if gap == 0.0:
        assert not ok.any()
    if gap == 1e-6 and n <= 3:  # far above the margin 8 n^2 eps ||S||_F ~ 1e-10
        assert ok.all()


def test_loops_of_one_structure_share_compiled_functions_but_not_results(params):
    """The per-process memo keys on the equations, not the parameter values (run-time)."""
    stiff = params.replace(E_w=1.3 * params.E_w)
    a, b = (Simulator(loop_model(wingctl.closed_loop(p))) for p in (params, stiff))
    assert a._signals is b._signals  # one compiled library for both
    c = Simulator(loop_model(wingctl.observer_test_loop(params)))
    assert c._signals is not a._signals  # another structure, other functions
    t = np.linspace(0.0, 2.0, 201)
    runs = [
        wingctl.simulate(wingctl.closed_loop(p), t, {"F_ref": p.F_ref, "alpha": 0.05}, "trim")
        for p in (params, stiff)
    ]
    # the loop holds the lift, so the curvature ends alike; a stiffer tail needs more pressure
    P = [r.states[list(r.state_labels).index("actuator_P")][-1] for r in runs]
    assert P[1] > P[0] + 1e3  # Pa


def test_a_simulator_runs_at_its_own_tolerance_and_refuses_another():
    """A Simulator is compiled for its rtol: simulate without rtol uses it (before, a
    simulator of rtol 1e-8 silently gave way to a new one at the default 1e-6), and a
    different rtol or solver asked with it is an error, not a hidden recompilation."""
    blk = scalar_block("decay", lambda x, w: -50.0 * x + w)
    loop = one_block_loop(blk)
    t = np.linspace(0.0, 1.0, 101)
    inputs = {"w": np.sin(20.0 * t)}
    sim = Simulator(loop_model(loop), rtol=1e-9)
    own = wingctl.simulate(loop, t, inputs, {"x": 1.0}, simulator=sim)
    fresh = wingctl.simulate(loop, t, inputs, {"x": 1.0}, rtol=1e-9)
    coarse = wingctl.simulate(loop, t, inputs, {"x": 1.0}, rtol=1e-4)
    np.testing.assert_array_equal(own.outputs, fresh.outputs)
    assert np.max(np.abs(own.outputs - coarse.outputs)) > 0.0
    with pytest.raises(ValueError, match=rf"simulator runs solver='{sim.solver}' at rtol=1e-09"):
        wingctl.simulate(loop, t, inputs, {"x": 1.0}, rtol=1e-6, simulator=sim)
    with pytest.raises(ValueError, match=r"solver='scipy'"):
        wingctl.simulate(loop, t, inputs, {"x": 1.0}, solver="scipy", simulator=sim)


def test_a_simulator_of_another_loop_is_an_error():
    """The simulator's equations run with the system's labels: another loop's would give
    wrong numbers under the right names."""
    sim = Simulator(loop_model(one_block_loop(scalar_block("a", lambda x, w: -x + w))))
    other = one_block_loop(scalar_block("b", lambda x, w: -x + w))
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ValueError, match=r"simulator was built for another loop \(blocks \['a'\]"):
        wingctl.simulate(other, t, {"w": 0.0}, {"x": 1.0}, simulator=sim)
