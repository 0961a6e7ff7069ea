"""The linear analysis of the loop at one operating point.

:class:`Analyser` builds the loops of a wing once; :meth:`Analyser.analyse`
trims, linearises the torn loop (:func:`wingctl.analysis.linear.torn_loop`)
exactly (automatic differentiation) and derives from that one linearisation:

- the loop transfer functions broken at the pressure command, at the
  curvature measurement and at the pressure sensor, and their margins;
- the bandwidths of the actuated wing (P_cmd -> theta) and of the closed
  curvature loop (theta_ref -> theta);
- the gust path alpha -> F_l with and without control and the
  disturbance-rejection measures;
- the closed-loop poles, the poles with alpha known (the controller's), the
  observer's error poles A - K C and the covariance modes.

:func:`analyse` is the one-call form.
"""

from __future__ import annotations

import control as ct
import numpy as np

from ..blocks.base import resolve
from ..params import WingParams
from ..system import closed_loop, loop_model
from .frequency import bandwidth
from .linear import BREAKS, close, linearize, select, torn_loop
from .linear_analysis import LinearAnalysis, sort_poles
from .margins import loop_margins, rejection
from .operating import OperatingPoint, error_dynamics, operating_point

__all__ = [
    "Analyser",
    "LinearAnalysis",
    "analyse",
    "loop_transfer",
    "lqe_gain",
    "observer_error_dynamics",
]


def loop_transfer(lin: ct.StateSpace, at: str) -> ct.StateSpace:
    """The loop transfer function of a linearised torn loop, broken at ``at``.

    Every other break of :data:`BREAKS` is closed; ``L = -G`` where G is the
    response of the signal ``at`` to its input ``at_in``, so the closed loop
    is ``1/(1 + L)`` and L has positive gain at low frequency.

    Parameters
    ----------
    lin : control.StateSpace
        The linearised :func:`~wingctl.analysis.linear.torn_loop`.
    at : {"P_cmd", "theta_meas", "P_meas"}
        Where to break the loop.

    Returns
    -------
    control.StateSpace
        SISO, input ``at_in``, output ``at``; states structurally disconnected
        from the loop (the covariance) removed.
    """
    if at not in ("P_cmd", "theta_meas", "P_meas"):
        raise ValueError(f"at = {at!r}: the loop is broken at 'P_cmd', 'theta_meas' or 'P_meas'")
    others = [b for b in BREAKS if b != at]
    return select(close(lin, others), [f"{at}_in"], [at], name=f"L_{at}", sign=-1.0)


def observer_error_dynamics(loop, op: OperatingPoint) -> tuple[np.ndarray, np.ndarray]:
    """(A - K C, K) of the loop's EKF at an operating point's steady covariance.

    Parameters
    ----------
    loop : control.InterconnectedSystem
        The closed loop the operating point belongs to.
    op : OperatingPoint
        Where (its covariance is the steady one).

    Returns
    -------
    (ndarray (n, n), ndarray (n,))
        Error-dynamics matrix and Kalman gain ``Sigma C^T / R`` (1/s).
    """
    A_err, K, _ = error_dynamics(loop, op.state, op.alpha)
    return A_err, K


def lqe_gain(res: LinearAnalysis) -> np.ndarray:
    """Kalman gain from ``ct.lqe`` on the linearised extended plant, 1/s.

    The wing's rows of the torn loop's linearisation (states theta,
    theta_dot; the alpha column as the third, constant state) form the
    extended plant of Eq. (extendedstate); ``ct.lqe(A, I, C, Q, R)`` with the
    observer's Q and R must give the gain the EKF settles to
    (:attr:`LinearAnalysis.observer_gain`, from its steady covariance).

    Parameters
    ----------
    res : LinearAnalysis
        An analysis (its ``torn`` linearisation and observer tuning).

    Returns
    -------
    ndarray (3,)
        Gains on theta, theta_dot and alpha.
    """
    lin = res.torn
    iw = [lin.state_labels.index(s) for s in ("wing_theta", "wing_theta_dot")]
    ia = lin.input_labels.index("alpha")
    A = np.zeros((3, 3))
    A[:2, :2] = lin.A[np.ix_(iw, iw)]
    A[:2, 2] = lin.B[iw, ia]
    L, _, _ = ct.lqe(A, np.eye(3), np.array([[1.0, 0.0, 0.0]]), res.Q, np.array([[res.R]]))
    return np.asarray(L, dtype=float).ravel()


