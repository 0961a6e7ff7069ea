"""The sampled loop over one period: the continuous plant, the hold with latency, the step.

The plant is the loop :func:`wingctl.system.gust_loop` builds without observer
and controller (actuator, wing of any ``hydro``, e-skin with scale g and bias
b): its composed expressions (:func:`wingctl.system.loop_model`), not retyped.
Over the period [t_k, t_k+1] it is integrated by fixed-step RK4 with the
command held; with the latency ``L = (m + phi) T`` the command computed at
t_j reaches the actuator at ``t_j + L``, so on [t_k, t_k + phi T] the hold
still has ``u_(k-m-1)`` and on [t_k + phi T, t_k+1] it has ``u_(k-m)``: the
interval is split there (phi = 0: one piece).  Substeps per piece:
``ceil(rho h / 0.5)`` with rho the plant's fastest mode at the design point
(610 rad/s for the paper's wing: 13 substeps per 10 ms), as the observer's
prediction (:mod:`.controller`).  The angle of attack is linear within the
period between its samples.

The loop state is ``X = [x_plant, x_controller, queue]``, the queue holding
the last :attr:`~wingctl.sampled.Sampling.queue_length` commands
(``u_(k-1)`` first).  :func:`period_map` is one CasADi function of X and the
period's inputs; :meth:`SampledLoop.trim` finds its fixed point (Newton, AD).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import numpy as np

from ..blocks import eskin
from ..blocks.base import resolve
from ..errors import OperatingPointError
from ..params import WingParams
from ..system import CLOSED_LOOP_OUTPUTS, gust_loop, loop_model
from ..system.compose import LoopModel
from .controller import SampledController, controller_step
from .sampling import Sampling
from .step import rk4_substeps

__all__ = ["OUTPUTS", "SampledLoop", "sampled_loop"]

#: The signals :func:`period_map` reports at each sample instant (the continuous loop's
#: names, plus the command the actuator is holding just after t_k).
OUTPUTS = (*CLOSED_LOOP_OUTPUTS, "P_cmd_applied")
#: Per-period inputs of :func:`period_map`, stacked in this order.
PERIOD_INPUTS = ("F_ref", "alpha", "alpha_next", "theta_noise", "valid")


@dataclass(frozen=True, eq=False)
class SampledLoop:
    """A plant, a sampled controller and a hold with latency (module notes).

    Attributes
    ----------
    params : WingParams
        The real wing (the plant).
    sampling : Sampling
    controller : SampledController
    plant_labels : tuple of str
        The plant's states (``actuator_P``, ``wing_theta``, ...).
    plant_f : casadi.Function
        ``(xp, P_cmd, alpha, pp) -> dx``: the plant's continuous dynamics.
    plant_out : casadi.Function
        ``(xp, alpha, pp) -> (theta, F_l, P, theta_meas)`` (noise-free e-skin).
    step : casadi.Function
        ``(X, w, pp, pc) -> (X_next, y)``: one period; ``w`` the
        :data:`PERIOD_INPUTS`, ``y`` the :data:`OUTPUTS` at t_k.
    pp : ndarray
        The plant's parameter vector (:meth:`plant_params` changes g, b).
    substeps : (int, int)
        RK4 substeps of the plant in the two pieces of a period.
    """

    params: WingParams
    sampling: Sampling
    controller: SampledController = field(repr=False)
    plant_labels: tuple[str, ...]
    plant_f: ca.Function = field(repr=False)
    plant_out: ca.Function = field(repr=False)
    step: ca.Function = field(repr=False)
    pp: np.ndarray = field(repr=False)
    substeps: tuple[int, int]
    plant_model: LoopModel = field(repr=False)
    _eskin_slice: tuple[int, int] = field(repr=False)

    @property
    def state_labels(self) -> list[str]:
        """Plant states, ``controller_<state>``, ``hold_u<j>`` (u_(k-j))."""
        q = [f"hold_u{j + 1}" for j in range(self.sampling.queue_length)]
        return [
            *self.plant_labels,
            *[f"controller_{s}" for s in self.controller.state_labels],
            *q,
        ]

    @cached_property
    def _fixed_point(self) -> ca.Function:
        """``(X, w, pp, pc) -> (X_next - X, d X_next / d X)``, built on first use."""
        X = ca.SX.sym("X", self.step.size1_in(0))
        w = ca.SX.sym("w", len(PERIOD_INPUTS))
        pp = ca.SX.sym("pp", self.pp.size)
        pc = ca.SX.sym("pc", self.controller.p.size)
        Xn = self.step(X, w, pp, pc)[0]
        return ca.Function("fixed_point", [X, w, pp, pc], [Xn - X, ca.jacobian(Xn, X)])

    def scales(self) -> np.ndarray:
        """Typical magnitude of each loop state (Newton's and the divergence test's scale):
        the plant blocks' declarations, 1 (rad, rad/s) for the estimates, 1e-6 for the
        covariance entries, 1e4 Pa for the integral and the held commands."""
        c = self.controller
        n, nc = c.n_estimates, len(c.state_labels) - c.n_estimates - 1
        return np.r_[
            self.plant_model.scales,
            np.ones(n),
            np.full(nc, 1e-6),
            1e4,
            np.full(self.sampling.queue_length, 1e4),
        ]

    def plant_params(
        self, scale: float = 1.0, bias: float = 0.0, plant: WingParams | None = None
    ) -> np.ndarray:
        """The plant's parameters with e-skin scale g (dimensionless, (0, 10]) and bias b
        (rad, [-pi/2, pi/2]), checked as :func:`wingctl.eskin` checks them; ``plant``: a
        real wing other than the design's (its actuator and wing parameters, as the Monte
        Carlo study's plants; same ``hydro``)."""
        _check_eskin(scale, bias)
        lm = self.plant_model
        if plant is None:
            pp = self.pp.copy()
        else:
            pp = lm.params_for(
                {
                    n: bm.values_for(plant)
                    for n, bm in zip(lm.names, lm.blocks, strict=True)
                    if bm.values_from is not None
                }
            )
        a, _ = self._eskin_slice
        pp[a : a + 2] = [scale, bias]
        return pp

    def inputs(self, F_ref, alpha, alpha_next=None, noise=0.0, valid=1.0) -> np.ndarray:
        """Per-period inputs as columns (:data:`PERIOD_INPUTS`; arrays broadcast)."""
        a_next = alpha if alpha_next is None else alpha_next
        vals = (F_ref, alpha, a_next, noise, valid)
        cols = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float)) for v in vals))
        return np.vstack(cols)

    def trim(self, F_ref: float, alpha: float, pp=None, pc=None, x_guess=None) -> np.ndarray:
        """The fixed point of one period at constant inputs (no noise), by Newton (AD).

        Raises
        ------
        OperatingPointError
            Newton did not converge (no steady state near the continuous trim).
        """
        pp = self.pp if pp is None else np.asarray(pp, float)
        pc = self.controller.p if pc is None else np.asarray(pc, float)
        X = self.guess(F_ref, alpha, pp, pc) if x_guess is None else np.asarray(x_guess, float)
        w = self.inputs(F_ref, alpha)[:, 0]
        fj = self._fixed_point
        scale = np.maximum(self.scales(), np.abs(X))

        def resid(X):
            r, J = (np.array(v, float) for v in fj(X, w, pp, pc))
            return r.ravel(), J

        r, J = resid(X)
        for _ in range(40):  # Newton; a step to a non-finite residual is halved
            if np.max(np.abs(r / scale)) <= 1e-8:
                return X
            M = (J - np.eye(X.size)) * (scale[None, :] / scale[:, None])  # scaled variables
            try:
                dX = scale * np.linalg.solve(M, -r / scale)
            except np.linalg.LinAlgError:
                dX = scale * np.linalg.lstsq(M, -r / scale, rcond=None)[0]
            lam = 1.0
            while True:
                r_new, J_new = resid(X + lam * dX)
                if np.all(np.isfinite(r_new)) or lam < 1e-6:
                    break
                lam *= 0.5
            X, r, J = X + lam * dX, r_new, J_new
        raise OperatingPointError(
            f"the sampled loop ({self.sampling.describe()}) has no steady state near the "
            f"continuous trim at F_ref = {F_ref:g} N, alpha = {alpha:g} rad "
            f"(Newton residual {np.max(np.abs(r)):.3g})"
        )

    def guess(self, F_ref: float, alpha: float, pp, pc) -> np.ndarray:
        """Start of :meth:`trim`: the continuous loop's steady state with the same e-skin
        (:func:`wingctl.system.trim_state`, saturated or not), the covariance at the
        sampled Riccati fixed point, the held commands at the steady command."""
        from ..system.state import trim_state

        cl, lm = self._continuous
        a, _ = self._eskin_slice
        prm = lm.params_for({"eskin": pp[a : a + 2]})
        xs = trim_state(cl, [F_ref, alpha, 0.0], params=prm, model=lm)
        lab = list(cl.state_labels)
        xp = np.array([xs[lab.index(n)] for n in self.plant_labels])
        c = self.controller
        z = np.array([xs[lab.index(f"observer_{e}")] for e in c.estimates])
        y = np.array(self.plant_out(xp, alpha, pp), float).ravel()
        xc = c.x0(float(y[3]), float(y[2]), z, p=pc)
        xc[-1] = xs[lab.index("controller_P_i")]
        return np.r_[xp, xc, np.full(self.sampling.queue_length, float(y[2]))]

    @cached_property
    def _continuous(self):
        """The continuous loop with the same plant, e-skin and observer belief (for
        :meth:`guess`)."""
        from ..observers.ekf import observer

        c = self.controller
        n = c.n_estimates
        Q = np.zeros((n, n))
        iu = np.triu_indices(n)
        Q[iu] = c.p[slice(*c.p_slices["Q"])]
        Q = Q + np.triu(Q, 1).T
        obs = observer(
            self.params,
            Q,
            float(c.p[c.p_slices["R"][0]]),
            c.P0,
            model=c.process,
            q_floor=0.0,
            warn=False,
        )
        cl = gust_loop(self.params, sensor=eskin(self.params), observer=obs)
        return cl, loop_model(cl)


