"""The result of a linear analysis at one operating point, and its JSON summary."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control as ct
import numpy as np

from .margins import Margins, Rejection, damping
from .operating import OperatingPoint

__all__ = ["LinearAnalysis", "sort_poles"]


def sort_poles(p: np.ndarray) -> np.ndarray:
    """Poles in a fixed order (by real part, then imaginary part)."""
    p = np.asarray(p, dtype=complex)
    return p[np.lexsort((p.imag, p.real))]


def _pairs(p) -> list[list[float]]:
    return [[float(z.real), float(z.imag)] for z in sort_poles(p)]


def _json(v: float) -> float | None:
    """JSON has no inf/nan: they become null (None)."""
    return float(v) if math.isfinite(v) else None


@dataclass(frozen=True)
class LinearAnalysis:
    """Linear analysis of the loop at one operating point (see :class:`Analyser`).

    Attributes
    ----------
    op : OperatingPoint
        Where.
    torn : control.StateSpace
        The torn loop's linearisation, from which everything else follows.
    closed_loop : control.StateSpace
        Every break closed: inputs F_ref, alpha, theta_noise.
    loop_P, loop_theta, loop_Pmeas : control.StateSpace
        Loop transfer functions broken at the pressure command, at the
        curvature measurement and at the pressure sensor (closed loop 1/(1 + L)).
    margins_P, margins_theta, margins_Pmeas : Margins
        Their margins.
    actuated_wing, curvature_loop : control.StateSpace
        P_cmd -> theta (actuator and wing) and theta_ref -> theta (the closed
        curvature loop, observer path open).
    bandwidth_P_cmd_theta, bandwidth_theta_ref_theta : float
        Their -3 dB bandwidths, rad/s.
    gust_open, gust_closed : control.StateSpace
        alpha -> F_l at constant pressure and with control.
    rejection : Rejection
        Disturbance-rejection measures.
    known_alpha : control.StateSpace
        The loop with alpha fed to the lift inversion instead of alpha_hat.
    poles, known_alpha_poles, observer_poles, covariance_poles : ndarray
        Closed-loop poles (all states), the controller's (alpha known), the
        observer's error poles eig(A - K C), and the covariance modes (the
        closed loop's covariance block), rad/s.
    observer_gain : ndarray (3,)
        Steady Kalman gain K, 1/s.
    Q, R : ndarray (3, 3), float
        The observer's tuning.
    """

    op: OperatingPoint
    torn: ct.StateSpace = field(repr=False)
    closed_loop: ct.StateSpace = field(repr=False)
    loop_P: ct.StateSpace = field(repr=False)
    loop_theta: ct.StateSpace = field(repr=False)
    margins_P: Margins
    margins_theta: Margins
    actuated_wing: ct.StateSpace = field(repr=False)
    curvature_loop: ct.StateSpace = field(repr=False)
    bandwidth_P_cmd_theta: float
    bandwidth_theta_ref_theta: float
    gust_open: ct.StateSpace = field(repr=False)
    gust_closed: ct.StateSpace = field(repr=False)
    rejection: Rejection
    known_alpha: ct.StateSpace = field(repr=False)
    poles: np.ndarray = field(repr=False)
    known_alpha_poles: np.ndarray = field(repr=False)
    observer_poles: np.ndarray = field(repr=False)
    covariance_poles: np.ndarray = field(repr=False)
    observer_gain: np.ndarray = field(repr=False)
    Q: np.ndarray = field(repr=False)
    R: float = field(repr=False)
    loop_Pmeas: ct.StateSpace = field(repr=False, default=None)
    margins_Pmeas: Margins | None = None

    @property
    def slowest_pole(self) -> complex:
        """The closed-loop pole with the largest real part, rad/s."""
        return complex(sort_poles(self.poles)[-1])

    @property
    def least_damped_pole(self) -> complex:
        """The closed-loop pole with the smallest damping ratio, rad/s."""
        return complex(self.poles[int(np.argmin(damping(self.poles)))])

    def summary(self) -> dict:
        """JSON-ready numbers (inf and nan as None): the ``wingctl analyse --json`` keys."""
        mP, mT, rj = self.margins_P, self.margins_theta, self.rejection
        s, d = self.slowest_pole, self.least_damped_pole
        return {
            "F_ref_N": self.op.F_ref,
            "alpha_rad": self.op.alpha,
            "theta_rad": self.op.theta,
            "P_Pa": self.op.P,
            "crossover_rad_s": _json(mP.crossover),
            "phase_margin_deg": _json(mP.phase_margin_deg),
            "gain_margin_db": _json(mP.gain_margin_db),
            "gain_margin_freq_rad_s": _json(mP.gain_margin_freq),
            "stability_margin": _json(mP.stability_margin),
            "theta_meas_crossover_rad_s": _json(mT.crossover),
            "theta_meas_phase_margin_deg": _json(mT.phase_margin_deg),
            "theta_meas_gain_margin_db": _json(mT.gain_margin_db),
            "theta_meas_gain_margin_freq_rad_s": _json(mT.gain_margin_freq),
            "theta_meas_gain_range": [_json(mT.gain_lower), _json(mT.gain_upper)],
            "theta_meas_stability_margin": _json(mT.stability_margin),
            "bandwidth_P_cmd_theta_rad_s": _json(self.bandwidth_P_cmd_theta),
            "bandwidth_theta_ref_theta_rad_s": _json(self.bandwidth_theta_ref_theta),
            "rejection_bandwidth_rad_s": _json(rj.bandwidth),
            "rejection_limit_rad_s": _json(rj.limit),
            "rejection_peak": _json(rj.peak),
            "rejection_peak_freq_rad_s": _json(rj.peak_freq),
            "slowest_pole": [s.real, s.imag],
            "least_damped_pole": [d.real, d.imag],
            "min_damping": float(damping([d])[0]),
            "closed_loop_poles": _pairs(self.poles),
            "known_alpha_poles": _pairs(self.known_alpha_poles),
            "observer_poles": _pairs(self.observer_poles),
            "covariance_poles": _pairs(self.covariance_poles),
            "observer_gain": [float(k) for k in self.observer_gain],
        }
