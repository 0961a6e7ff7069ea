"""The sampled loop linearised at its breaks: exact ZOH plant, AD Jacobian of the step.

At the sampled loop's fixed point (:meth:`~wingctl.sampled.SampledLoop.trim`)
the plant's continuous Jacobians (A, B, C, by AD of the composed blocks) are
discretised exactly over the hold intervals with the matrix exponential
(Van Loan's block form ``expm([[A, B], [0, 0]] h)``).  The latency
``L = (m + phi) T`` becomes m whole-sample delay states plus a split hold
interval: ``x+ = Phi x + e^{A (1 - phi) T} Gamma(phi T) u_(k-m-1) +
Gamma((1 - phi) T) u_(k-m)`` with ``Gamma(h) = int_0^h e^{A s} ds B`` (the
modified z-transform; Franklin, Powell & Workman, *Digital Control of Dynamic
Systems*, 3rd ed., Sec. 4.3.4).  The controller enters through the Jacobian of
its step (:attr:`~wingctl.sampled.SampledController.step_p`, AD) at the same
point.  The covariance states are dropped when they do not reach the
estimate, the integral or the command (at a fixed point with zero innovation
the gain multiplies a zero innovation, so they do not): the loop has the
plant, the estimate, the integral and the held commands.

Breaks (as :func:`wingctl.analysis.point.loop_transfer`): ``P_cmd`` (the
command between the controller and the hold), ``theta_meas`` (the e-skin
sample into the controller: observer and PI) and ``P_meas`` (the pressure
sample into the observer).  ``L = -G`` with G from the break input to the
break output, the other breaks closed: the closed loop is ``1/(1 + L)``, and
:func:`wingctl.analysis.robust.break_margins` works on it as it is (discrete,
dt = T).

:class:`SampledAnalyser` builds the CasADi functions once; tuning values are
parameters (:meth:`SampledAnalyser.tuning`), so a tuner calls it at many
operating points and designs without rebuilding anything.
"""

from __future__ import annotations

import math

import casadi as ca
import control as ct
import numpy as np
import scipy.linalg

from ..blocks.base import resolve
from ..params import WingParams
from .loop import SampledLoop, sampled_loop
from .sampling import Sampling, check_sampling

__all__ = ["BREAKS", "SampledAnalyser", "sampled_loop_transfer", "sampled_margins"]

#: The breaks of the sampled loop, in the torn system's input/output order.
BREAKS = ("P_cmd", "theta_meas", "P_meas")