def _check_eskin(scale, bias) -> None:
    """The e-skin block's ranges (:func:`wingctl.blocks.eskin.eskin_model`), without building
    a block: the analyser checks them at every call."""
    import math
    import numbers

    from ..errors import ParameterError

    for label, v, unit, lo, hi, valid in (
        ("scale", scale, "", 0.0, 10.0, "(0, 10]"),
        ("bias", bias, " rad", -math.pi / 2, math.pi / 2, "[-pi/2, pi/2] rad"),
    ):
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ParameterError(f"e-skin {label} = {v!r} must be a finite number")
        if not (lo < v <= hi if label == "scale" else lo <= v <= hi):
            raise ParameterError(
                f"e-skin {label} = {v!r}{unit} is outside its valid range {valid}"
            )


def _rk4(f, x, u, a0, a1, t0, t1, T, n, pp):
    """n RK4 substeps of x' = f(x, u, alpha(t)) from t0 to t1 (alpha linear over [0, T])."""
    if t1 <= t0:
        return x
    h = (t1 - t0) / n

    def al(t):
        return a0 + (a1 - a0) * (t / T)

    t = t0
    for _ in range(n):
        k1 = f(x, u, al(t), pp)
        k2 = f(x + 0.5 * h * k1, u, al(t + 0.5 * h), pp)
        k3 = f(x + 0.5 * h * k2, u, al(t + 0.5 * h), pp)
        k4 = f(x + h * k3, u, al(t + h), pp)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
    return x


