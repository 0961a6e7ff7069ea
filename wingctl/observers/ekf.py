"""The extended-state disturbance observer: a continuous-time EKF for any plant model.

The observer is given a *process model* (:class:`ProcessModel`): a plant
block's symbolic equations, which of its inputs the observer knows (the
measured pressure), which are unknown disturbances to estimate as states
(alpha), and which output the sensor measures (theta).  It derives its
Jacobians itself by automatic differentiation, so it works unchanged for a
plant with unsteady-lift states or a second PCC segment.

With the extended state z = [x_plant, d] and the disturbance model
d' = -d / tau_d (tau_d = inf: the paper's random walk, Eq. extendedstate),
the filter is the Kalman-Bucy EKF of Eqs. (ekf), (K), (P):

    z_hat' = f(z_hat, u) + K (y - h(z_hat)),        K = Sigma C^T / R,
    Sigma' = A Sigma + Sigma A^T + Q - Sigma C^T C Sigma / R,

A = df/dz and C = dh/dz at the estimate.  Sigma (the paper's P, renamed: P
is the pressure) is symmetric, so only its upper triangle is integrated
(:mod:`wingctl.observers.covariance`).

A missing measurement (an e-skin dropout) switches the correction off: the
estimate and covariance are predicted only.  During a dropout alpha_hat is
frozen (its model is alpha' = 0; with a leak it decays at 1/T_alpha) and Sigma
grows (Sigma_22 at rate Q_22); the first measurement after the gap is weighted
by the grown covariance, so the estimate re-converges fast.

Covariance health: the Riccati flow keeps Sigma positive definite in exact
arithmetic (on the boundary, u^T Sigma' u = u^T Q u >= 0 for a null vector
u).  Numerically, the solver's absolute error can push a near-zero eigenvalue
below zero when Q is singular; the filter therefore integrates Q with its
eigenvalues floored at :data:`~wingctl.observers.covariance.Q_FLOOR` (a
warning says so when that changes Q), and every run checks the smallest
eigenvalue of Sigma (this block's run check).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import scipy.linalg

from ..blocks.base import Block, BlockModel, Signal, define, resolve
from ..params import WingParams
from .covariance import (
    Q_FLOOR,
    check_covariances,
    covariance_labels,
    covariance_to_states,
    guarded_q,
)
from .ekf_checks import alpha_range_check, covariance_check
from .process import ProcessModel, default_tuning, extended_equations, wing_process

__all__ = [
    "FALLBACK_COVARIANCE_SCALE",
    "ProcessModel",
    "covariance_scales",
    "ekf_matrices",
    "ekf_model",
    "extended_linear",
    "leak_rates",
    "observer",
    "steady_covariance",
    "wing_process",
]


def leak_rates(model: ProcessModel) -> np.ndarray:
    """The leak rate 1/tau_d of each disturbance's model, 1/s (0: the paper's random walk)."""
    return np.array([0.0 if math.isinf(t) else 1.0 / t for t in model.leak], dtype=float)


def ekf_model(
    model: ProcessModel,
    Q: np.ndarray,
    R: float,
    P0: np.ndarray,
    *,
    Q_given: np.ndarray | None = None,
    name: str = "observer",
    config: WingParams | None = None,
) -> BlockModel:
    """The EKF's definition for a process model (Q already floored; see :func:`observer`)."""
    pl = model.plant
    n = model.size
    est = [f"{s.name}_hat" for s in pl.states] + [f"{d}_hat" for d in model.disturbances]
    scale_of = {f"{s.name}_hat": s.scale for s in pl.states}
    for d in model.disturbances:
        sig = pl.inputs[pl.input_names.index(d)]
        # alpha_hat feeds the lift inversion (theta_ref moves 1.55 rad per rad of it): at
        # scale 1 the global error in it reached 1.1e-6 rad on the +-5 deg steps; 0.1 keeps
        # it below 3e-7 rad for no measurable cost (benchmarks/run.py)
        scale_of[f"{d}_hat"] = 0.1 if sig.unit == "rad" else sig.scale
    meas = pl.outputs[pl.output_names.index(model.measured)]
    inputs = [Signal(f"{model.measured}_meas", meas.unit, "measured " + meas.doc, may_drop=True)]
    inputs += [pl.inputs[pl.input_names.index(k)] for k in model.known]
    inputs = [Signal(s.name, s.unit, s.doc, may_drop=s.may_drop) for s in inputs]
    cov = covariance_labels(n)
    iu = np.triu_indices(n)
    info = {
        "role": "observer",
        "process": model,
        "Q": Q,
        "Q_given": Q if Q_given is None else Q_given,
        "R": R,
        "P0": P0,
        "estimates": est,
        "covariance": cov,
        "linear": extended_linear(model),
        "leak_rate": leak_rates(model),
    }
    cov_scale = covariance_scales(info)
    states = [Signal(e, "", "estimate", scale=scale_of[e]) for e in est]
    states += [
        Signal(c, "", "covariance entry", scale=float(cov_scale[i, j]))
        for c, i, j in zip(cov, *iu, strict=True)
    ]

    def eq(v):
        z = ca.vertcat(*[v.x[e] for e in est])
        S6 = ca.vertcat(*[v.x[c] for c in cov])
        u_known = [v.u[k] for k in model.known]
        f, h = extended_equations(model, z, u_known, v.p.plant, v.p.leak_rate)
        A = ca.jacobian(f, z)
        C = ca.jacobian(h, z)
        S = ca.SX(n, n)
        Qm = ca.SX(n, n)
        for k, (i, j) in enumerate(zip(*iu, strict=True)):
            S[i, j] = S[j, i] = S6[k]
            Qm[i, j] = Qm[j, i] = v.p.Q[k] if n > 1 else v.p.Q
        m = v.valid[f"{model.measured}_meas"]
        SCt = S @ C.T
        dz = f + SCt * (v.p.inv_R * m * (v.u[f"{model.measured}_meas"] - h))
        dS = A @ S + S @ A.T + Qm - (v.p.inv_R * m) * (SCt @ SCt.T)
        dx = {e: dz[i] for i, e in enumerate(est)}
        dx.update({c: dS[i, j] for c, i, j in zip(cov, *iu, strict=True)})
        return dx, {e: v.x[e] for e in est}

    p_plant = pl.param_values
    Qv = covariance_to_states(Q)
    return define(
        name,
        inputs=inputs,
        outputs=[Signal(e, "", "estimate") for e in est],
        states=states,
        params={"plant": p_plant, "Q": Qv, "inv_R": 1.0 / R, "leak_rate": leak_rates(model)},
        equations=eq,
        checks=[covariance_check, alpha_range_check],
        rest=lambda inputs, outputs: _rest(info, inputs),
        initial=lambda: np.r_[np.zeros(n), covariance_to_states(P0)],
        config=config,
        info=info,
    )


