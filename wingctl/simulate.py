"""Stiff-aware simulation of wingctl systems on top of python-control.

The wing's fast pole sits near -260 rad/s and the observer's near -600
rad/s: python-control's default RK45 needs ~10^5 steps for a minute of
simulated time.  :func:`simulate` defaults to LSODA (which switches to BDF
when the problem is stiff), scales the absolute tolerance per state (Pa,
rad, covariance entries...), accepts inputs by signal name and turns solver
failures into exceptions carrying where the solver stopped.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import control as ct
import numpy as np

from ._solvers import check_fast_options, raise_if_failed, solve_fast, solve_flat
from .checks import check_inputs, check_response, guarded_response
from .errors import SignalError, SimulationError

__all__ = ["SimulationError", "simulate", "state_scales"]


#: Typical magnitude of each kind of state (by the state's own name, after the
#: block prefix), used to scale the absolute tolerance: atol = rtol * scale.
_STATE_SCALE = {
    "P": 1e4,  # Pa
    "theta": 1.0,  # rad
    "theta_dot": 1.0,  # rad/s
    "theta_hat": 1.0,
    "theta_dot_hat": 1.0,
    # alpha_hat feeds the lift inversion (theta_ref moves 1.55 rad per rad of it): at
    # scale 1 LSODA's global error in it reached 1.1e-6 rad on the +-5 deg steps; at
    # 0.1 it stays below 3e-7 rad for no measurable cost (benchmarks/run.py)
    "alpha_hat": 0.1,
    "P_i": 1e4,  # Pa (PI integral action)
    "integral": 1.0,  # rad s (an integrator on the curvature error)
}
_COVARIANCE_SCALE = 1e-6


def state_scales(system: ct.InputOutputSystem) -> np.ndarray:
    """Typical magnitude of each state of ``system`` (for tolerances and scaling)."""
    out = np.ones(system.nstates)
    for i, label in enumerate(system.state_labels):
        base = label
        for sub in getattr(system, "syslist", []):
            prefix = sub.name + "_"
            if label.startswith(prefix):
                base = label[len(prefix) :]
                break
        if base.startswith("Sigma_"):
            out[i] = _COVARIANCE_SCALE
        else:
            out[i] = _STATE_SCALE.get(base, 1.0)
    return out


#: A state beyond this many times its typical size means the run diverged.
DIVERGENCE_BOUND = 1e9


def _divergence_event(scales: np.ndarray):
    """Terminal solve_ivp event: some state left +-DIVERGENCE_BOUND * scale or went NaN.

    LSODA does not fail on a finite-time blow-up (it shrinks its step forever),
    so divergence is detected explicitly and reported as a SimulationError.
    """
    inv = 1.0 / scales

    def event(t, x):
        r = np.abs(x) * inv
        value = DIVERGENCE_BOUND - r.max() if np.all(np.isfinite(r)) else -1.0
        if value <= 0.0 and t < event.t_diverged:
            event.t_diverged = float(t)
        return value

    event.terminal = True
    event.t_diverged = np.inf
    return event


def _input_array(system: ct.InputOutputSystem, t: np.ndarray, inputs: Any) -> np.ndarray:
    labels = list(system.input_labels)
    if isinstance(inputs, Mapping):
        unknown = [k for k in inputs if k not in labels]
        if unknown:
            raise SignalError(
                f"unknown input(s) {unknown} for {system.name!r}; its inputs are {labels}"
            )
        missing = [k for k in labels if k not in inputs and not k.endswith("_noise")]
        if missing:
            raise SignalError(
                f"missing input(s) {missing} for {system.name!r} (only *_noise "
                "inputs default to zero)"
            )
        U = np.zeros((len(labels), t.size))
        for i, k in enumerate(labels):
            v = np.asarray(inputs.get(k, 0.0), dtype=float)
            if v.ndim == 0:
                U[i] = v
            elif v.shape == t.shape:
                U[i] = v
            else:
                raise SignalError(
                    f"input {k!r} has shape {v.shape}; expected a scalar or "
                    f"one value per time point ({t.size})"
                )
    else:
        U = np.asarray(0.0 if inputs is None else inputs, dtype=float)
        U = np.broadcast_to(
            U.reshape(-1, 1) if U.ndim == 1 and U.size == len(labels) and U.size != t.size else U,
            (len(labels), t.size),
        ).copy()
    for i, k in enumerate(labels):
        # NaN in a noise input is a sensor dropout (documented); anything else is an error
        allowed = np.isnan(U[i]) if k.endswith("_noise") else np.zeros(t.size, bool)
        bad = np.flatnonzero(~np.isfinite(U[i]) & ~allowed)
        if bad.size:
            raise SignalError(
                f"input {k!r} = {float(U[i, bad[0]])!r} is not finite at t = {t[bad[0]]:g} s"
            )
    return U


def _initial_state(
    system: ct.InputOutputSystem, x0: Any, t: np.ndarray, U: np.ndarray
) -> np.ndarray:
    if isinstance(x0, str):
        if x0 != "trim":
            raise SignalError(f"initial_state must be an array, a mapping or 'trim', got {x0!r}")
        trim_fn = getattr(system, "trim_state", None)
        if trim_fn is None:
            raise SignalError(
                f"system {system.name!r} has no trim; 'trim' initial states "
                "are available for the systems built by wingctl.loops"
            )
        u0 = dict(zip(system.input_labels, U[:, 0], strict=True))
        return np.asarray(trim_fn(u0), dtype=float)
    if isinstance(x0, Mapping):
        labels = list(system.state_labels)
        default = getattr(system, "default_state", None)
        out = np.array(default(), dtype=float) if default else np.zeros(len(labels))
        for k, v in x0.items():
            if k not in labels:
                raise SignalError(f"unknown state {k!r} of {system.name!r}; states: {labels}")
            out[labels.index(k)] = float(v)
        return out
    x = np.asarray(x0, dtype=float)
    if x.ndim == 0:
        return np.full(system.nstates, float(x))
    if x.shape != (system.nstates,):
        raise SignalError(
            f"initial_state has shape {x.shape}; {system.name!r} has "
            f"{system.nstates} states {list(system.state_labels)}"
        )
    return x.copy()


def simulate(
    system: ct.InputOutputSystem,
    t,
    inputs: Any = None,
    initial_state: Any = 0.0,
    *,
    method: str = "LSODA",
    rtol: float = 1e-6,
    atol: float | np.ndarray | None = None,
    max_step: float | None = None,
    t_eval=None,
    fast: bool = False,
    **solve_ivp_kwargs,
) -> ct.TimeResponseData:
    """Simulate a wingctl (or any python-control) system with a stiff-capable solver.

    Parameters
    ----------
    system : control.InputOutputSystem
        A block or loop, e.g. :func:`wingctl.open_loop`.
    t : array_like
        Strictly increasing time points, s.  Inputs are given (and linearly
        interpolated) on these points; outputs are returned on them unless
        ``t_eval`` says otherwise.
    inputs : mapping or array_like, optional
        Either ``{signal name: scalar or array over t}`` (every input must be
        given, except ``*_noise`` inputs which default to zero), or an array
        of shape (ninputs, len(t)) / (ninputs,) as python-control takes.
    initial_state : array_like, mapping or "trim"
        Initial state vector; ``{state label: value}`` (the others from the
        system's ``default_state()``: zero, the observer's covariance at P0); or
        ``"trim"``: the steady state for the first input sample (systems built
        by :mod:`wingctl.loops`).
    method : str
        ``scipy.integrate.solve_ivp`` method; LSODA by default.
    rtol : float
        Relative tolerance (default 1e-6: the lift is then accurate to about
        2e-6 N.  Linear interpolation of a smooth input sampled at 0.01 s
        already errs by ~1e-5 of its amplitude; tighter tolerances only make
        LSODA resolve every interpolation kink, 10-30 times slower).
    atol : float or array, optional
        Absolute tolerance; default ``rtol`` times each state's typical size
        (:func:`state_scales`).
    max_step : float, optional
        Largest solver step, s.  Default: the spacing of ``t``, so that input
        changes between samples are never stepped over.
    t_eval : array_like, optional
        Output times (default ``t``).
    fast : bool
        False (default): for loops of :mod:`wingctl.loops`, the system's own
        python-control right-hand side and outputs integrated by ODEPACK's LSODA
        (``scipy.integrate.odeint``, with the loop's exact Jacobian), which
        gives what ``ct.input_output_response`` gives on the same system
        (tested) several times faster; for other systems,
        ``ct.input_output_response`` itself.  True: the loop compiled with
        numba and integrated by an adaptive Radau IIA method that steps on the
        input grid
        (:mod:`wingctl.fast`): about 10 times faster than the normal path on
        the paper's scenarios and 30 times with e-skin noise (60 s: 0.36 s
        against 10 s), with the same ``rtol``/``atol`` and an error ~10 times
        smaller than LSODA's (``benchmarks/run.py``).  Only for
        loops of wingctl's blocks, and without ``method``, ``max_step`` or
        other solve_ivp options.  The first call in a fresh install compiles
        (~20 s, cached on disk).
    **solve_ivp_kwargs
        Passed to ``solve_ivp`` (e.g. ``jac``).  A terminal divergence event is
        always added: a state beyond ``DIVERGENCE_BOUND`` times its typical
        size, or a non-finite state, stops the run with a SimulationError.

    Returns
    -------
    control.TimeResponseData
        With named signals: ``response.outputs``, ``response.states``,
        ``response.inputs`` and e.g. ``response.to_pandas()``.

    Raises
    ------
    SimulationError
        If the solver fails, with its message and the time it reached, or an
        output is non-finite where no sensor dropout explains it.
    SignalError
        (a ValueError) for unknown/missing inputs, non-finite inputs, a bad time
        grid or a bad initial state.
    ParameterError
        For a loop's alpha beyond pi/2 rad, a pressure command outside
        [P_min, P_max] or dropouts a controller cannot handle
        (:func:`wingctl.checks.check_inputs`).

    Warns
    -----
    SaturationWarning
        A lift reference the wing could not reach at the angle of attack
        (``response.saturation`` has the details).
    CovarianceWarning
        An observer covariance that is not positive definite at some time
        (``response.min_covariance_eigenvalue`` is the smallest eigenvalue).

    Examples
    --------
    >>> import numpy as np, wingctl
    >>> sys = wingctl.open_loop()
    >>> t = np.linspace(0.0, 10.0, 101)
    >>> r = wingctl.simulate(sys, t, {"P_cmd": 53582.0, "alpha": 0.0}, "trim")
    >>> round(float(r.outputs[1, -1]), 3)   # F_l, N
    0.2
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0.0) or not np.all(np.isfinite(t)):
        raise SignalError("t must be a 1-D array of at least two strictly increasing times")
    U = _input_array(system, t, inputs)
    check_inputs(system, t, U)  # wingctl.checks: alpha, pressure range, dropouts
    x0 = _initial_state(system, initial_state, t, U)
    if not np.all(np.isfinite(x0)):
        raise SignalError(f"initial state is not finite: {x0}")
    if atol is None:
        atol = rtol * state_scales(system)
    t_out = None if t_eval is None else np.asarray(t_eval, float)
    if fast:
        check_fast_options(method, max_step, solve_ivp_kwargs)
        resp = solve_fast(system, t, U, x0, t_out, rtol, atol)
        check_response(system, resp)  # wingctl.checks: NaN outputs, covariance, saturation
        return resp
    kw = dict(solve_ivp_kwargs)
    kw.update(method=method, rtol=rtol, atol=atol)
    kw["max_step"] = float(np.min(np.diff(t))) if max_step is None else max_step
    scales = state_scales(system)
    user_events = kw.pop("events", None)
    user_events = (
        []
        if user_events is None
        else (list(user_events) if isinstance(user_events, list | tuple) else [user_events])
    )
    diverged = _divergence_event(scales)
    if getattr(system, "flat", False):
        if user_events:
            kw["events"] = user_events
        limits = DIVERGENCE_BOUND * scales
        resp = solve_flat(system, t, U, x0, t if t_out is None else t_out, kw, limits)
    else:
        kw["events"] = [diverged, *user_events]
        resp = guarded_response(  # ct.input_output_response, see wingctl.checks
            system,
            t,
            U,
            x0,
            evaluation_times=t if t_out is None else t_out,
            solve_ivp_kwargs=kw,
            ignore_errors=True,
            return_states=True,
        )
    t_end = t[-1] if t_out is None else t_out[-1]
    raise_if_failed(resp, system, t[0], t_end, x0, scales, diverged.t_diverged, DIVERGENCE_BOUND)
    check_response(system, resp)  # wingctl.checks: NaN outputs, covariance, saturation
    return resp
