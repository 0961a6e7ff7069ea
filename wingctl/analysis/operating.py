"""Operating points of the open and closed loop: where the linear analysis is done.

Two independent routes give the same equilibrium:

- :func:`operating_point` uses the closed forms of :mod:`wingctl.model.statics`
  (``trim``) and the loop's ``trim_state`` (the observer at the true state
  with its steady covariance, the integrator holding the trim pressure).
  It is exact and fast, and is what the analysis uses.
- :func:`find_open_loop_operating_point` and
  :func:`find_closed_loop_operating_point` solve ``dx/dt = 0`` numerically
  with ``ct.find_operating_point`` (the Simulink ``findop`` workflow).
  python-control returns ``None`` states when its root finder fails; these
  functions check the result and raise :class:`~wingctl.errors.OperatingPointError`
  with the residual instead.

A linearisation is only defined where the controller's pressure command is
strictly inside its limits (the saturation is a kink), so every operating
point records whether it is saturated and :func:`operating_point` refuses
points within :data:`SATURATION_GUARD_PA` of a limit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np

from ..errors import OperatingPointError, UnreachableLiftError
from ..model.lift import lift_inverse
from ..model.statics import trim
from ..observers.covariance import covariance_from_states, covariance_to_states
from ..params import WingParams
from ..sim import state_scales
from ..system import closed_loop, config, loop_model, open_loop, part, trim_state

__all__ = [
    "SATURATION_GUARD_PA",
    "OperatingPoint",
    "find_closed_loop_operating_point",
    "find_open_loop_operating_point",
    "operating_point",
]

#: A linearisation perturbs the PI command by at most about kp * 1e-6 rad
#: = 0.5 Pa (central differences, step 1e-6); an operating point closer
#: than this to a pressure limit would straddle the saturation's kink.
SATURATION_GUARD_PA = 5.0

#: Largest accepted residual of ``dx/dt = 0``: each derivative divided by the
#: larger of its state's value and typical size (``wingctl.simulate.state_scales``),
#: i.e. a relative rate of change, 1/s.  The root finder is run to a relative
#: step of 1e-13 (:data:`ROOT_OPTIONS`), which leaves residuals below 1e-8.
RESIDUAL_TOL = 1e-6

#: Options of scipy's ``root`` (method hybr) used by ``ct.find_operating_point``;
#: its default xtol (1.5e-8) stops with relative rates up to 3e-4 1/s.
ROOT_OPTIONS = {"xtol": 1e-13}


@dataclass(frozen=True)
class OperatingPoint:
    """An equilibrium of the closed loop at a lift reference and angle of attack.

    Attributes
    ----------
    F_ref : float
        Lift reference, N.
    alpha : float
        Angle of attack, rad.
    theta : float
        Curvature, rad.
    P : float
        Pressure (= command), Pa.
    state : ndarray
        Closed-loop state in the order of ``closed_loop(params).state_labels``.
    state_labels : tuple of str
        Labels of ``state``.
    inputs : ndarray
        Closed-loop inputs ``[F_ref, alpha, theta_noise = 0]``.
    covariance : ndarray (3, 3)
        The observer's steady covariance Sigma.
    saturated : bool
        Whether the pressure command sits at a limit.
    source : str
        ``"trim"`` (closed form) or ``"find_operating_point"``.
    """

    F_ref: float
    alpha: float
    theta: float
    P: float
    state: np.ndarray = field(repr=False)
    state_labels: tuple[str, ...] = field(repr=False)
    inputs: np.ndarray = field(repr=False)
    covariance: np.ndarray = field(repr=False)
    saturated: bool = False
    source: str = "trim"

    def value(self, label: str) -> float:
        """The state named ``label`` (e.g. ``'controller_P_i'``)."""
        return float(self.state[self.state_labels.index(label)])


def _check_finite(**values: float) -> None:
    for name, v in values.items():
        if not np.isfinite(v):
            raise ValueError(f"{name} = {v!r} is not finite")


def _state(loop, x, role: str, name: str) -> float:
    """One block state, found by the block's role."""
    sub = part(loop, role)
    return float(x[list(loop.state_labels).index(f"{sub.name}_{name}")])


def error_dynamics(loop, x, alpha: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A - K C, K, Sigma) of the loop's observer at state x (its own estimate and
    covariance, the pressure it receives), for the paper's disturbance alpha."""
    obs = part(loop, "observer")
    info = obs.model.info
    labels = list(loop.state_labels)
    z = np.array([x[labels.index(f"{obs.name}_{e}")] for e in info["estimates"]])
    S = covariance_from_states(
        np.array([x[labels.index(f"{obs.name}_{c}")] for c in info["covariance"]])
    )
    P = _state(loop, x, "actuator", "P")
    _, _, A, C = (
        np.array(v, dtype=float)
        for v in info["linear"](z, [P], info["process"].plant.param_values, info["leak_rate"])
    )
    K = (S @ C.T).ravel() / info["R"]
    return A - np.outer(K, C.ravel()), K, S


