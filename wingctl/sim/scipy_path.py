"""The scipy path of :func:`wingctl.simulate`: python-control's ``input_output_response``
on the same loop, with a divergence event and the same checks as the compiled path."""

from __future__ import annotations

import control as ct
import numpy as np

from ..errors import SignalError, SimulationError
from .checks import run_checks
from .engine import DIVERGENCE_BOUND, masks_of
from .response import Response, attach_findings, check_outputs, make_response

__all__ = ["divergence_event", "simulate_scipy"]


def divergence_event(scales: np.ndarray):
    """Terminal solve_ivp event: a state beyond DIVERGENCE_BOUND times its typical size, or
    not finite.  LSODA does not fail on a finite-time blow-up (it shrinks its step
    forever), so divergence is detected explicitly."""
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


def simulate_scipy(system, lm, t, U, x0, t_out, rtol, atol, method, kw) -> Response:
    """``ct.input_output_response`` with solve_ivp.

    python-control evaluates an interconnect by sweeping its blocks until the signals
    stop changing, compared with ``==``; a NaN (a dropped sample) never compares equal,
    so it reports an algebraic loop.  Dropped samples are therefore refused here.
    """
    if lm is not None:
        for name in lm.droppable:
            if np.isnan(U[list(system.input_labels).index(name)]).any():
                raise SignalError(
                    f"input {name!r} has dropped (NaN) samples, which python-control's "
                    "interconnect evaluation cannot take (its signal sweep compares values "
                    "with ==); simulate them on the compiled path (solver='rosenbrock')"
                )
    kw = dict(kw)
    kw.update(method=method, rtol=rtol)
    if lm is not None:
        kw["atol"] = rtol * lm.scales if atol is None else atol
        kw.setdefault("max_step", float(np.min(np.diff(t))))
    elif atol is not None:
        kw["atol"] = atol
    t_ev = t if t_out is None else t_out
    scales = lm.scales if lm is not None else np.ones(system.nstates)
    diverged = divergence_event(scales)
    user = kw.pop("events", None)
    kw["events"] = [diverged, *([] if user is None else list(np.atleast_1d(user)))]
    try:
        r = ct.input_output_response(
            system,
            t,
            U,
            x0,
            evaluation_times=t_ev,
            solve_ivp_kwargs=kw,
            return_states=True,
            ignore_errors=True,
        )
    except ValueError as exc:
        raise SimulationError(
            f"the solver failed before the first output time ({exc})", float(t[0]), system.name
        ) from None
    if not r.success or r.time.size == 0 or r.time[-1] < t_ev[-1]:
        t_stop = float(r.time[-1]) if r.time.size else float(t[0])
        if np.isfinite(diverged.t_diverged):
            raise SimulationError(
                f"a state diverged (beyond {DIVERGENCE_BOUND:g} times its typical size, or "
                "not finite)",
                diverged.t_diverged,
                system.name,
            )
        raise SimulationError(str(r.message or "solver stopped early"), t_stop, system.name)
    check_outputs(system, r.time, np.atleast_2d(r.outputs), np.atleast_2d(r.inputs), lm)
    resp = make_response(system, r.time, r.outputs, r.states, r.inputs)
    if lm is not None:
        Uc, M = masks_of(lm, system.input_labels, np.atleast_2d(r.inputs))
        attach_findings(resp, run_checks(lm, resp, np.atleast_2d(r.states), Uc, M, lm.p0))
    return resp
