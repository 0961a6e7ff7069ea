"""The sampled controller, written once as a CasADi Function: EKF, lift inversion and PI.

One call of :attr:`SampledController.step` is what the digital controller
does at a sample instant t_k, with the e-skin sample ``theta_meas`` (rad; NaN:
dropped), the pressure sample ``P_meas`` (Pa) and the lift reference ``F_ref``
(N).  The state ``x`` is the prior (predicted) estimate z, the prior
covariance Sigma (upper triangle, :mod:`wingctl.observers.covariance`) and the
integral P_i (Pa).  In order:

1. **Update** (continuous-discrete EKF, Joseph form).  With C = dh/dz (AD)
   and the discrete measurement variance ``R_d = R f_s``:
   ``K = Sigma C^T / (C Sigma C^T + R_d)``, ``z+ = z + K (theta_meas - h(z))``,
   ``Sigma+ = (I - K C) Sigma (I - K C)^T + K R_d K^T``.  R is the paper's
   continuous spectral density (rad^2 s): white noise of density R read
   through an averaging sample of length T has variance R / T, so the
   sampled filter tends to the Kalman-Bucy filter as T -> 0.  A dropped
   sample sets K = 0 (a mask; the NaN never enters an expression), so the
   update is the identity.
2. **Lift inversion**: the reference block's own expression
   (:func:`wingctl.blocks.reference.lift_inversion_model`) at alpha_hat+.
3. **PI**, backward Euler on the integrator: ``I' = P_i + T ki e`` (the
   command includes the current error: ``C(z) = kp + ki T z / (z - 1)``), the
   command is the PI block's output at state I' (saturation to
   [P_min, P_max], and the block's dropout fallback to theta_hat+), and
   ``P_i <- P_i + T P_i'(I', e)`` with the block's own derivative, i.e. the
   same anti-windup back-calculation ``kt (P_cmd - v)`` (Astrom & Hagglund,
   *Advanced PID control*, 2006, Sec. 3.5).
4. **Predict** z and Sigma over one period T with P held at ``P_meas``:
   ``z' = f(z, P)``, ``Sigma' = A Sigma + Sigma A^T + Q`` (A = df/dz by AD),
   fixed-step RK4 with ``n`` substeps, ``n = ceil(2 rho T / 0.5)`` where rho is
   the spectral radius of A at the design point: the fastest covariance mode
   (2 rho, 1220 rad/s for the paper's wing) then has ``|lambda h| <= 0.5``,
   where RK4's amplification factor is within 3e-5 of the exact ``e^{lambda
   h}``.  f and h come from the process model's plant block
   (:class:`wingctl.observers.process.ProcessModel`), not retyped.

Parameters.  :attr:`SampledController.step` has its parameter vector baked
in (for the C export).  :attr:`SampledController.step_p` takes it as a last
input ``p`` (:attr:`SampledController.p`, named slices
:attr:`SampledController.p_slices`: ``plant``, ``Q``, ``R``, ``leak_rate``,
``pi``, ``lift``), so a tuner changes kp, ki, Q, R or the leak without
rebuilding (:meth:`SampledController.params_with`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import numpy as np
import scipy.linalg

from ..blocks.base import resolve
from ..blocks.controller import pi_model
from ..blocks.reference import lift_inversion_model
from ..observers.covariance import (
    Q_FLOOR,
    check_covariances,
    covariance_labels,
    covariance_to_states,
    guarded_q,
)
from ..observers.process import ProcessModel, default_tuning, extended_equations, wing_process
from ..params import WingParams
from .sampling import Sampling
from .step import build_step, folded_step, rk4_substeps

__all__ = ["SampledController", "controller_step"]


@dataclass(frozen=True, eq=False)
class SampledController:
    """The sampled EKF + lift inversion + PI of one design (see the module notes).

    Attributes
    ----------
    sampling : Sampling
        The rate it was built for (T is baked into the step).
    step : casadi.Function
        ``(x, theta_meas, P_meas, F_ref) -> (x_next, P_cmd, alpha_hat)``, the
        parameters baked in; rad, Pa, N in; Pa, rad out.
    step_p : casadi.Function
        ``(x, theta_meas, P_meas, F_ref, p) -> (x_next, P_cmd, alpha_hat, theta_ref,
        z_post)``: the same with the parameters as input, the curvature reference
        (rad) and the updated estimate z+ as extra outputs.
    step_fold : casadi.Function
        :attr:`step` with the prediction kept as one RK4 substep folded ``substeps``
        times (an MX Function; :attr:`step` performs the same operations, unrolled,
        bit for bit the same results).  The C export generates it: the substep
        written once, called ``substeps`` times.
    p : ndarray
        The parameter vector of this design.
    p_slices : dict of str to (int, int)
        Its named slices.
    state_labels : tuple of str
        ``<state>_hat`` (prior estimate), ``Sigma_ij`` (prior covariance), ``P_i``.
    process : ProcessModel
        What the observer believes.
    substeps : int
        RK4 substeps of the prediction per period.
    P0 : ndarray
        Initial covariance of :meth:`x0` when the Riccati fixed point is not asked for.
    """

    sampling: Sampling
    step: ca.Function = field(repr=False)
    step_p: ca.Function = field(repr=False)
    step_fold: ca.Function = field(repr=False)
    p: np.ndarray = field(repr=False)
    p_slices: dict = field(repr=False)
    state_labels: tuple[str, ...]
    process: ProcessModel = field(repr=False)
    substeps: int
    P0: np.ndarray = field(repr=False)

    @property
    def n_estimates(self) -> int:
        """Number of estimated states z."""
        return self.process.size

    @property
    def estimates(self) -> list[str]:
        """Names of the estimates (``theta_hat``, ..., ``alpha_hat``)."""
        return self.process.estimates

    def params_with(self, *, kp=None, ki=None, kt=None, Q=None, R=None, leak=None) -> np.ndarray:
        """The parameter vector with tuning values changed (no rebuild).

        Parameters
        ----------
        kp, ki, kt : float, optional
            PI gains (Pa/rad, Pa/(rad s), 1/s).
        Q : array_like, optional
            Process noise (n x n or its diagonal), floored as the observer floors it.
        R : float, optional
            Measurement spectral density, rad^2 s.
        leak : float or sequence, optional
            Disturbance time constants tau_d, s (inf: random walk).

        Returns
        -------
        ndarray
        """
        p = self.p.copy()

        def put(name, value):
            a, b = self.p_slices[name]
            p[a:b] = np.asarray(value, float).ravel()

        pi = p[slice(*self.p_slices["pi"])].copy()
        for i, v in enumerate((kp, ki, kt)):
            if v is not None:
                pi[i] = float(v)
        put("pi", pi)
        if Q is not None or R is not None:
            n = self.n_estimates
            Rv = float(p[self.p_slices["R"][0]]) if R is None else R
            Qm = _q_of(p[slice(*self.p_slices["Q"])], n) if Q is None else Q
            Qm, Rv, _ = check_covariances(Qm, Rv, self.P0, n, None if n == 3 else ("", ""))
            put("Q", covariance_to_states(guarded_q(Qm, Q_FLOOR, warn=False)))
            put("R", [Rv])
        if leak is not None:
            taus = np.broadcast_to(np.asarray(leak, float), (len(self.process.disturbances),))
            if np.any(~(taus > 0)):
                raise ValueError(f"leak {leak!r} must be time constants > 0 s")
            put("leak_rate", [0.0 if math.isinf(t) else 1.0 / t for t in taus])
        return p

    @cached_property
    def _cov_map(self) -> ca.Function:
        return _cov_map(self)

    @cached_property
    def _rest_functions(self) -> tuple[ca.Function, ca.Function]:
        return _rest_functions(self)

    def x0(self, theta_meas: float, P_meas: float, z=None, *, p=None) -> np.ndarray:
        """A controller state at rest: estimate ``z`` (default: plant at rest at P_meas with
        theta = theta_meas and alpha from it, by Gauss-Newton on f = 0, h = theta_meas),
        covariance at the fixed point of the sampled Riccati recursion (Newton, AD), and
        the integral holding ``P_cmd = P_meas`` at zero error."""
        p = self.p if p is None else np.asarray(p, float)
        n, nc = self.n_estimates, len(covariance_labels(self.n_estimates))
        if z is None:
            z = _rest_estimate(self, theta_meas, P_meas, p)
        cov = self._cov_map
        x = np.r_[z, np.zeros(nc), P_meas]
        s = covariance_to_states(_dare_start(self, cov, x, P_meas, p))
        for _ in range(60):
            g, J, _, _ = (np.array(v, float) for v in cov(np.r_[x[:n], s, x[-1]], P_meas, p))
            ds = np.linalg.lstsq(J - np.eye(nc), s - g.ravel(), rcond=None)[0]
            s = s + ds
            if np.max(np.abs(ds)) <= 1e-12 * max(1e-300, np.max(np.abs(s))):
                break
        x[n : n + nc] = s
        return x


def _q_of(qv: np.ndarray, n: int) -> np.ndarray:
    iu = np.triu_indices(n)
    Q = np.zeros((n, n))
    Q[iu] = qv
    Q[(iu[1], iu[0])] = qv
    return Q


def _cov_map(c: SampledController) -> ca.Function:
    """``(x, P_meas, p) -> (Sigma_next, d Sigma_next / d Sigma, A, C)`` of the step with the
    measurement its estimate predicts (zero innovation)."""
    n = c.n_estimates
    nc = n * (n + 1) // 2
    x = ca.SX.sym("x", c.step_p.size1_in(0))
    P = ca.SX.sym("P")
    p = ca.SX.sym("p", c.p.size)
    a, b = c.p_slices["plant"]
    r0, r1 = c.p_slices["leak_rate"]
    f, h = extended_equations(c.process, x[:n], [P], p[a:b], p[r0:r1])
    xn = c.step_p(x, h, P, 0.0, p)[0]  # zero innovation: the covariance at rest
    s_next = xn[n : n + nc]
    return ca.Function(
        "cov_map",
        [x, P, p],
        [s_next, ca.jacobian(s_next, x[n : n + nc]), ca.jacobian(f, x[:n]), ca.jacobian(h, x[:n])],
    )


def _dare_start(c: SampledController, cov: ca.Function, x, P_meas, p) -> np.ndarray:
    """The prior covariance of the exactly discretised linear filter (DARE): Phi = e^{A T},
    Q_d = Q T, R_d = R / T; Newton then polishes it to the RK4 step's fixed point."""
    n, T = c.n_estimates, c.sampling.period_s
    _, _, A, C = (np.array(v, float) for v in cov(x, P_meas, p))
    Q = _q_of(p[slice(*c.p_slices["Q"])], n)
    R = float(p[c.p_slices["R"][0]])
    Phi = scipy.linalg.expm(A * T)
    S = scipy.linalg.solve_discrete_are(Phi.T, C.reshape(n, 1), Q * T, np.array([[R / T]]))
    return 0.5 * (S + S.T)