#: The covariance scale where the reference covariance does not exist (module
#: :func:`covariance_scales`), in the covariance's units.
FALLBACK_COVARIANCE_SCALE = 1e-6


def covariance_scales(info: dict) -> np.ndarray:
    """Typical magnitude of each covariance entry of an EKF (its ``model.info``): n x n.

    Sigma_ij is measured in units of ``sqrt(S_ii S_jj)``, with S the filter's steady
    covariance (the CARE solution, :func:`steady_covariance_at`) with the plant at
    rest, its known inputs and disturbances zero.  In those units the covariance is a
    correlation matrix, so a tolerance ``rtol * scale`` bounds the error in correlation
    units whatever the states' units; the error a step may make in the smallest
    eigenvalue of Sigma is then about ``rtol`` times that of the correlation matrix
    (0.0028 for the paper's filter, whose theta_dot and alpha estimates are 0.985
    correlated), so the run check of positive definiteness keeps a margin of about
    1000 at rtol 1e-6.  The steady covariance hardly depends on the operating point
    (the paper's wing: within 3 % between rest and 0.62 rad at 77 kPa), so one
    reference serves every run.

    Where the CARE has no stabilising solution (a model that is not detectable), the
    scale is :data:`FALLBACK_COVARIANCE_SCALE` for every entry.
    """
    model: ProcessModel = info["process"]
    n = model.size
    try:
        z = _plant_guess(model, dict.fromkeys(model.known, 0.0))
        d = np.diag(steady_covariance_at(info, z, [0.0] * len(model.known)))
    except (np.linalg.LinAlgError, ValueError):
        return np.full((n, n), FALLBACK_COVARIANCE_SCALE)
    if not (np.all(np.isfinite(d)) and np.all(d > 0.0)):
        return np.full((n, n), FALLBACK_COVARIANCE_SCALE)
    return np.sqrt(np.outer(d, d))