def _from_state(loop, x, u, source: str) -> OperatingPoint:
    p = config(loop)
    labels = tuple(loop.state_labels)
    x = np.asarray(x, dtype=float)
    _, _, sig = error_dynamics(loop, x, float(u[1]))
    P = _state(loop, x, "actuator", "P")
    return OperatingPoint(
        F_ref=float(u[0]),
        alpha=float(u[1]),
        theta=_state(loop, x, "plant", "theta"),
        P=float(P),
        state=x,
        state_labels=labels,
        inputs=np.asarray(u, dtype=float),
        covariance=sig,
        saturated=not (p.P_min < P < p.P_max),
        source=source,
    )


def operating_point(
    F_ref: float, alpha: float, params: WingParams | None = None, *, loop=None, model=None
) -> OperatingPoint:
    """The closed loop's equilibrium at (F_ref, alpha), in closed form.

    Parameters
    ----------
    F_ref : float
        Lift reference, N.
    alpha : float
        Angle of attack, rad.
    params : WingParams, optional
        Default: the paper's wing.
    loop : control.InterconnectedSystem, optional
        A ``closed_loop(params)`` already built (saves rebuilding it).
    model : LoopModel, optional
        ``loop_model(loop)``, if already built (its compiled functions are reused).

    Returns
    -------
    OperatingPoint
        Plant at trim, observer at the true state with the steady (CARE)
        covariance, integrator holding the trim pressure.

    Raises
    ------
    UnreachableLiftError
        When F_ref cannot be held at alpha within the pressure limits, or the
        trim pressure is within ``SATURATION_GUARD_PA`` of a limit (the
        saturation's kink, where no linearisation exists).

    Examples
    --------
    >>> from wingctl.analysis import operating_point
    >>> op = operating_point(0.2, 0.0)
    >>> round(op.theta, 4), round(op.P, 1)
    (0.4703, 53600.6)
    """
    _check_finite(F_ref=F_ref, alpha=alpha)
    loop = closed_loop(params) if loop is None else loop
    p = config(loop)
    u = np.array([F_ref, alpha, 0.0])
    # trim_state finds the trim (wingctl.trim) and, for an unreachable reference,
    # the saturated steady state instead: that is refused here
    x = trim_state(loop, u, model=model)
    op = _from_state(loop, x, u, "trim")
    if not p.P_min + SATURATION_GUARD_PA < op.P < p.P_max - SATURATION_GUARD_PA:
        trim(F_ref, alpha, p)  # raises UnreachableLiftError naming the lift range
        raise UnreachableLiftError(
            f"at F_ref = {F_ref:g} N, alpha = {alpha:g} rad the trim pressure {op.P:.1f} Pa "
            f"is at a pressure limit [{p.P_min:g}, {p.P_max:g}] Pa: the loop saturates "
            "and has no linearisation there"
        )
    return op


def _message(op) -> str:
    """scipy's root message on one line."""
    return " ".join(str(op.result.message).split())


def _scaled_residual(sys, x, u) -> float:
    lm = loop_model(sys)
    scale = np.maximum(np.abs(np.asarray(x, dtype=float)), state_scales(sys))
    f = lm.function("f")(x, u, np.ones(lm.m.numel()), lm.p0)
    r = np.asarray(f, dtype=float).ravel() / scale
    return float(np.max(np.abs(r))) if r.size else 0.0


def find_open_loop_operating_point(
    F_ref: float, alpha: float, params: WingParams | None = None, *, P_guess: float | None = None
) -> dict[str, float]:
    """Solve the actuated wing for the pressure command holding F_ref at alpha.

    ``ct.find_operating_point`` on :func:`wingctl.open_loop` with the lift
    output fixed at F_ref and the angle of attack fixed at alpha; the free
    variables are the three states and the command ``P_cmd``.

    Parameters
    ----------
    F_ref : float
        Lift, N.
    alpha : float
        Angle of attack, rad.
    params : WingParams, optional
        Default: the paper's wing.
    P_guess : float, optional
        Starting pressure, Pa (default: the middle of [P_min, P_max]).

    Returns
    -------
    dict
        ``P_cmd`` (Pa), ``P`` (Pa), ``theta`` (rad), ``theta_dot`` (rad/s),
        ``F_l`` (N), ``residual`` (scaled max |dx/dt|, 1/s).

    Raises
    ------
    OperatingPointError
        When the root finder fails or leaves a residual above
        ``RESIDUAL_TOL`` (its ``residual`` attribute holds it).
    UnreachableLiftError
        When the solution needs a pressure outside [P_min, P_max].
    """
    _check_finite(F_ref=F_ref, alpha=alpha)
    sys = open_loop(params)
    p = config(sys)
    P0 = 0.5 * (p.P_min + p.P_max) if P_guess is None else float(P_guess)
    th0 = float(lift_inverse(F_ref, alpha, p))
    iF = sys.output_labels.index("F_l")
    y0 = np.zeros(sys.noutputs)
    y0[iF] = F_ref
    op = ct.find_operating_point(
        sys,
        [P0, th0, 0.0],
        [P0, alpha],
        y0,
        iu=[sys.input_labels.index("alpha")],
        iy=[iF],
        return_result=True,
        root_kwargs={"options": ROOT_OPTIONS},
    )
    x, u = np.asarray(op.states, float), np.asarray(op.inputs, float)
    res = max(_scaled_residual(sys, x, u), abs(float(op.outputs[iF]) - F_ref))
    if not op.result.success or not np.isfinite(res) or res > RESIDUAL_TOL:
        raise OperatingPointError(
            f"ct.find_operating_point found no open-loop operating point for F_l = {F_ref:g} N "
            f"at alpha = {alpha:g} rad: {_message(op)} "
            f"(scaled residual {res:.3g})",
            residual=res,
        )
    if not p.P_min <= u[0] <= p.P_max:
        raise UnreachableLiftError(
            f"lift {F_ref:g} N at alpha = {alpha:g} rad needs P = {u[0]:.1f} Pa, outside "
            f"the pressure range [{p.P_min:g}, {p.P_max:g}] Pa"
        )
    return {
        "P_cmd": float(u[0]),
        "P": float(x[0]),
        "theta": float(x[1]),
        "theta_dot": float(x[2]),
        "F_l": float(op.outputs[iF]),
        "residual": res,
    }


