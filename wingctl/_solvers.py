"""The two integration paths behind :func:`wingctl.simulate`.

- :func:`solve_flat` (the normal path for loops built by :mod:`wingctl.loops`):
  ``scipy.integrate.solve_ivp`` on the loop's Python kernels, evaluated once
  each per call (:class:`~wingctl.interconnect.FlatInterconnect`), with the
  exact Jacobian from :meth:`FlatInterconnect.jacobian` for the implicit
  methods, and the inputs interpolated exactly as python-control's
  ``input_output_response`` does (linear between samples) but without its
  per-call numpy overhead.  It returns the same ``TimeResponseData``.
- :func:`solve_fast` (``fast=True``): the loop compiled with numba and
  integrated on the input grid by :mod:`wingctl.fast`.
"""

from __future__ import annotations

import warnings
from bisect import bisect_left

import control as ct
import numpy as np
import scipy.integrate

from .errors import SimulationError

__all__ = ["solve_fast", "solve_flat"]

_IMPLICIT = ("LSODA", "BDF", "Radau")
_BOUND_TEXT = "the divergence bound times its typical size"


def _response(system, t, y, x, u, success=True, message=None) -> ct.TimeResponseData:
    """The ``TimeResponseData`` python-control's ``input_output_response`` returns."""
    return ct.TimeResponseData(
        t,
        y,
        x,
        u,
        issiso=system.issiso(),
        output_labels=system.output_labels,
        input_labels=system.input_labels,
        state_labels=system.state_labels,
        sysname=system.name,
        title="Input/output response for " + system.name,
        return_x=True,
        success=success,
        message=message,
    )


def _interpolator(t: np.ndarray, U: np.ndarray):
    """u(t), linear between samples, on plain floats.

    As python-control's input_output_response computes it, except exactly at
    a sample time, where the sample itself is returned.  python-control's
    ``U[k-1] * 0 + U[k] * 1`` would turn a valid sample next to a dropped
    (NaN) one into NaN.  The fast path reads samples the same way.
    """
    T = t.tolist()
    rows = U.tolist()
    last = len(T) - 1

    def ufun(tt: float) -> list[float]:
        i = bisect_left(T, tt)
        i = 1 if i < 1 else (last if i > last else i)
        d = (tt - T[i - 1]) / (T[i] - T[i - 1])
        if d == 1.0:
            return [r[i] for r in rows]
        if d == 0.0:
            return [r[i - 1] for r in rows]
        e = 1.0 - d
        return [r[i - 1] * e + r[i] * d for r in rows]

    return ufun


class _Diverged(Exception):
    def __init__(self, t: float, x: list[float]) -> None:
        super().__init__(t)
        self.t, self.x = t, x


def solve_flat(system, t, U, x0, t_out, kw, limits) -> ct.TimeResponseData:
    """solve_ivp on a flat interconnect (see the module docstring).

    ``limits`` (one per state): a state outside +-limit, or not finite, stops
    the run.  It is checked in the right-hand side, which costs far less than
    a solve_ivp event (evaluated and root-searched at every step).
    """
    ufun = _interpolator(t, U)
    rhs_list = system._rhs_list
    lim = np.asarray(limits, dtype=float).tolist()

    def rhs(tt, x):
        xl = x.tolist()
        for v, b in zip(xl, lim):  # noqa: B905 (same length by construction)
            if not -b < v < b:
                raise _Diverged(tt, xl)
        return rhs_list(xl, ufun(tt))  # odeint and solve_ivp take a list

    kw = dict(kw)
    if kw.get("method") in _IMPLICIT and "jac" not in kw and system.has_jacobian:
        jacobian = system.jacobian

        def jac(tt, x):
            return jacobian(x, ufun(tt))[0]

        kw["jac"] = jac
    try:
        if set(kw) <= _ODEINT_KEYS and kw["method"] == "LSODA":
            soln = _odeint(rhs, t[0], x0, t_out, kw)
        else:
            soln = scipy.integrate.solve_ivp(rhs, (t[0], t[-1]), x0, t_eval=t_out, **kw)
    except _Diverged as exc:
        x = np.array(exc.x)
        worst = int(np.argmax(np.where(np.isfinite(x), np.abs(x) / np.asarray(lim), np.inf)))
        raise SimulationError(
            f"state {system.state_labels[worst]!r} diverged (beyond {lim[worst]:g}, "
            f"{_BOUND_TEXT}, or not finite)",
            float(exc.t),
            system.name,
        ) from None
    out_list = system._out_list
    u = np.empty((system.ninputs, soln.t.size))
    y = np.empty((system.noutputs, soln.t.size))
    for i, (tt, x) in enumerate(zip(soln.t.tolist(), soln.y.T.tolist(), strict=True)):
        ui = ufun(tt)
        u[:, i] = ui
        y[:, i] = out_list(x, ui)
    if soln.success:
        message = None
    elif isinstance(soln, _Solution):
        message = soln.message
    else:
        message = "solve_ivp failed: " + soln.message
    return _response(system, soln.t, y, soln.y, u, soln.success, message)


