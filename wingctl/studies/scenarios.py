"""The paper's studies (Sec. III) as functions returning runs and metrics.

- :func:`observer_test`: the EKF test (Fig. 7);
- :func:`steps`: +-5 deg steps, controlled vs constant pressure (Fig. 8);
- :func:`steady_state_sweep`: steady lift-coefficient error over alpha (Fig. 9);
- :func:`gust_study`: 1-cosine gusts and the two lift RMSEs (Fig. 10);
- :func:`gust_sensitivity`: how both RMSEs depend on gust amplitude and duration.

Every function takes the wing as ``params`` (default: the paper's) and
returns a :class:`Run` (or a dict of arrays), so the same study can be
repeated for another wing.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..blocks.wing import lag_rest
from ..disturbances.gusts import PAPER_GUSTS, GustFamily, schedule
from ..errors import SaturationWarning
from ..model.lift import lift_force
from ..model.statics import (
    equilibrium_theta,
)
from ..observers.covariance import covariance_from_states
from ..params import OBSERVER_TEST, STEP_TEST, ObserverTestSpec, StepSpec, WingParams
from ..sim import simulate
from ..sim.engine import DEFAULT_SOLVER
from ..system import (
    closed_loop,
    config,
    constant_pressure_loop,
    observer_test_loop,
    part,
)
from .metrics import rmse, settling_time, window_mean
from .steady import steady_state_sweep

__all__ = [
    "Run",
    "gust_sensitivity",
    "gust_study",
    "observer_test",
    "signals",
    "steady_state_sweep",
    "steps",
]


def signals(resp) -> dict[str, np.ndarray]:
    """Every input, output and state of a response by name (``t`` for time).

    Block states keep their interconnect labels (``observer_alpha_hat``, ...).
    """
    out = {"t": np.asarray(resp.time)}
    out.update(zip(resp.input_labels, np.atleast_2d(resp.inputs), strict=True))
    out.update(zip(resp.output_labels, np.atleast_2d(resp.outputs), strict=True))
    if resp.states is not None and len(resp.state_labels):
        out.update(zip(resp.state_labels, np.atleast_2d(resp.states), strict=True))
    return out


@dataclass
class Run:
    """Result of a study: named signals per case and scalar metrics.

    Attributes
    ----------
    name : str
        The study.
    cases : dict of str to dict of ndarray
        ``{case: signals}``, e.g. ``cases["controlled"]["F_l"]``.
    metrics : dict of str to float
        Scalar results (units in the key's documentation of each study).
    info : dict
        Settings of the run (gust family, times, ...).
    """

    name: str
    cases: dict[str, dict[str, np.ndarray]]
    metrics: dict[str, float] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)


def _grid(duration: float, dt: float) -> np.ndarray:
    if not (dt > 0 and duration > dt):
        raise ValueError(f"need 0 < dt < duration, got dt = {dt} s, duration = {duration} s")
    n = round(duration / dt)
    return np.linspace(0.0, n * dt, n + 1)


# -- observer test ------------------------------------------------------------------------
def observer_test(
    params: WingParams | None = None,
    spec: ObserverTestSpec = OBSERVER_TEST,
    dt: float = 0.01,
    solver: str = DEFAULT_SOLVER,
    **observer_kw,
) -> Run:
    """The paper's EKF test: pressure and alpha steps, wrong initial estimate.

    Parameters
    ----------
    params : WingParams, optional
        The wing; default the paper's.
    spec : ObserverTestSpec
        Schedules and initial conditions (default the paper's, with wingctl's
        timing).
    dt : float
        Sample time of inputs and outputs, s.
    solver : str
        The simulation path (default the compiled one; see :func:`wingctl.simulate`).
    **observer_kw
        ``Q``, ``R``, ``P0`` for :func:`wingctl.observer`, and ``observer``
        (``"default"``: the paper's; ``"unsteady"``: the observer given the wing
        in water; see :func:`wingctl.system.gust_loop`).

    Returns
    -------
    Run
        Case ``"observer"``.  Metrics: ``convergence_time_<k>`` (s, until
        |alpha_hat - alpha| < 1e-3 rad for good, from the start and after each
        alpha step), ``alpha_hat_end_<k>`` (rad, at the end of each alpha
        plateau), ``max_alpha_shift_pressure_steps`` (rad, largest change of
        alpha_hat within 5 s of a pressure step), ``min_covariance_eigenvalue``,
        ``max_covariance_asymmetry``, ``alpha_gain_end`` and
        ``alpha_gain_theory`` (sqrt(Q_22 / R), 1/s).
    """
    p = WingParams() if params is None else params
    loop = observer_test_loop(p, **observer_kw)
    t = _grid(spec.duration, dt)
    P_cmd = schedule(t, spec.P_cmd_schedule)
    alpha = schedule(t, spec.alpha_schedule)
    x0 = {
        "actuator_P": spec.P0,
        "wing_theta": spec.theta0,
        "observer_theta_hat": spec.theta_hat0,
        "observer_alpha_hat": spec.alpha_hat0,
    }
    # an unsteady wing (or observer) starts with its lag states at rest, like theta_dot
    believed = part(loop, "observer").model.info["process"].plant.config
    for k, v in lag_rest(config(loop), spec.theta0, float(alpha[0])).items():
        x0[f"wing_{k}"] = v
    for k, v in lag_rest(believed, spec.theta_hat0, spec.alpha_hat0).items():
        x0[f"observer_{k}_hat"] = v
    sig = signals(simulate(loop, t, {"P_cmd": P_cmd, "alpha": alpha}, x0, solver=solver))
    m: dict[str, float] = {}
    a_times = [s[0] for s in spec.alpha_schedule]
    ends = [*a_times[1:], spec.duration]
    for k, (t0, t1) in enumerate(zip(a_times, ends, strict=True)):
        # the plateau up to (not including) the next switch; the last plateau to the end
        w = (t < t1) if t1 < spec.duration else np.ones(t.size, bool)
        m[f"convergence_time_{k}"] = settling_time(
            t[w], (sig["alpha_hat"] - alpha)[w], 0.0, 1e-3, t0
        )
        m[f"alpha_hat_end_{k}"] = float(sig["alpha_hat"][w][-1])
    shifts = []
    for tp, _ in spec.P_cmd_schedule[1:]:
        w = (t >= tp - dt) & (t <= tp + 5.0)
        shifts.append(np.ptp(sig["alpha_hat"][w]))
    m["max_alpha_shift_pressure_steps"] = float(max(shifts))
    obs = part(loop, "observer")
    info = obs.model.info
    names = [f"{obs.name}_{c}" for c in info["covariance"]]
    S = covariance_from_states(np.stack([sig[n] for n in names], axis=-1))
    m["min_covariance_eigenvalue"] = float(np.linalg.eigvalsh(S).min())
    m["max_covariance_asymmetry"] = float(np.abs(S - np.swapaxes(S, -1, -2)).max())
    ia = info["estimates"].index("alpha_hat")
    m["alpha_gain_end"] = float(S[-1, 0, ia] / info["R"])
    m["alpha_gain_theory"] = float(np.sqrt(info["Q"][ia, ia] / info["R"]))
    return Run("observer_test", {"observer": sig}, m, {"spec": spec, "dt": dt})


# -- steps -------------------------------------------------------------------------------
def steps(
    params: WingParams | None = None,
    spec: StepSpec = STEP_TEST,
    dt: float = 0.01,
    F_ref: float | None = None,
    solver: str = DEFAULT_SOLVER,
    observer: str = "default",
) -> Run:
    """The paper's +-5 deg alpha steps at F_ref, controlled and at constant pressure.

    ``solver`` chooses the simulation path (default the compiled one; see
    :func:`wingctl.simulate`); ``observer`` which observer the loops have
    (default the paper's; see :func:`wingctl.system.gust_loop`).

    Returns
    -------
    Run
        Cases ``"controlled"`` and ``"constant_pressure"``.  For each plateau
        k (in the order of ``spec.alpha_schedule``), metrics
        ``controlled_error_<k>`` and ``uncontrolled_error_<k>`` (N, lift minus
        F_ref, mean of the last second of the plateau) and
        ``uncontrolled_static_error_<k>`` (N, from the static model).
    """
    p = WingParams() if params is None else params
    F_ref = p.F_ref if F_ref is None else F_ref
    t = _grid(spec.duration, dt)
    alpha = schedule(t, spec.alpha_schedule)
    loop = closed_loop(p, observer=observer)
    ctrl = signals(simulate(loop, t, {"F_ref": F_ref, "alpha": alpha}, "trim", solver=solver))
    cp_loop = constant_pressure_loop(p, observer=observer)
    unc = signals(simulate(cp_loop, t, {"alpha": alpha}, "trim", solver=solver))
    m: dict[str, float] = {}
    times = [s[0] for s in spec.alpha_schedule]
    ends = [*times[1:], spec.duration]
    for k, ((_t0, a), t1) in enumerate(zip(spec.alpha_schedule, ends, strict=True)):
        m[f"alpha_{k}"] = a
        m[f"controlled_error_{k}"] = window_mean(t, ctrl["F_l"] - F_ref, t1 - 1.0, t1 - dt)
        m[f"uncontrolled_error_{k}"] = window_mean(t, unc["F_l"] - F_ref, t1 - 1.0, t1 - dt)
        th = equilibrium_theta(part(cp_loop, "source").model.info["held_pressure"], a, p)
        m[f"uncontrolled_static_error_{k}"] = float(lift_force(th, a, p) - F_ref)
    return Run(
        "steps",
        {"controlled": ctrl, "constant_pressure": unc},
        m,
        {"spec": spec, "dt": dt, "F_ref": F_ref},
    )


# -- gusts -------------------------------------------------------------------------------
def gust_study(
    params: WingParams | None = None,
    family: GustFamily = PAPER_GUSTS,
    dt: float = 0.01,
    F_ref: float | None = None,
    solver: str = DEFAULT_SOLVER,
    observer: str = "default",
) -> Run:
    """Lift through a train of 1-cosine gusts, controlled and at constant pressure.

    ``solver`` chooses the simulation path (default the compiled one; see
    :func:`wingctl.simulate`); ``observer`` which observer the loops have
    (default the paper's; see :func:`wingctl.system.gust_loop`).  ``family`` may be any
    gust train with ``time(dt)`` and ``alpha(t)``, e.g.
    :class:`~wingctl.disturbances.gusts.MixedGusts`.

    Returns
    -------
    Run
        Cases ``"controlled"`` and ``"constant_pressure"``.  Metrics
        ``rmse_controlled`` and ``rmse_uncontrolled`` (N, lift minus F_ref
        over the whole run), their ``ratio``, ``peak_error_controlled``,
        ``peak_error_uncontrolled`` (N) and ``saturation_time`` (s with the
        pressure command at a limit).
    """
    p = WingParams() if params is None else params
    F_ref = p.F_ref if F_ref is None else F_ref
    t = family.time(dt)
    alpha = family.alpha(t)
    loop, cp_loop = closed_loop(p, observer=observer), constant_pressure_loop(p, observer=observer)
    ctrl = signals(simulate(loop, t, {"F_ref": F_ref, "alpha": alpha}, "trim", solver=solver))
    unc = signals(simulate(cp_loop, t, {"alpha": alpha}, "trim", solver=solver))
    rc, ru = rmse(ctrl["F_l"], F_ref), rmse(unc["F_l"], F_ref)
    at_limit = (ctrl["P_cmd"] <= p.P_min) | (ctrl["P_cmd"] >= p.P_max)
    m = {
        "rmse_controlled": rc,
        "rmse_uncontrolled": ru,
        "ratio": rc / ru,
        "peak_error_controlled": float(np.max(np.abs(ctrl["F_l"] - F_ref))),
        "peak_error_uncontrolled": float(np.max(np.abs(unc["F_l"] - F_ref))),
        "saturation_time": float(np.sum(at_limit) * dt),
    }
    return Run(
        "gusts",
        {"controlled": ctrl, "constant_pressure": unc},
        m,
        {"family": family, "dt": dt, "F_ref": F_ref},
    )


def gust_sensitivity(
    params: WingParams | None = None,
    amplitudes=None,
    durations=None,
    family: GustFamily = PAPER_GUSTS,
    dt: float = 0.02,
    F_ref: float | None = None,
    solver: str = DEFAULT_SOLVER,
) -> dict[str, np.ndarray]:
    """Both lift RMSEs and their ratio over gust amplitude and duration.

    Parameters
    ----------
    amplitudes : array_like, optional
        Gust amplitudes, rad; default 5 to 15 deg.
    durations : array_like, optional
        Gust durations, s; default 1 to 8 s.
    family : GustFamily
        Shape (count, signs, gap, lead) kept from this family.
    solver : str
        The simulation path (default the compiled one; see :func:`wingctl.simulate`).

    Returns
    -------
    dict of ndarray
        ``amplitude`` (n_a,), ``duration`` (n_d,), ``rmse_controlled``,
        ``rmse_uncontrolled``, ``ratio`` and ``saturation_time`` (s with the
        pressure command at a limit) of shape (n_a, n_d).

    Notes
    -----
    Large gusts exceed the full-rejection range by design.  The sweep does not
    repeat each cell's :class:`~wingctl.SaturationWarning`; it tabulates
    ``saturation_time`` instead.
    """
    p = WingParams() if params is None else params
    amplitudes = (
        np.radians([5.0, 7.5, 10.0, 12.5, 15.0])
        if amplitudes is None
        else (np.asarray(amplitudes, float))
    )
    durations = (
        np.array([1.0, 2.0, 3.5, 5.0, 8.0])
        if durations is None
        else (np.asarray(durations, float))
    )
    rc = np.empty((amplitudes.size, durations.size))
    ru = np.empty_like(rc)
    sat = np.empty_like(rc)
    for i, a in enumerate(amplitudes):
        for j, d in enumerate(durations):
            fam = family.replace(amplitude=float(a), duration=float(d))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SaturationWarning)
                run = gust_study(p, fam, dt, F_ref, solver=solver)
            rc[i, j] = run.metrics["rmse_controlled"]
            ru[i, j] = run.metrics["rmse_uncontrolled"]
            sat[i, j] = run.metrics["saturation_time"]
    return {
        "amplitude": amplitudes,
        "duration": durations,
        "rmse_controlled": rc,
        "rmse_uncontrolled": ru,
        "ratio": rc / ru,
        "saturation_time": sat,
    }