def find_closed_loop_operating_point(
    F_ref: float,
    alpha: float,
    params: WingParams | None = None,
    *,
    guess: np.ndarray | None = None,
    loop=None,
) -> OperatingPoint:
    """Solve the whole closed loop (plant, EKF with covariance, PI) for ``dx/dt = 0``.

    ``ct.find_operating_point`` with the inputs fixed; all 13 states are
    free, including the six covariance entries, so the root is also the
    solution of the observer's algebraic Riccati equation.

    Parameters
    ----------
    F_ref : float
        Lift reference, N.
    alpha : float
        Angle of attack, rad.
    params : WingParams, optional
        Default: the paper's wing.
    guess : ndarray, optional
        Starting state.  Default, independent of the closed-form trim: the
        pressure and integrator from :func:`find_open_loop_operating_point`
        (mid-range if that fails), the curvature and its estimate at the
        lift inversion's reference, alpha_hat = alpha and the covariance at
        the observer's P0.
    loop : control.InterconnectedSystem, optional
        A ``closed_loop(params)`` already built.

    Returns
    -------
    OperatingPoint
        With ``source = "find_operating_point"``; ``saturated`` is True when
        the equilibrium found has the command at a pressure limit (F_ref not
        reachable at alpha).

    Raises
    ------
    OperatingPointError
        When the root finder fails, leaves a residual above ``RESIDUAL_TOL``
        (relative rates, 1/s), or converges to a covariance that is not
        the stabilising Riccati solution (not positive definite, or A - K C
        not Hurwitz).
    """
    _check_finite(F_ref=F_ref, alpha=alpha)
    loop = closed_loop(params) if loop is None else loop
    p = config(loop)
    u = np.array([F_ref, alpha, 0.0])
    if guess is None:
        # plant first (findop on the open loop), then the whole loop from there
        th = float(lift_inverse(F_ref, alpha, p))
        try:
            Pg = find_open_loop_operating_point(F_ref, alpha, p)["P"]
        except (OperatingPointError, UnreachableLiftError):
            Pg = 0.5 * (p.P_min + p.P_max)
        obs = part(loop, "observer")
        guess = np.r_[Pg, th, 0.0, th, 0.0, alpha, covariance_to_states(obs.model.info["P0"]), Pg]
    guess = np.asarray(guess, dtype=float)
    if guess.shape != (loop.nstates,):
        raise ValueError(f"guess must have {loop.nstates} entries, got shape {guess.shape}")
    op = ct.find_operating_point(
        loop, guess, u, return_result=True, root_kwargs={"options": ROOT_OPTIONS}
    )
    x = np.asarray(op.states, dtype=float)
    res = _scaled_residual(loop, x, u)
    where = f"F_ref = {F_ref:g} N, alpha = {alpha:g} rad"
    if not op.result.success or not np.isfinite(res) or res > RESIDUAL_TOL:
        raise OperatingPointError(
            f"ct.find_operating_point found no closed-loop operating point at {where}: "
            f"{_message(op)} (scaled residual {res:.3g})",
            residual=res,
        )
    out = _from_state(loop, x, u, "find_operating_point")
    A_err, _, _ = error_dynamics(loop, x, alpha)
    if np.linalg.eigvalsh(out.covariance).min() <= 0 or np.linalg.eigvals(A_err).real.max() >= 0:
        raise OperatingPointError(
            f"ct.find_operating_point converged at {where} to a covariance that is not the "
            "stabilising Riccati solution (start from a positive definite guess)",
            residual=res,
        )
    return out
