"""Static equilibria of the wing: theta(P, alpha), trim, reachable lift, rejection range.

With the linear lift torque the equilibrium of Eq. (wingdynamicsform),
k theta + n k_a(P) (theta - theta_nat) + tau_l(theta, alpha) = 0, is linear
in theta, so theta(P, alpha) is in closed form and unique whenever the total
stiffness k + n k_a(P) + tau_theta is positive (checked by WingParams).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from ..errors import UnreachableLiftError
from ..params import WingParams
from .lift import lift_force, lift_inverse, lift_torque
from .stiffness import tail_stiffness, tube_stiffness

__all__ = [
    "ControlledSteadyState",
    "TrimPoint",
    "UnreachableLiftError",
    "controlled_steady_state",
    "equilibrium_pressure",
    "equilibrium_terms",
    "equilibrium_theta",
    "full_rejection_range",
    "lift_range",
    "theta_from_terms",
    "trim",
]


@dataclass(frozen=True)
class TrimPoint:
    """A steady state: curvature ``theta`` (rad) and pressure ``P`` (Pa) giving
    lift ``F_l`` (N) at angle of attack ``alpha`` (rad)."""

    theta: float
    P: float
    F_l: float
    alpha: float


def equilibrium_theta(P: ArrayLike, alpha: ArrayLike, params: WingParams) -> np.ndarray:
    """Equilibrium curvature theta(P, alpha), rad, in closed form.

    ``theta = (n k_a theta_nat - tau_alpha alpha - tau_0) / (k + n k_a + tau_theta)``
    with ``k_a = k_a(P)``.

    Parameters
    ----------
    P : array_like
        Tube pressure, Pa.
    alpha : array_like
        Angle of attack, rad (broadcasts against ``P``).
    params : WingParams
        The wing.

    Returns
    -------
    ndarray
        Curvature angle, rad.
    """
    alpha = np.asarray(alpha, float)
    return theta_from_terms(equilibrium_terms(P, params), alpha, params)


def equilibrium_terms(P: ArrayLike, params: WingParams) -> tuple[np.ndarray, np.ndarray]:
    """The pressure's part of :func:`equilibrium_theta`: ``(n k_a theta_nat, k + n k_a +
    tau_theta)`` at P (Pa), in N m and N m/rad (a study at fixed pressures keeps them)."""
    nka = params.n_tubes * tube_stiffness(np.asarray(P, float), params)
    return nka * params.theta_nat, tail_stiffness(params) + nka + params.tau_theta


def theta_from_terms(terms, alpha: np.ndarray, params: WingParams) -> np.ndarray:
    """:func:`equilibrium_theta` from :func:`equilibrium_terms`, rad (the same operations,
    so the same bits)."""
    top, den = terms
    return (top - params.tau_alpha * alpha - params.tau_0) / den


def _required_nka(theta: float, alpha: float, params: WingParams) -> float:
    """n k_a that holds theta at alpha in equilibrium, N m/rad."""
    return float(
        (tail_stiffness(params) * theta + lift_torque(theta, alpha, params))
        / (params.theta_nat - theta)
    )


def equilibrium_pressure(theta: float, alpha: float, params: WingParams) -> float:
    """Pressure holding curvature theta (rad) at alpha (rad) in equilibrium, Pa.

    Raises
    ------
    UnreachableLiftError
        When no pressure in [P_min, P_max] gives that curvature.
    """
    lo, hi = params.P_min, params.P_max
    th_lo, th_hi = (float(equilibrium_theta(p, alpha, params)) for p in (lo, hi))
    if not min(th_lo, th_hi) <= theta <= max(th_lo, th_hi):
        raise UnreachableLiftError(
            f"curvature theta = {theta:.6g} rad is not reachable at alpha = {alpha:.6g} rad: "
            f"the wing reaches [{min(th_lo, th_hi):.6g}, {max(th_lo, th_hi):.6g}] rad "
            f"with P in [{lo:g}, {hi:g}] Pa"
        )
    if theta == th_lo:
        return lo
    if theta == th_hi:
        return hi
    target = _required_nka(theta, alpha, params)
    f = lambda p: params.n_tubes * float(tube_stiffness(p, params)) - target  # noqa: E731
    return float(brentq(f, lo, hi, xtol=1e-9, rtol=1e-14))


def lift_range(alpha: float, params: WingParams) -> tuple[float, float]:
    """Steady lift reachable at alpha with P in [P_min, P_max], (F_min, F_max) in N."""
    F = [
        float(lift_force(equilibrium_theta(p, alpha, params), alpha, params))
        for p in (params.P_min, params.P_max)
    ]
    return min(F), max(F)


def trim(F_ref: float, alpha: float, params: WingParams) -> TrimPoint:
    """Steady curvature and pressure giving lift F_ref (N) at alpha (rad).

    Parameters
    ----------
    F_ref : float
        Lift reference, N.
    alpha : float
        Angle of attack, rad.
    params : WingParams
        The wing (uses its lift fit, stiffness and pressure limits).

    Returns
    -------
    TrimPoint
        ``theta`` (rad) from the inverse lift fit and ``P`` (Pa) in
        [P_min, P_max] holding it.

    Raises
    ------
    UnreachableLiftError
        Naming the achievable lift range at that alpha.

    Examples
    --------
    >>> from wingctl import WingParams
    >>> from wingctl.model.statics import trim
    >>> tp = trim(0.2, 0.0, WingParams())
    >>> round(tp.theta, 4), round(tp.P / 1e3, 1)
    (0.4703, 53.6)
    """
    for name, v in (("F_ref", F_ref), ("alpha", alpha)):
        if not np.isfinite(v):
            raise ValueError(f"{name} = {v!r} is not finite")
    F_lo, F_hi = lift_range(alpha, params)
    if not F_lo <= F_ref <= F_hi:
        raise UnreachableLiftError(
            f"lift reference {F_ref:g} N is not reachable at alpha = {alpha:g} rad: "
            f"the achievable lift range is [{F_lo:.4f}, {F_hi:.4f}] N "
            f"(P in [{params.P_min:g}, {params.P_max:g}] Pa)"
        )
    theta = float(lift_inverse(F_ref, alpha, params))
    P = equilibrium_pressure(theta, alpha, params)
    return TrimPoint(theta=theta, P=P, F_l=float(F_ref), alpha=float(alpha))


@dataclass(frozen=True)
class ControlledSteadyState(TrimPoint):
    """The steady state a saturated lift controller reaches (see :func:`controlled_steady_state`).

    ``saturated`` tells whether the pressure sits at a limit; ``F_l`` is then the lift
    actually reached, not the reference.
    """

    saturated: bool = False


def controlled_steady_state(
    F_ref: float, alpha: float, params: WingParams
) -> ControlledSteadyState:
    """Where a lift controller with pressure limits settles, for F_ref (N) at alpha (rad).

    The trim when it exists.  Otherwise the pressure sits at the limit on the
    reference's side (P_max when the required curvature exceeds what P_max gives,
    else P_min) and the lift is what that pressure gives.  This is the steady state of
    :func:`wingctl.closed_loop`, whose back-calculation anti-windup holds the
    integrator at the limit.
    """
    try:
        tp = trim(F_ref, alpha, params)
        return ControlledSteadyState(tp.theta, tp.P, tp.F_l, tp.alpha, False)
    except UnreachableLiftError:
        wants_more = lift_inverse(F_ref, alpha, params) > equilibrium_theta(
            params.P_max, alpha, params
        )
        P = params.P_max if wants_more else params.P_min
        th = float(equilibrium_theta(P, alpha, params))
        return ControlledSteadyState(
            th, P, float(lift_force(th, alpha, params)), float(alpha), True
        )


def full_rejection_range(F_ref: float, params: WingParams) -> tuple[float, float]:
    """Angles of attack at which F_ref can be held in steady state, (alpha_lo, alpha_hi) rad.

    Steady lift at a pressure limit is affine in alpha, so the bounds are
    where the lift at P_max (low alpha) and at P_min (high alpha) equals F_ref.
    """
    bounds = []
    for p in (params.P_max, params.P_min):
        F0 = float(lift_force(equilibrium_theta(p, 0.0, params), 0.0, params))
        F1 = float(lift_force(equilibrium_theta(p, 1.0, params), 1.0, params))
        bounds.append((F_ref - F0) / (F1 - F0))
    return min(bounds), max(bounds)
