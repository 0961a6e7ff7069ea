"""Nonlinear simulation of the sampled loop: the plant continuous, the controller digital.

:func:`simulate_sampled` runs :func:`~wingctl.sampled.loop.sampled_loop`'s
one-period map over every sample instant ``t_k = t[0] + k T`` inside ``t``, as
one CasADi ``mapaccum`` call (a 60 s run at 100 Hz: 6000 periods in about
1 s).  The plant (actuator, wing of the wing's ``hydro``, e-skin g theta + b)
is integrated between the instants with the held command applied
``latency_s`` after its sample; the e-skin and the pressure sensor are read at
the instants.  The response is reported at the instants, with the signal names
of :func:`wingctl.simulate` on :func:`wingctl.closed_loop` (plus
``P_cmd_applied``, the command the actuator holds just after t_k).

Inputs on ``t`` are read at the instants: alpha and F_ref linearly
interpolated (alpha is also linear within each period), the e-skin noise
(rad; NaN: a dropped sample) taken at the last grid point at or before each
instant.  Noise made for the continuous loop on a grid of step dt has variance
R/dt; for the sampled filter's R_d = R f_s give it on a grid of step T
(``wingctl.eskin_noise(t, ..., rate=f_s)``).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..blocks.base import resolve
from ..errors import CovarianceWarning, SignalError, SimulationError
from ..observers.covariance import covariance_from_states
from ..params import WingParams
from ..sim import Response
from .loop import OUTPUTS, SampledLoop, sampled_loop
from .sampling import Sampling, check_sampling

__all__ = ["sample_times", "simulate_sampled"]

#: A run whose scaled state exceeds this (state / its typical size) has diverged.
DIVERGENCE_BOUND = 1e8


def sample_times(t, sampling: Sampling) -> np.ndarray:
    """The sample instants ``t[0] + k T`` within ``[t[0], t[-1]]`` (s)."""
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)):
        raise SignalError("t must be a 1-D array of at least two strictly increasing times")
    n = math.floor((t[-1] - t[0]) * sampling.rate_hz + 1e-9)
    if n < 1:
        raise SignalError(
            f"t spans {t[-1] - t[0]:g} s, less than one sample period {sampling.period_s:g} s"
        )
    return t[0] + np.arange(n + 1) * sampling.period_s


def _on(t, v, name: str, tk) -> np.ndarray:
    v = np.asarray(v, float)
    if v.ndim == 0:
        return np.full(tk.size, float(v))
    if v.shape != t.shape:
        raise SignalError(f"{name} has shape {v.shape}; expected a scalar or one value per t")
    if not np.all(np.isfinite(v)):
        raise SignalError(f"{name} is not finite everywhere")
    return np.interp(tk, t, v)


def simulate_sampled(
    params: WingParams | None,
    sampling: Sampling,
    t,
    alpha,
    F_ref=None,
    *,
    eskin_scale: float = 1.0,
    eskin_bias: float = 0.0,
    noise=None,
    x0="trim",
    Q=None,
    R: float | None = None,
    observer_hydro: str = "quasi-steady",
    loop: SampledLoop | None = None,
    controller_params: np.ndarray | None = None,
    check_rate: bool = True,
    plant: WingParams | None = None,
) -> Response:
    """Simulate the sampled, delayed, possibly miscalibrated loop (module notes).

    Parameters
    ----------
    params : WingParams or None
        The wing and the design (default: the paper's).
    sampling : Sampling
        Rate f_s (Hz) and latency (s).
    t : array_like
        Increasing times, s, on which the inputs are given; the response is on
        the sample instants inside them.
    alpha : float or array_like
        Angle of attack, rad (scalar or one value per t).
    F_ref : float or array_like, optional
        Lift reference, N (default ``params.F_ref``).
    eskin_scale, eskin_bias : float
        E-skin scale g (dimensionless, (0, 10]) and bias b (rad).
    noise : array_like, optional
        E-skin noise on t, rad (NaN: dropped sample); default none.
    x0 : "trim" or array_like
        Initial loop state (:attr:`SampledLoop.state_labels`); "trim": the sampled
        loop's own fixed point at the first inputs (:meth:`SampledLoop.trim`).
    Q, R, observer_hydro
        Observer tuning and belief (see :func:`~wingctl.sampled.controller_step`).
    loop : SampledLoop, optional
        A loop built before (:func:`~wingctl.sampled.loop.sampled_loop`), reused.
    controller_params : ndarray, optional
        The controller's parameter vector (``SampledController.params_with``).
    check_rate : bool
        Refuse a rate below :func:`~wingctl.sampled.min_sample_rate`.
    plant : WingParams, optional
        The real wing when it differs from the design's (same ``hydro``): its
        actuator and wing parameters drive the plant, ``params`` the controller.

    Returns
    -------
    Response
        Outputs :data:`~wingctl.sampled.loop.OUTPUTS`, inputs ``F_ref``, ``alpha``,
        ``theta_noise``, states the loop's; ``min_covariance_eigenvalue`` of the
        prior covariance; ``stats`` with the sampling.

    Raises
    ------
    ParameterError
        Bad sampling, scale or bias.
    SignalError
        Bad time grid or inputs.
    SimulationError
        A state diverged (beyond 1e8 times its typical size) or became non-finite.
    """
    p = resolve(params)
    if check_rate:
        check_sampling(sampling, p)
    if loop is None:
        loop = sampled_loop(p, sampling, Q=Q, R=R, observer_hydro=observer_hydro)
    elif loop.sampling != sampling:
        raise ValueError(f"loop built for {loop.sampling}, asked for {sampling}")
    t = np.asarray(t, float)
    tk = sample_times(t, sampling)
    a = _on(t, alpha, "alpha", tk)
    F = _on(t, p.F_ref if F_ref is None else F_ref, "F_ref", tk)
    if noise is None:
        nz = np.zeros(tk.size)
    else:
        nv = np.asarray(noise, float)
        if nv.shape != t.shape:
            raise SignalError(f"noise has shape {nv.shape}; expected one value per t")
        nz = nv[np.clip(np.searchsorted(t, tk + 1e-12 * sampling.period_s, "right") - 1, 0, None)]
    valid = np.isfinite(nz).astype(float)
    pp = loop.plant_params(eskin_scale, eskin_bias, plant)
    pc = loop.controller.p if controller_params is None else np.asarray(controller_params, float)
    if isinstance(x0, str):
        if x0 != "trim":
            raise SignalError(f"x0 must be 'trim' or an array, got {x0!r}")
        X0 = loop.trim(float(F[0]), float(a[0]), pp, pc)
    else:
        X0 = np.asarray(x0, float)
        if X0.shape != (len(loop.state_labels),):
            raise SignalError(f"x0 has shape {X0.shape}; the loop has {len(loop.state_labels)}")
    w = loop.inputs(F, a, np.r_[a[1:], a[-1]], np.where(valid > 0, nz, 0.0), valid)
    Xs, Y = loop.step.mapaccum("sampled_run", tk.size)(X0, w, pp, pc)
    X = np.hstack([X0[:, None], np.array(Xs, float)[:, :-1]])
    Y = np.array(Y, float)
    _check(loop, tk, X)
    Y[OUTPUTS.index("theta_meas"), valid == 0] = np.nan
    U = np.vstack([F, a, nz])
    r = Response(
        tk,
        Y,
        X,
        U,
        issiso=False,
        output_labels=list(OUTPUTS),
        input_labels=["F_ref", "alpha", "theta_noise"],
        state_labels=loop.state_labels,
        sysname="sampled_loop",
        title=f"Sampled loop ({sampling.describe()})",
        return_x=True,
    )
    r.findings = []
    r.saturation = None
    r.stats = {"sampling": sampling, "periods": int(tk.size), "substeps": loop.substeps}
    r.min_covariance_eigenvalue = _min_eig(loop, X)
    if r.min_covariance_eigenvalue <= 0.0:
        warnings.warn(
            f"the sampled EKF's covariance lost positive definiteness (smallest eigenvalue "
            f"{r.min_covariance_eigenvalue:.3g})",
            CovarianceWarning,
            stacklevel=2,
        )
    return r


def _check(loop: SampledLoop, tk, X) -> None:
    scaled = np.abs(X) / loop.scales()[:, None]
    bad = ~np.isfinite(scaled) | (scaled > DIVERGENCE_BOUND)
    if bad.any():
        k = int(np.flatnonzero(bad.any(axis=0))[0])
        i = int(np.flatnonzero(bad[:, k])[0])
        raise SimulationError(
            f"the loop diverged: state {loop.state_labels[i]!r} = {X[i, k]:.3g}",
            float(tk[k]),
            "sampled_loop",
        )


def _min_eig(loop: SampledLoop, X) -> float:
    c = loop.controller
    n = c.n_estimates
    a = len(loop.plant_labels) + n
    S = covariance_from_states(X[a : a + n * (n + 1) // 2].T)
    return float(np.linalg.eigvalsh(S).min())