def extended_linear(model: ProcessModel) -> ca.Function:
    """``lin(z, u_known, p_plant, leak_rate) -> (f, h, A, C)`` of the extended model
    (``leak_rate``: :func:`leak_rates`, 1/s)."""
    n = model.size
    z = ca.SX.sym("z", n)
    uk = ca.SX.sym("u", len(model.known))
    pp = ca.SX.sym("p", model.plant.param_values.size)
    rate = ca.SX.sym("leak_rate", len(model.disturbances))
    f, h = extended_equations(model, z, [uk[i] for i in range(len(model.known))], pp, rate)
    return ca.Function(
        "ekf_linear", [z, uk, pp, rate], [f, h, ca.jacobian(f, z), ca.jacobian(h, z)]
    )


def _rest(info: dict, inputs) -> np.ndarray:
    """Estimate at rest: f(z) = 0 and h(z) = y (Gauss-Newton), Sigma at the CARE solution."""
    model: ProcessModel = info["process"]
    y = float(inputs[f"{model.measured}_meas"])
    uk = [float(inputs[k]) for k in model.known]
    lin = info["linear"]
    pp = model.plant.param_values
    z = _plant_guess(model, inputs)
    for _ in range(50):
        f, h, A, C = (np.array(v, dtype=float) for v in lin(z, uk, pp, info["leak_rate"]))
        r = np.r_[f.ravel(), h.ravel() - y]
        J = np.vstack([A, C])
        dz = np.linalg.lstsq(J, -r, rcond=None)[0]
        z = z + dz
        if np.all(np.abs(dz) <= 1e-14 * np.maximum(1.0, np.abs(z))):
            break
    S = steady_covariance_at(info, z, uk)
    return np.r_[z, covariance_to_states(S)]


def _plant_guess(model: ProcessModel, inputs) -> np.ndarray:
    pl = model.plant
    u = {k: float(inputs[k]) for k in model.known}
    u.update(dict.fromkeys(model.disturbances, 0.0))
    xp = pl.rest(u, {}) if pl.rest is not None else np.zeros(len(pl.states))
    return np.r_[np.asarray(xp, float), np.zeros(len(model.disturbances))]


def ekf_matrices(obs: Block, estimate, known) -> tuple[np.ndarray, np.ndarray]:
    """(A, C): the Jacobians of an observer's extended model at an estimate, by AD.

    Parameters
    ----------
    obs : Block
        An observer (:func:`observer`).
    estimate : array_like
        The extended state (for the paper's model theta, theta_dot, alpha: rad, rad/s,
        rad).
    known : array_like
        The known inputs (the paper's: the pressure P, Pa).

    Returns
    -------
    (ndarray, ndarray)
        ``A = df/dz`` (n x n) and ``C = dh/dz`` (1 x n).

    Examples
    --------
    >>> import wingctl
    >>> from wingctl.observers.ekf import ekf_matrices
    >>> A, C = ekf_matrices(wingctl.observer(), [0.47, 0.0, 0.0], [53582.0])
    >>> A.shape, C.tolist()
    ((3, 3), [[1.0, 0.0, 0.0]])
    """
    info = obs.model.info
    _, _, A, C = (
        np.array(v, dtype=float)
        for v in info["linear"](
            estimate, known, info["process"].plant.param_values, info["leak_rate"]
        )
    )
    return A, C


def steady_covariance_at(info: dict, z, u_known) -> np.ndarray:
    """The CARE solution of an EKF (its ``model.info``) linearised at estimate z, inputs
    u_known: ``A S + S A^T + Q - S C^T C S / R = 0``."""
    pp = info["process"].plant.param_values
    _, _, A, C = (
        np.array(v, dtype=float) for v in info["linear"](z, u_known, pp, info["leak_rate"])
    )
    R = np.array([[info["R"]]])
    S = scipy.linalg.solve_continuous_are(A.T, C.T.reshape(-1, 1), info["Q"], R)
    return 0.5 * (S + S.T)


def steady_covariance(
    params: WingParams,
    theta: float,
    P: float,
    alpha: float,
    Q=None,
    R: float | None = None,
    q_floor: float = Q_FLOOR,
) -> np.ndarray:
    """Steady-state covariance of the paper's EKF at an equilibrium (the CARE solution), 3x3.

    Solves ``A S + S A^T + Q - S C^T C S / R = 0`` with A the extended model's
    Jacobian at (theta, theta_dot = 0, alpha) and pressure P, and Q floored as
    the observer floors it.
    """
    obs = observer(params, Q, R, q_floor=q_floor, warn=False)
    return steady_covariance_at(obs.model.info, np.array([theta, 0.0, alpha]), [P])