def _rest_functions(c: SampledController) -> tuple[ca.Function, ca.Function]:
    """``(z, P, y, pp, rates) -> [f; h - y]`` and its Jacobian in z."""
    model = c.process
    z, P, y = ca.SX.sym("z", model.size), ca.SX.sym("P"), ca.SX.sym("y")
    a, b = c.p_slices["plant"]
    pp = ca.SX.sym("pp", b - a)
    rates = ca.SX.sym("r", len(model.disturbances))
    f, h = extended_equations(model, z, [P], pp, rates)
    args = [z, P, y, pp, rates]
    return (
        ca.Function("rest", args, [ca.vertcat(f, h - y)]),
        ca.Function("rest_j", args, [ca.jacobian(ca.vertcat(f, h), z)]),
    )


def _rest_estimate(c: SampledController, theta_meas, P_meas, p) -> np.ndarray:
    model = c.process
    n = model.size
    fn, jac = c._rest_functions
    a, b = c.p_slices["plant"]
    pl = model.plant
    zz = np.zeros(n)
    if pl.rest is not None:
        u = {k: float(P_meas) for k in model.known}
        u.update(dict.fromkeys(model.disturbances, 0.0))
        zz[: len(pl.states)] = np.asarray(pl.rest(u, {}), float)
    r0, r1 = c.p_slices["leak_rate"]
    args = (float(P_meas), float(theta_meas), p[a:b], p[r0:r1])
    for _ in range(50):
        r = np.array(fn(zz, *args), float).ravel()
        J = np.array(jac(zz, *args), float)
        dz = np.linalg.lstsq(J, -r, rcond=None)[0]
        zz = zz + dz
        if np.all(np.abs(dz) <= 1e-14 * np.maximum(1.0, np.abs(zz))):
            break
    return zz