def _zoh(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(e^{A h}, int_0^h e^{A s} ds B): exact zero-order hold over h s (Van Loan)."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * h, B * h
    E = scipy.linalg.expm(M)
    return E[:n, :n], E[:n, n:]


class SampledAnalyser:
    """Discrete linear analysis of a sampled loop, built once (module notes).

    Parameters
    ----------
    params : WingParams, optional
        The wing and design (default: the paper's).
    sampling : Sampling
        Rate and latency.
    Q, R : optional
        Observer tuning of the design (see :func:`~wingctl.sampled.controller_step`).
    observer_hydro : {"quasi-steady", "unsteady"}
        What the observer believes.
    loop : SampledLoop, optional
        A loop built before.
    check_rate : bool
        Refuse a rate below :func:`~wingctl.sampled.min_sample_rate`.

    Examples
    --------
    >>> from wingctl.sampled import Sampling
    >>> from wingctl.sampled.linear import SampledAnalyser
    >>> an = SampledAnalyser(None, Sampling(100.0))
    >>> an.stable(0.2, 0.0)
    True
    """

    def __init__(
        self,
        params: WingParams | None = None,
        sampling: Sampling | None = None,
        *,
        Q=None,
        R: float | None = None,
        observer_hydro: str = "quasi-steady",
        loop: SampledLoop | None = None,
        check_rate: bool = True,
    ) -> None:
        if sampling is None:
            raise TypeError("SampledAnalyser needs a Sampling")
        self.params = resolve(params)
        if check_rate:
            check_sampling(sampling, self.params)
        self.sampling = sampling
        self.loop = loop or sampled_loop(
            self.params, sampling, Q=Q, R=R, observer_hydro=observer_hydro
        )
        lp = self.loop
        c = lp.controller
        nx = len(lp.plant_labels)
        xp, u, al = ca.SX.sym("xp", nx), ca.SX.sym("u"), ca.SX.sym("alpha")
        pp = ca.SX.sym("pp", lp.pp.size)
        f = lp.plant_f(xp, u, al, pp)
        y = lp.plant_out(xp, al, pp)
        self._plant_jac = ca.Function(
            "plant_jac",
            [xp, u, al, pp],
            [ca.jacobian(f, xp), ca.jacobian(f, u), ca.jacobian(y[[3, 2]], xp)],
        )
        xc = ca.SX.sym("xc", len(c.state_labels))
        th, Pm, Fr = ca.SX.sym("th"), ca.SX.sym("Pm"), ca.SX.sym("F")
        pc = ca.SX.sym("pc", c.p.size)
        xn, cmd = c.step_p(xc, th, Pm, Fr, pc)[:2]
        ins = ca.vertcat(th, Pm)
        self._ctrl_jac = ca.Function(
            "ctrl_jac",
            [xc, th, Pm, Fr, pc],
            [
                ca.jacobian(xn, xc),
                ca.jacobian(xn, ins),
                ca.jacobian(cmd, xc),
                ca.jacobian(cmd, ins),
            ],
        )
        self._guesses: dict = {}

    # -- tuning ------------------------------------------------------------------------
    def tuning(self, **values) -> np.ndarray:
        """The controller parameter vector with kp, ki, kt, Q, R or leak changed
        (:meth:`~wingctl.sampled.SampledController.params_with`)."""
        return self.loop.controller.params_with(**values)

    # -- the linearisation ---------------------------------------------------------------
    def fixed_point(self, F_ref, alpha, scale=1.0, bias=0.0, pc=None) -> np.ndarray:
        """The loop's fixed point (reusing the last one at the same point as the start)."""
        pp = self.loop.plant_params(scale, bias)
        key = (float(F_ref), float(alpha), float(scale), float(bias))
        X = self.loop.trim(F_ref, alpha, pp, pc, x_guess=self._guesses.get(key))
        if len(self._guesses) > 256:
            self._guesses.clear()
        self._guesses[key] = X
        return X

    def torn(self, F_ref=None, alpha=0.0, scale=1.0, bias=0.0, pc=None) -> ct.StateSpace:
        """The loop torn at the three breaks, linearised: inputs ``<break>_in``, outputs the
        breaks, dt = T."""
        F_ref = self.params.F_ref if F_ref is None else F_ref
        lp, s = self.loop, self.sampling
        c = lp.controller
        pc = c.p if pc is None else np.asarray(pc, float)
        pp = lp.plant_params(scale, bias)
        X = self.fixed_point(F_ref, alpha, scale, bias, pc)
        nx, ncs = len(lp.plant_labels), len(c.state_labels)
        xp, xc = X[:nx], X[nx : nx + ncs]
        yk = np.array(lp.plant_out(xp, alpha, pp), float).ravel()
        u_star = float(yk[2])  # at rest the command is the pressure
        A, B, Cy = (np.array(v, float) for v in self._plant_jac(xp, u_star, alpha, pp))
        Fx, Fu, Hx, Hu = (np.array(v, float) for v in self._ctrl_jac(xc, yk[3], yk[2], F_ref, pc))
        keep = _coupled(c, Fx, Hx)
        Fx, Fu, Hx = Fx[np.ix_(keep, keep)], Fu[keep], Hx[:, keep]
        T, m, phi, nq = s.period_s, s.whole_samples, s.fraction, s.queue_length
        Phi2, G2 = _zoh(A, B, (1.0 - phi) * T)
        if phi > 0:
            Phi1, G1 = _zoh(A, B, phi * T)
            Phi, G_old = Phi2 @ Phi1, Phi2 @ G1
        else:
            Phi, G_old = Phi2, None
        nr = len(keep)
        n = nx + nr + nq
        Ad, Bd = np.zeros((n, n)), np.zeros((n, 3))
        Cd, Dd = np.zeros((3, n)), np.zeros((3, 3))
        ip, ic = slice(0, nx), slice(nx, nx + nr)

        def feed(j: int, G: np.ndarray) -> None:  # s[j] = w_P (j = 0) or q_j into the plant
            if j == 0:
                Bd[ip, 0] += G.ravel()
            else:
                Ad[ip, nx + nr + j - 1] += G.ravel()

        Ad[ip, ip] = Phi
        feed(m, G2)
        if G_old is not None:
            feed(m + 1, G_old)
        Ad[ic, ic], Bd[ic, 1:] = Fx, Fu
        if nq:
            Bd[nx + nr, 0] = 1.0
            for j in range(1, nq):
                Ad[nx + nr + j, nx + nr + j - 1] = 1.0
        Cd[0, ic], Dd[0, 1:] = Hx.ravel(), Hu.ravel()
        Cd[1, ip], Cd[2, ip] = Cy[0], Cy[1]
        labels = [*lp.plant_labels, *[f"controller_{c.state_labels[i]}" for i in keep]]
        labels += [f"hold_u{j + 1}" for j in range(nq)]
        # states in units of their typical size (Pa next to rad): a balanced realisation
        S = lp.scales()[[*range(nx), *[nx + i for i in keep], *range(nx + ncs, nx + ncs + nq)]]
        return ct.ss(
            Ad * (S[None, :] / S[:, None]),
            Bd / S[:, None],
            Cd * S[None, :],
            Dd,
            T,
            inputs=[f"{b}_in" for b in BREAKS],
            outputs=list(BREAKS),
            states=labels,
            name="sampled_torn",
        )

    def loop_transfer(self, at: str, F_ref=None, alpha=0.0, scale=1.0, bias=0.0, pc=None):
        """L at a break (closed loop 1/(1 + L)), dt = T: :func:`sampled_loop_transfer`."""
        return transfer_at(self.torn(F_ref, alpha, scale, bias, pc), at)

    def closed_loop_poles(self, F_ref=None, alpha=0.0, scale=1.0, bias=0.0, pc=None):
        """Eigenvalues of the closed sampled loop (z-plane)."""
        G = self.torn(F_ref, alpha, scale, bias, pc)
        return np.linalg.eigvals(_close_all(G))

    def stable(self, F_ref=None, alpha=0.0, scale=1.0, bias=0.0, pc=None) -> bool:
        """Whether every closed-loop eigenvalue is inside the unit circle."""
        lam = self.closed_loop_poles(F_ref, alpha, scale, bias, pc)
        return bool(np.max(np.abs(lam)) < 1.0)

    def margins(self, F_ref=None, alpha=0.0, scale=1.0, bias=0.0, pc=None, breaks=BREAKS) -> dict:
        """``{break: BreakMargins}`` of the discrete loop at each break
        (:func:`wingctl.analysis.robust.break_margins`)."""
        from ..analysis.robust import break_margins

        G = self.torn(F_ref, alpha, scale, bias, pc)
        return {at: break_margins(transfer_at(G, at), at) for at in breaks}


def _coupled(c, Fx: np.ndarray, Hx: np.ndarray) -> list[int]:
    """Controller states to keep: all but the covariance entries when these reach neither
    the other states nor the command."""
    n = c.n_estimates
    cov = list(range(n, len(c.state_labels) - 1))
    rest = [i for i in range(len(c.state_labels)) if i not in cov]
    reach = max(np.max(np.abs(Fx[np.ix_(rest, cov)])), np.max(np.abs(Hx[:, cov])))
    scale = max(1.0, np.max(np.abs(Fx[np.ix_(rest, rest)])), np.max(np.abs(Hx)))
    return rest if reach <= 1e-9 * scale else list(range(len(c.state_labels)))


def _close_all(G: ct.StateSpace) -> np.ndarray:
    """State matrix with every break closed (w = z)."""
    D = np.asarray(G.D)
    K = np.linalg.solve(np.eye(3) - D, np.asarray(G.C))
    return np.asarray(G.A) + np.asarray(G.B) @ K


def transfer_at(G: ct.StateSpace, at: str) -> ct.StateSpace:
    """``L = -G_at`` of a torn sampled loop, the other breaks closed."""
    if at not in BREAKS:
        raise ValueError(f"at = {at!r}: the loop is broken at one of {list(BREAKS)}")
    o = BREAKS.index(at)
    cl = [i for i in range(3) if i != o]
    A, B, C, D = (np.asarray(M) for M in (G.A, G.B, G.C, G.D))
    M = np.linalg.inv(np.eye(2) - D[np.ix_(cl, cl)])
    Kx = M @ C[cl]  # w_c = Kx x + Kw w_o
    Kw = M @ D[np.ix_(cl, [o])]
    Ac = A + B[:, cl] @ Kx
    Bc = B[:, [o]] + B[:, cl] @ Kw
    Cc = C[[o]] + D[np.ix_([o], cl)] @ Kx
    Dc = D[np.ix_([o], [o])] + D[np.ix_([o], cl)] @ Kw
    return ct.ss(
        Ac,
        Bc,
        -Cc,
        -Dc,
        G.dt,
        inputs=[f"{at}_in"],
        outputs=[at],
        states=G.state_labels,
        name=f"L_{at}",
    )


def sampled_loop_transfer(
    params: WingParams | None,
    sampling: Sampling,
    F_ref: float | None,
    alpha: float,
    at: str,
    *,
    eskin_scale: float = 1.0,
    eskin_bias: float = 0.0,
) -> ct.StateSpace:
    """The sampled loop's transfer function at a break (module notes), dt = 1/f_s.

    Parameters
    ----------
    params : WingParams or None
        Wing and design.
    sampling : Sampling
        Rate and latency.
    F_ref, alpha : float
        Operating point: lift reference (N; None: ``params.F_ref``) and angle of
        attack (rad).
    at : {"P_cmd", "theta_meas", "P_meas"}
        The break.
    eskin_scale, eskin_bias : float
        E-skin scale g and bias b (rad).

    Returns
    -------
    control.StateSpace
        SISO, discrete (dt = T s), closed loop ``1/(1 + L)``.
    """
    an = SampledAnalyser(params, sampling)
    return an.loop_transfer(at, F_ref, alpha, eskin_scale, eskin_bias)


def sampled_margins(
    params: WingParams | None,
    sampling: Sampling,
    F_ref: float | None = None,
    alpha: float = 0.0,
    *,
    eskin_scale: float = 1.0,
    eskin_bias: float = 0.0,
) -> dict:
    """``{break: BreakMargins}`` of the sampled loop (see :meth:`SampledAnalyser.margins`)."""
    return SampledAnalyser(params, sampling).margins(F_ref, alpha, eskin_scale, eskin_bias)


def delay_margin_estimate(continuous_s: float, sampling: Sampling) -> float:
    """The first-order estimate of a sampled loop's delay margin: the continuous one less
    the latency and the hold's half period, s (``math.inf`` stays inf)."""
    if math.isinf(continuous_s):
        return continuous_s
    return continuous_s - sampling.latency_s - 0.5 * sampling.period_s