def sampled_loop(
    params: WingParams | None,
    sampling: Sampling,
    *,
    controller: SampledController | None = None,
    Q=None,
    R: float | None = None,
    observer_hydro: str = "quasi-steady",
) -> SampledLoop:
    """Build the sampled loop of a wing (module notes).

    Parameters
    ----------
    params : WingParams or None
        The real wing and the design (default: the paper's).
    sampling : Sampling
        Rate and latency.
    controller : SampledController, optional
        Default :func:`~wingctl.sampled.controller_step` of ``params`` (with Q, R and
        ``observer_hydro``) at ``sampling``.
    Q, R : optional
        Observer tuning of the default controller.
    observer_hydro : {"quasi-steady", "unsteady"}
        What the default controller's observer believes (the paper's: quasi-steady).

    Returns
    -------
    SampledLoop
    """
    p = resolve(params)
    if controller is None:
        controller = controller_step(p, sampling, Q=Q, R=R, hydro=observer_hydro)
    plant = gust_loop(
        p,
        sensor=eskin(p),
        observer=None,
        controller=None,
        outputs=["theta", "F_l", "P", "theta_meas"],
        name="sampled_plant",
    )
    lm = loop_model(plant)
    if list(plant.input_labels) != ["P_cmd", "alpha", "theta_noise"]:
        raise ValueError(f"unexpected plant inputs {plant.input_labels}")
    nx = lm.nstates
    xs, us, ps = ca.SX.sym("xp", nx), ca.SX.sym("u"), ca.SX.sym("pp", lm.p.numel())
    al = ca.SX.sym("alpha")
    sub = [lm.x, lm.u, lm.m, lm.p]
    vals = [xs, ca.vertcat(us, al, 0.0), ca.DM.ones(lm.m.numel()), ps]
    dx, y = ca.substitute([lm.dx, lm.y], sub, vals)
    plant_f = ca.Function("plant_f", [xs, us, al, ps], [dx])
    plant_out = ca.Function("plant_out", [xs, al, ps], [y])
    rho = _plant_rho(p, lm, plant_f)
    T, m, phi = sampling.period_s, sampling.whole_samples, sampling.fraction
    n1 = rk4_substeps(rho, phi * T) if phi > 0 else 0
    n2 = rk4_substeps(rho, (1.0 - phi) * T)
    nq = sampling.queue_length
    nc = len(controller.state_labels)
    X = ca.SX.sym("X", nx + nc + nq)
    w = ca.SX.sym("w", len(PERIOD_INPUTS))
    pc = ca.SX.sym("pc", controller.p.size)
    F_ref, a0, a1, noise, valid = (w[i] for i in range(len(PERIOD_INPUTS)))
    xp, xc, q = X[:nx], X[nx : nx + nc], X[nx + nc :]
    theta, F_l, P, th_clean = (plant_out(xp, a0, ps)[i] for i in range(4))
    th_meas = ca.if_else(valid, th_clean + noise, np.inf)  # inf: a dropped sample
    xc_next, u, a_hat, th_ref, z_post = controller.step_p(xc, th_meas, P, F_ref, pc)
    s = ca.vertcat(u, q)
    u_new = s[m]
    u_old = s[m + 1] if phi > 0 else u_new
    xmid = _rk4(plant_f, xp, u_old, a0, a1, 0.0, phi * T, T, n1, ps)
    xp_next = _rk4(plant_f, xmid, u_new, a0, a1, phi * T, T, T, n2, ps)
    i_th = controller.estimates.index("theta_hat")
    i_thd = controller.estimates.index("theta_dot_hat")
    yk = ca.vertcat(
        theta, F_l, a_hat, th_ref, P, u, z_post[i_th], z_post[i_thd], th_clean + noise, u_old
    )
    step = ca.Function(
        "sampled_period",
        [X, w, ps, pc],
        [ca.vertcat(xp_next, xc_next, s[:nq] if nq else ca.SX(0, 1)), yk],
        ["X", "w", "pp", "pc"],
        ["X_next", "y"],
    )
    es = lm.param_slices[lm.index("eskin")]
    return SampledLoop(
        params=p,
        sampling=sampling,
        controller=controller,
        plant_labels=tuple(plant.state_labels),
        plant_f=plant_f,
        plant_out=plant_out,
        step=step,
        pp=np.asarray(lm.p0, float).copy(),
        substeps=(n1, n2),
        plant_model=lm,
        _eskin_slice=es,
    )


def _plant_rho(p: WingParams, lm, plant_f: ca.Function) -> float:
    """The plant's fastest mode at the design trim, 1/s."""
    from ..model.statics import controlled_steady_state
    from ..system.state import trim_state

    ss_P = controlled_steady_state(p.F_ref, 0.0, p).P
    x0 = trim_state(lm.system, [ss_P, 0.0, 0.0], model=lm)
    xs = ca.SX.sym("x", lm.nstates)
    A = ca.Function("A", [xs], [ca.jacobian(plant_f(xs, ss_P, 0.0, lm.p0), xs)])
    return float(np.max(np.abs(np.linalg.eigvals(np.array(A(x0), float)))))