def observer(
    params: WingParams | None = None,
    Q=None,
    R: float | None = None,
    P0=None,
    name: str = "observer",
    q_floor: float = Q_FLOOR,
    *,
    model: ProcessModel | None = None,
    hydro: str = "quasi-steady",
    warn: bool = True,
) -> Block:
    """Extended Kalman filter estimating the plant's states and its disturbances.

    Parameters
    ----------
    params : WingParams, optional
        The wing the default process model describes (default: the paper's).
    Q : array_like, optional
        Process-noise covariance of the extended state, symmetric positive
        semi-definite, or its diagonal; for the paper's model [theta, theta_dot,
        alpha] in rad^2/s, rad^2/s^3, rad^2/s.  Default ``params.Q`` (the paper's
        diag(1e-2, 1e-2, 1)).
    R : float, optional
        Measurement-noise spectral density, (unit of the measurement)^2 s, > 0.
        Default ``params.R`` (1e-6 rad^2 s).
    P0 : array_like, optional
        Initial covariance (the default state), symmetric positive definite (or its
        diagonal); default :data:`~wingctl.observers.covariance.DEFAULT_P0`.
    name : str
        System name.
    q_floor : float
        Eigenvalues of Q below this are raised to it (1e-6 in Q's units; 0 disables
        the guard).  A ``CovarianceWarning`` says when this changes Q;
        ``model.info["Q"]`` is the matrix integrated and ``model.info["Q_given"]``
        the one passed.
    model : ProcessModel, optional
        What the observer believes; default :func:`wing_process` of ``params``
        with ``hydro``.
    hydro : {"quasi-steady", "unsteady"}
        The hydrodynamics the default process model believes, whatever
        ``params.hydro`` (the real wing's) is: the paper's quasi-steady wing
        (default: the observer the paper designs), or the wing in water with
        its four lag states augmented (Q and P0 extended by
        :func:`~wingctl.observers.process.default_tuning`; docs/paper-notes.md H10).
    warn : bool
        Issue the ``CovarianceWarning`` of the Q floor.

    Returns
    -------
    Block
        Inputs ``theta_meas`` (rad, NaN: a dropped sample) and ``P`` (Pa); states
        ``theta_hat``, ``theta_dot_hat``, ``alpha_hat`` and the six ``Sigma_ij``;
        outputs ``theta_hat`` (rad), ``theta_dot_hat`` (rad/s), ``alpha_hat`` (rad).
        For another process model, one ``<state>_hat`` per plant state and
        disturbance, and one ``Sigma_ij`` per upper-triangle entry.

    Raises
    ------
    ParameterError
        Q not a finite symmetric positive semi-definite matrix (or diagonal) of the
        extended state's size, R not finite and > 0, P0 not symmetric positive
        definite, q_floor < 0; the message names the matrix, the offending entry or
        eigenvalue and the valid range.

    Notes
    -----
    At a steady state the alpha row of the Riccati equation reduces to
    Sigma_02^2 / R = Q_22, so the steady alpha gain is sqrt(Q_22 / R) (1000 1/s
    with the paper's tuning), whatever the wing (docs/paper-notes.md N12).  To
    choose R and Q_22 for an e-skin noise level, see :mod:`wingctl.observers.tuning`.

    Examples
    --------
    >>> import wingctl
    >>> obs = wingctl.observer()
    >>> obs.input_labels, obs.output_labels
    (['theta_meas', 'P'], ['theta_hat', 'theta_dot_hat', 'alpha_hat'])
    """
    p = resolve(params)
    model = wing_process(p, hydro=hydro) if model is None else model
    n = model.size
    if Q is None or P0 is None:
        try:
            Q_def, P0_def = default_tuning(model, p)
        except ValueError:
            if Q is None:
                raise ValueError(
                    f"a process model with {n} states needs an explicit Q ({n}x{n})"
                ) from None
            Q_def, P0_def = None, np.eye(n)
        Q = Q_def if Q is None else Q
        P0 = P0_def if P0 is None else P0
    units = None if n == 3 else ("(each state's unit^2/s)", "(each state's unit^2)")
    Q, R, P0 = check_covariances(Q, p.R if R is None else R, P0, n, units)
    Qf = guarded_q(Q, q_floor, warn=warn)
    return Block(ekf_model(model, Qf, R, P0, Q_given=Q, name=name, config=p))