_ODEINT_KEYS = {"method", "rtol", "atol", "max_step", "jac", "first_step", "min_step"}


def _odeint(rhs, t0, x0, t_out, kw):
    """LSODA through ``odeint``: the same ODEPACK solver as solve_ivp's LSODA, with
    the step loop and the interpolation to output times in compiled code instead
    of Python (solve_ivp spends ~40 us of Python per step)."""
    t_out = np.asarray(t_out, dtype=float)
    start = not (t_out.size and t_out[0] == t0)
    times = np.r_[t0, t_out] if start else t_out
    jac = kw.get("jac")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", scipy.integrate.ODEintWarning)
        X, info = scipy.integrate.odeint(
            rhs,
            x0,
            times,
            Dfun=jac,
            tfirst=True,
            rtol=kw["rtol"],
            atol=kw["atol"],
            hmax=0.0 if not np.isfinite(kw.get("max_step", np.inf)) else kw["max_step"],
            h0=kw.get("first_step") or 0.0,
            hmin=kw.get("min_step") or 0.0,
            mxstep=1_000_000,
            full_output=True,
        )
    ok = info["message"] == "Integration successful."
    if start:
        X = X[1:]
    n = t_out.size
    if not ok:  # keep the output times the solver reached
        n = int(np.searchsorted(t_out, float(np.max(info["tcur"], initial=t0)), side="right"))
    return _Solution(t_out[:n], X[:n].T, ok, "LSODA failed: " + info["message"])


class _Solution:
    def __init__(self, t, y, success, message) -> None:
        self.t, self.y, self.success, self.message = t, y, success, message


def solve_fast(system, t, U, x0, t_out, rtol, atol) -> ct.TimeResponseData:
    """The compiled fast path on the union of the input grid and the output times."""
    from . import fast

    program = fast.compile_system(system)
    grid = t
    if t_out is not None:
        t_out = np.asarray(t_out, dtype=float)
        if t_out.ndim != 1 or np.any(np.diff(t_out) < 0):
            raise ValueError("t_eval must be a 1-D array of increasing times")
        if t_out.size and (t_out[0] < t[0] or t_out[-1] > t[-1]):
            raise ValueError(f"t_eval must lie within [{t[0]:g}, {t[-1]:g}] s")
        grid = np.union1d(t, t_out)
    if grid is t:
        Ug = U
    else:
        # inputs are linear between samples, so extra grid points do not change them
        Ug = np.array([np.interp(grid, t, row) for row in U])
    res = fast.integrate(
        program,
        grid,
        Ug,
        x0,
        rtol,
        np.broadcast_to(np.asarray(atol, float), x0.shape),
        name=system.name,
        state_labels=list(system.state_labels),
    )
    if t_out is None:
        return _response(system, grid, res.outputs, res.states, Ug)
    idx = np.searchsorted(grid, t_out)
    return _response(system, t_out, res.outputs[:, idx], res.states[:, idx], Ug[:, idx])


def check_fast_options(method, max_step, solve_ivp_kwargs) -> None:
    """fast=True runs its own integrator: solve_ivp options would be silently ignored."""
    bad = sorted(solve_ivp_kwargs)
    if method != "LSODA":
        bad.insert(0, "method")
    if max_step is not None:
        bad.insert(0, "max_step")
    if bad:
        raise ValueError(
            f"fast=True integrates with its own Radau method; it does not take {bad} "
            "(use fast=False for solve_ivp options)"
        )


def raise_if_failed(resp, system, t_start, t_end, x0, scales, t_diverged, bound) -> None:
    """SimulationError for a failed or stopped solve_ivp run."""
    if not resp.success:
        t_stop = float(resp.time[-1]) if resp.time.size else float(t_start)
        raise SimulationError(resp.message or "unknown solver failure", t_stop, system.name)
    if resp.time.size == 0 or resp.time[-1] < t_end:
        if np.isfinite(t_diverged):
            t_stop = t_diverged
        else:
            t_stop = float(resp.time[-1]) if resp.time.size else float(t_start)
        x_last = resp.states[:, -1] if resp.time.size else x0
        worst = int(np.argmax(np.where(np.isfinite(x_last), np.abs(x_last) / scales, np.inf)))
        raise SimulationError(
            f"state {system.state_labels[worst]!r} diverged (beyond {bound:g} times "
            f"its typical size {scales[worst]:g}, or not finite)",
            t_stop,
            system.name,
        )
