"""The steady lift error over the angle of attack, with and without control (Fig. 9)."""

from __future__ import annotations

import math

import numpy as np

from ..model.lift import lift_force
from ..model.statics import (
    ControlledSteadyState,
    controlled_steady_state,
    equilibrium_theta,
    full_rejection_range,
)
from ..params import WingParams
from ..system import closed_loop, trim_state
from .metrics import lift_coefficient

__all__ = ["steady_state_sweep"]


def steady_state_sweep(
    params: WingParams | None = None,
    alphas=None,
    F_ref: float | None = None,
    P_hold: float | None = None,
) -> dict[str, np.ndarray]:
    """Steady lift error over alpha with and without control (Fig. 9).

    The closed loop's steady state is exact in closed form: the observer is
    exact at rest, so alpha_hat = alpha and the controller reaches the trim
    when it exists; otherwise the pressure sits at the limit on the
    reference's side (back-calculation keeps the integrator there).
    :func:`wingctl.simulate` of :func:`wingctl.closed_loop` reproduces it
    (tested).  With a leak on the disturbance model (a finite
    ``params.T_alpha``, note L8) alpha_hat is biased towards 0 at rest, so the
    steady states are the closed loop's own (:func:`wingctl.system.trim_state`).

    Parameters
    ----------
    params : WingParams, optional
    alphas : array_like, optional
        Angles of attack, rad; default -15 to 15 deg in 1 deg steps.
    F_ref : float, optional
        Lift reference, N; default ``params.F_ref``.
    P_hold : float, optional
        Pressure of the uncontrolled wing, Pa; default ``params.P_hold``.

    Returns
    -------
    dict of ndarray
        ``alpha`` (rad), ``F_controlled``, ``F_uncontrolled`` (N),
        ``error_controlled``, ``error_uncontrolled`` (N), ``CL_error_controlled``,
        ``CL_error_uncontrolled`` (lift-coefficient errors, see
        :func:`wingctl.studies.metrics.lift_coefficient`), ``P_controlled`` (Pa),
        ``saturated`` (bool), and ``rejection_range`` (rad, 2 values).
    """
    p = WingParams() if params is None else params
    F_ref = p.F_ref if F_ref is None else F_ref
    P_hold = p.P_hold if P_hold is None else P_hold
    alphas = np.radians(np.arange(-15, 16)) if alphas is None else np.asarray(alphas, float)
    if math.isfinite(p.T_alpha):
        states = _loop_steady_states(p, F_ref, alphas)
    else:
        states = [controlled_steady_state(F_ref, a, p) for a in alphas]
    Fc = np.array([s.F_l for s in states])
    Pc = [s.P for s in states]
    sat = [s.saturated for s in states]
    Fu = lift_force(equilibrium_theta(P_hold, alphas, p), alphas, p)
    return {
        "alpha": alphas,
        "F_controlled": Fc,
        "F_uncontrolled": Fu,
        "error_controlled": Fc - F_ref,
        "error_uncontrolled": Fu - F_ref,
        "CL_error_controlled": lift_coefficient(Fc - F_ref, p),
        "CL_error_uncontrolled": lift_coefficient(Fu - F_ref, p),
        "P_controlled": np.array(Pc),
        "saturated": np.array(sat),
        "rejection_range": np.array(full_rejection_range(F_ref, p)),
    }


def _loop_steady_states(p: WingParams, F_ref: float, alphas) -> list:
    """The closed loop's steady states, from the blocks (a leaky observer has no closed form)."""
    loop = closed_loop(p)
    out = []
    names = loop.input_labels
    for a in alphas:
        u = np.zeros(loop.ninputs)
        u[names.index("F_ref")], u[names.index("alpha")] = F_ref, a
        x = trim_state(loop, u)
        y = dict(zip(loop.output_labels, loop.output(0.0, x, u), strict=True))
        P = float(y["P_cmd"])
        sat = P <= p.P_min or P >= p.P_max
        out.append(ControlledSteadyState(float(y["theta"]), P, float(y["F_l"]), float(a), sat))
    return out