class Analyser:
    """The loops of one wing, built once, linearised at any operating point.

    Parameters
    ----------
    params : WingParams, optional
        Default: the paper's wing, gains and observer tuning.
    Q, R : optional
        Observer tuning overrides (see :func:`wingctl.observer`).
    observer : str
        Which observer the loop has: ``"default"`` (the paper's, on the
        quasi-steady wing, whatever ``params.hydro`` is) or ``"unsteady"`` (the
        observer given the wing in water); see :func:`wingctl.system.gust_loop`.
    sensor : Block, optional
        The e-skin (default the ideal ``wingctl.eskin(params)``), e.g.
        ``wingctl.eskin(params, scale=1.01)``: the operating point is then the
        steady state with that reading (:func:`wingctl.system.trim_state`).

    Examples
    --------
    >>> from wingctl.analysis import Analyser
    >>> an = Analyser()
    >>> res = an.analyse(0.2, 0.0)
    >>> round(res.margins_P.phase_margin_deg, 1), round(res.margins_P.gain_margin_db, 1)
    (51.6, 43.7)
    """

    def __init__(
        self,
        params: WingParams | None = None,
        *,
        Q=None,
        R: float | None = None,
        observer: str = "default",
        sensor=None,
    ):
        self.params = resolve(params)
        if sensor is None:
            self.loop = closed_loop(self.params, Q=Q, R=R, observer=observer)
            self.torn = torn_loop(self.params, Q, R, observer=observer)
        else:
            from ..system import gust_loop
            from ..system.loops import CLOSED_LOOP_OUTPUTS

            self.loop = gust_loop(
                self.params,
                sensor=sensor,
                observer=observer,
                Q=Q,
                R=R,
                outputs=list(CLOSED_LOOP_OUTPUTS),
                name="closed_loop",
            )
            self.torn = torn_loop(self.params, Q, R, observer=observer, sensor=sensor)
        self._model = loop_model(self.loop)
        self._torn_model = loop_model(self.torn)
        obs = next(s for s in self.loop.syslist if s.model.info.get("role") == "observer")
        self.observer_info = obs.model.info
        self._sigma_idx = [
            self.loop.state_labels.index(f"{obs.name}_{c}") for c in obs.model.info["covariance"]
        ]

    def operating_point(self, F_ref: float, alpha: float) -> OperatingPoint:
        """:func:`~wingctl.analysis.operating.operating_point` on this wing."""
        return operating_point(F_ref, alpha, loop=self.loop, model=self._model)

    def torn_inputs(self, op: OperatingPoint) -> np.ndarray:
        """The torn loop's input vector at an operating point (the loop's own signals)."""
        lm = self._model
        sig = np.asarray(
            lm.function("signals")(op.state, op.inputs, np.ones(lm.m.numel()), lm.p0)
        ).ravel()
        values = dict(zip(lm.signal_names, sig, strict=True))
        ins = list(self.torn.input_labels)
        u = np.zeros(len(ins))
        u[: len(op.inputs)] = op.inputs
        for k, name in enumerate(ins[len(op.inputs) :], start=len(op.inputs)):
            # the value the receivers of this break see in the closed loop
            dest = next(d for d in _receivers(self.torn, name) if d in values)
            u[k] = values[dest]
        return u

    def linearize(self, op: OperatingPoint) -> ct.StateSpace:
        """The torn loop linearised at ``op`` (exact, named signals)."""
        return linearize(
            self.torn, op.state, self.torn_inputs(op), name="torn_loop_lin", model=self._torn_model
        )

    def analyse(self, F_ref: float | None = None, alpha: float = 0.0) -> LinearAnalysis:
        """Trim at (F_ref, alpha) and analyse; F_ref defaults to ``params.F_ref``.

        Parameters
        ----------
        F_ref : float, optional
            Lift reference, N.
        alpha : float
            Angle of attack, rad.

        Returns
        -------
        LinearAnalysis

        Raises
        ------
        UnreachableLiftError
            When the operating point does not exist or is saturated.
        """
        F_ref = self.params.F_ref if F_ref is None else F_ref
        return self.at(self.operating_point(F_ref, alpha))

    def at(self, op: OperatingPoint) -> LinearAnalysis:
        """Analyse at a given operating point."""
        lin = self.linearize(op)
        cl = close(lin, BREAKS, name="closed_loop_lin")
        L_P = loop_transfer(lin, "P_cmd")
        L_T = loop_transfer(lin, "theta_meas")
        L_S = loop_transfer(lin, "P_meas")
        aw = select(lin, ["P_cmd_in"], ["theta"], name="actuated_wing")
        cu = select(
            close(lin, ["P_cmd", "theta_meas", "alpha_hat"]),
            ["theta_ref_in"],
            ["theta"],
            name="curvature_loop",
        )
        g_open = select(lin, ["alpha"], ["F_l"], name="gust_open")
        g_closed = select(cl, ["alpha"], ["F_l"], name="gust_closed")
        ka = select(
            close(lin, ["P_cmd", "theta_meas", "theta_ref"], substitute={"alpha_hat_in": "alpha"}),
            ["F_ref", "alpha"],
            ["theta", "F_l"],
            name="known_alpha",
        )
        A_err, K = observer_error_dynamics(self.loop, op)
        poles = np.linalg.eigvals(cl.A)
        sig = self._sigma_idx
        return LinearAnalysis(
            op=op,
            torn=lin,
            closed_loop=cl,
            loop_P=L_P,
            loop_theta=L_T,
            margins_P=loop_margins(L_P),
            margins_theta=loop_margins(L_T),
            actuated_wing=aw,
            curvature_loop=cu,
            bandwidth_P_cmd_theta=bandwidth(aw),
            bandwidth_theta_ref_theta=bandwidth(cu),
            gust_open=g_open,
            gust_closed=g_closed,
            rejection=rejection(g_closed, g_open),
            known_alpha=ka,
            poles=sort_poles(poles),
            known_alpha_poles=sort_poles(np.linalg.eigvals(ka.A)),
            observer_poles=sort_poles(np.linalg.eigvals(A_err)),
            covariance_poles=sort_poles(np.linalg.eigvals(cl.A[np.ix_(sig, sig)])),
            observer_gain=K,
            Q=self.observer_info["Q"],
            R=self.observer_info["R"],
            loop_Pmeas=L_S,
            margins_Pmeas=loop_margins(L_S),
        )


def analyse(
    F_ref: float | None = None, alpha: float = 0.0, params: WingParams | None = None
) -> LinearAnalysis:
    """Linear analysis of the paper's loop at one operating point.

    Parameters
    ----------
    F_ref : float, optional
        Lift reference, N (default ``params.F_ref``, 0.2 N).
    alpha : float
        Angle of attack, rad.
    params : WingParams, optional
        Default: the paper's wing.

    Returns
    -------
    LinearAnalysis
        Margins, bandwidths, rejection and poles; ``.summary()`` for a dict.

    Examples
    --------
    >>> import wingctl
    >>> res = wingctl.analyse(0.2, 0.0)
    >>> round(res.margins_P.crossover, 2), round(res.bandwidth_P_cmd_theta, 3)
    (3.15, 0.944)
    """
    return Analyser(params).analyse(F_ref, alpha)


def _receivers(torn, input_name: str) -> list[str]:
    """Block inputs ("block.input") fed by one loop input of a loop."""
    q = list(torn.input_labels).index(input_name)
    Im = np.asarray(torn.input_map)
    out, row = [], 0
    for sub in torn.syslist:
        for name in sub.input_labels:
            if Im[row, q] != 0:
                out.append(f"{sub.name}.{name}")
            row += 1
    return out