def controller_step(
    params: WingParams | None,
    sampling: Sampling,
    *,
    Q=None,
    R: float | None = None,
    P0=None,
    process: ProcessModel | None = None,
    hydro: str = "quasi-steady",
    q_floor: float = Q_FLOOR,
) -> SampledController:
    """The sampled controller of a design at a sampling (module notes).

    Parameters
    ----------
    params : WingParams or None
        The design: wing (lift fit, process model), gains kp, ki, kt, limits
        P_min, P_max, default Q and R; None: the paper's.
    sampling : Sampling
        The rate (the latency does not enter the controller).
    Q : array_like, optional
        Process-noise covariance (continuous, as :func:`wingctl.observer`).
    R : float, optional
        Measurement spectral density, rad^2 s (continuous; R_d = R f_s).
    P0 : array_like, optional
        Initial covariance kept for :meth:`SampledController.params_with` checks.
    process : ProcessModel, optional
        What the observer believes (default :func:`wing_process` with ``hydro``).
    hydro : {"quasi-steady", "unsteady"}
        The default process model's hydrodynamics.
    q_floor : float
        Eigenvalue floor of Q (as :func:`wingctl.observer`).

    Returns
    -------
    SampledController
    """
    p = resolve(params)
    if not isinstance(sampling, Sampling):
        raise TypeError(f"sampling must be a Sampling, got {type(sampling).__name__}")
    model = wing_process(p, hydro=hydro) if process is None else process
    n = model.size
    Q_def, P0_def = default_tuning(model, p) if (Q is None or P0 is None) else (None, None)
    Q = Q_def if Q is None else Q
    P0 = P0_def if P0 is None else P0
    units = None if n == 3 else ("(each state's unit^2/s)", "(each state's unit^2)")
    Q, R, P0 = check_covariances(Q, p.R if R is None else R, P0, n, units)
    Qf = guarded_q(Q, q_floor, warn=True)
    pi = pi_model(
        p, kp=p.kp, ki=p.ki, kt=p.kt, P_min=p.P_min, P_max=p.P_max, dropout_fallback=True
    )
    ref = lift_inversion_model(p)
    rates0 = [0.0 if math.isinf(t) else 1.0 / t for t in model.leak]
    parts = {
        "plant": model.plant.param_values,
        "Q": covariance_to_states(Qf),
        "R": np.array([R]),
        "leak_rate": np.array(rates0, float),
        "pi": pi.param_values,
        "lift": ref.param_values,
    }
    slices, k = {}, 0
    for name, v in parts.items():
        slices[name] = (k, k + v.size)
        k += v.size
    p_vec = np.concatenate(list(parts.values()))
    rho = _spectral_radius(model, p, parts)
    n_sub = rk4_substeps(2.0 * rho, sampling.period_s)
    # one build function, two forms: SX (the fold expanded: fast calls in Python, AD) and
    # the fold kept, the parameters baked in (the RK4 substep once, for the C export)
    args = (model, sampling.period_s, n_sub, pi, ref, slices, p_vec.size)
    step_p = build_step(*args).expand()
    step_fold = folded_step(*args, values=p_vec)
    labels = (*model.estimates, *covariance_labels(n), "P_i")
    xs = ca.SX.sym("x", len(labels))
    th, Pm, Fr = ca.SX.sym("theta_meas"), ca.SX.sym("P_meas"), ca.SX.sym("F_ref")
    out = step_p(xs, th, Pm, Fr, ca.DM(p_vec))
    step = ca.Function(
        "wingctl_step",
        [xs, th, Pm, Fr],
        out[:3],
        ["x", "theta_meas", "P_meas", "F_ref"],
        ["x_next", "P_cmd", "alpha_hat"],
    )
    return SampledController(
        sampling=sampling,
        step=step,
        step_p=step_p,
        step_fold=step_fold,
        p=p_vec,
        p_slices=slices,
        state_labels=labels,
        process=model,
        substeps=n_sub,
        P0=P0,
    )


def _spectral_radius(model: ProcessModel, params: WingParams, parts) -> float:
    """Largest |eigenvalue| of A = df/dz at the design trim (params.F_ref, alpha = 0)."""
    from ..model.statics import controlled_steady_state

    ss = controlled_steady_state(params.F_ref, 0.0, params)
    z = ca.SX.sym("z", model.size)
    f, _ = extended_equations(model, z, [ss.P], parts["plant"], parts["leak_rate"])
    pl = model.plant
    zz = np.zeros(model.size)
    if pl.rest is not None:
        u = {k: float(ss.P) for k in model.known}
        u.update(dict.fromkeys(model.disturbances, 0.0))
        zz[: len(pl.states)] = np.asarray(pl.rest(u, {}), float)
    A = np.array(ca.Function("A", [z], [ca.jacobian(f, z)])(zz), float)
    return float(np.max(np.abs(np.linalg.eigvals(A))))
