r"""The alpha_hat (and theta_hat) error that e-skin noise causes: the linearised EKF, derived.

Used by :mod:`wingctl.observers.tuning` to choose R and Q_22 for a noise level, and by
the tests as the bound a noisy simulation must meet.

Linearise about a steady operating point (theta*, P*, alpha*), the trim of
the lift reference by default.  The Riccati equation does not depend on the
measurements, so the covariance sits at the CARE solution S (the
``"trim"`` start of :func:`wingctl.simulate` puts it there) and the gain is
K = S C^T / R.  With the plant exact and alpha constant, the estimation
error e = x_hat - x of x = [theta, theta_dot, alpha] obeys

.. math::  \dot e = (A - K C) e + K v(t) =: F e + K v(t),

v being the e-skin noise (the pressure is known to the observer, so the
error does not depend on the controller: the result holds in open and
closed loop).

*White-noise approximation.*  If v were white with density N_0 = sigma^2/f_s,
the stationary error covariance X_w would solve the Lyapunov equation
F X_w + X_w F^T + N_0 K K^T = 0 (``alpha_std_white``).  It is accurate only
when the filter is slow next to f_s; the paper's tuning has error poles at
-3.2, -101 and -609 rad/s, so at 100 Hz it overstates the alpha_hat error by
25 %.

*Exact for the simulation.*  :func:`wingctl.simulate` interpolates inputs
linearly between grid points (spacing h).  Over one step with end values
v_k, v_{k+1} the error is exactly

.. math::  e_{k+1} = \Phi e_k + \Gamma_0 v_k + \Gamma_1 v_{k+1},

with Phi = e^{F h}, and Gamma_0, Gamma_1 read off the exponential of the
block matrix [[F, K, 0], [0, 0, 1], [0, 0, 0]] h (first-order hold).  A noise
sample held for m = 1/(f_s h) grid steps is constant over m - 1 steps and
ramps over the last, which chains to e_{(j+1)m} = Phi^m e_{jm} + B_0 w_j +
B_1 w_{j+1} for the noise samples w_j ~ N(0, sigma^2).  The augmented state
xi_j = [e_{jm}, w_j] is then a stable linear recursion driven by white noise;
its stationary covariance solves a discrete Lyapunov equation, and the
covariance at each phase i of the noise period follows from
e_{jm+i} = Phi^i e_{jm} + D_i w_j.  ``alpha_std`` is the square root of the
phase-averaged alpha entry: the RMS of alpha_hat - alpha over the grid
points of a long run.  It holds to the accuracy of the linearisation
(sigma << the curvature range) and of the solver (rtol 1e-6).

*Statistics of a finite run.*  The autocovariances at multiples of the
noise period are T_i Acal^l Xi T_i^T.  For a Gaussian error the RMS over n
grid samples has relative standard deviation ``sqrt(c / (2 n / m))`` with
c = sum over all lags of rho(l)^2 (:meth:`NoiseErrorStats.rms_rel_std`,
the largest over the phases, so a conservative bound when m > 1).  Tests
compare a simulated RMS with ``alpha_std`` within 4 of these deviations.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..errors import ParameterError
from ..model.statics import equilibrium_theta, trim
from ..params import WingParams
from .covariance import Q_FLOOR, check_covariances, guarded_q
from .ekf import extended_linear, leak_rates, wing_process

__all__ = ["NoiseErrorStats", "noise_error_stats", "positive"]

_C = np.array([[1.0, 0.0, 0.0]])


def positive(name: str, value, unit: str, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a real number ({unit}), got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        rng = "[0, inf)" if allow_zero else "(0, inf)"
        raise ParameterError(f"{name} = {value!r} {unit} is outside its valid range {rng}")
    return v


@dataclass(frozen=True)
class NoiseErrorStats:
    """Predicted steady estimation error of the linearised EKF driven by e-skin noise.

    Attributes
    ----------
    alpha_std : float
        RMS of alpha_hat - alpha over the grid points, rad (exact for the
        simulation's interpolated noise; see the module notes).
    theta_std : float
        RMS of theta_hat - theta, rad.
    alpha_std_white : float
        The continuous white-noise approximation of ``alpha_std``, rad.
    time_constant : float
        Slowest time constant of the error dynamics A - K C, s.
    ramp_lag : float
        Delay of alpha_hat behind a ramp of alpha, s (the steady error is
        ``-ramp_lag * dalpha/dt``).
    gain : ndarray (3,)
        Steady Kalman gain K, (1, 1/s, 1/s) per unit curvature error.
    error_covariance : ndarray (3, 3)
        Phase-averaged stationary covariance of e.
    filter_covariance : ndarray (3, 3)
        The filter's own steady covariance S (its belief, not the error).
    samples_per_noise : int
        Grid steps per noise sample, m.
    """

    alpha_std: float
    theta_std: float
    alpha_std_white: float
    time_constant: float
    ramp_lag: float
    gain: np.ndarray
    error_covariance: np.ndarray
    filter_covariance: np.ndarray
    samples_per_noise: int
    _aug: np.ndarray = field(repr=False)
    _xi: np.ndarray = field(repr=False)
    _phases: tuple = field(repr=False)

    def _sums(self) -> tuple[float, float]:
        """(max over phases of sum_l rho(l)^2, of sum_l rho(l)), all lags, alpha entry."""
        r = max(abs(np.linalg.eigvals(self._aug)))
        n_lags = int(min(200_000, math.ceil(math.log(1e-10) / math.log(max(r, 1e-300)))))
        sq, lin = 1.0, 1.0
        for T in self._phases:
            g0 = (T @ self._xi @ T.T)[2, 2]
            if not g0 > 0.0:  # no noise: nothing to correlate
                continue
            M = self._xi.copy()
            s2 = s1 = 0.0
            for _ in range(max(n_lags, 1)):
                M = self._aug @ M
                rho = (T @ M @ T.T)[2, 2] / g0
                s2 += rho * rho
                s1 += rho
            sq, lin = max(sq, 1 + 2 * s2), max(lin, 1 + 2 * s1)
        return sq, lin

    def rms_rel_std(self, n_samples: int) -> float:
        """Relative standard deviation of the alpha_hat-error RMS of ``n_samples`` grid points.

        ``sqrt(c m / (2 n))`` with c the sum of the squared autocorrelations
        at multiples of the noise period (Gaussian error, n large).
        """
        c, _ = self._sums()
        return math.sqrt(c * self.samples_per_noise / (2.0 * n_samples))

    def mean_std(self, n_samples: int) -> float:
        """Standard deviation of the mean alpha_hat error over ``n_samples`` grid points, rad."""
        _, c1 = self._sums()
        return self.alpha_std * math.sqrt(max(c1, 1.0) * self.samples_per_noise / n_samples)


def _operating_point(p: WingParams, alpha: float, P: float | None, F_ref: float | None):
    if P is None:
        tp = trim(p.F_ref if F_ref is None else F_ref, alpha, p)
        return tp.theta, tp.P
    return float(equilibrium_theta(P, alpha, p)), float(P)


def noise_error_stats(
    std: float,
    dt: float,
    rate: float | None = None,
    params: WingParams | None = None,
    *,
    Q=None,
    R: float | None = None,
    alpha: float = 0.0,
    P: float | None = None,
    F_ref: float | None = None,
) -> NoiseErrorStats:
    """Predicted alpha_hat (and theta_hat) error for e-skin noise, linearised EKF (module notes).

    Parameters
    ----------
    std : float
        E-skin noise standard deviation, rad (>= 0).
    dt : float
        Grid spacing of the simulation, s (> 0).
    rate : float, optional
        Noise sample rate, Hz; ``1/(rate dt)`` must be a whole number.
        Default ``1/dt`` (one sample per grid point).
    params : WingParams, optional
        The wing and default tuning (``Q_diag``, ``R``).
    Q, R : optional
        Observer tuning as for :func:`wingctl.observer` (Q floored likewise).
    alpha : float
        Angle of attack of the operating point, rad.
    P : float, optional
        Pressure of the operating point, Pa (the wing then rests at
        ``equilibrium_theta(P, alpha)``); default: the trim of ``F_ref``.
    F_ref : float, optional
        Lift reference of the default operating point, N (``params.F_ref``).

    Returns
    -------
    NoiseErrorStats
    """
    p = WingParams() if params is None else params
    std = positive("noise std", std, "rad", allow_zero=True)
    h = positive("dt", dt, "s")
    m = 1
    if rate is not None:
        ratio = 1.0 / (positive("noise rate", rate, "Hz") * h)
        m = round(ratio)
        if m < 1 or abs(ratio - m) > 1e-6 * ratio:
            raise ParameterError(
                f"noise rate = {rate:g} Hz must divide the grid rate 1/dt = {1 / h:g} Hz "
                f"(1/(rate dt) = {ratio:.6g} is not a whole number >= 1)"
            )
    Q, R, _ = check_covariances(p.Q if Q is None else Q, p.R if R is None else R, np.eye(3))
    Qf = guarded_q(Q, Q_FLOOR, warn=False)
    theta, P_op = _operating_point(p, alpha, P, F_ref)
    process = wing_process(p)
    lin = extended_linear(process)
    _, _, A, _ = (
        np.array(v, dtype=float)
        for v in lin([theta, 0.0, alpha], [P_op], process.plant.param_values, leak_rates(process))
    )
    S = scipy.linalg.solve_continuous_are(A.T, _C.T, Qf, np.array([[R]]))
    S = 0.5 * (S + S.T)
    K = S[:, 0] / R
    F = A - np.outer(K, _C[0])
    # first-order-hold discretisation over one grid step
    Mb = np.zeros((5, 5))
    Mb[:3, :3], Mb[:3, 3], Mb[3, 4] = F, K, 1.0
    E = scipy.linalg.expm(Mb * h)
    Phi, G1, G2 = E[:3, :3], E[:3, 3], E[:3, 4]
    g0, g1 = G1 - G2 / h, G2 / h
    # chain m steps: m - 1 constant steps (ZOH, input G1), then the ramp step
    Phim = np.eye(3)
    phases, D = [], np.zeros(3)
    for _ in range(m - 1):
        phases.append(np.column_stack([Phim, D]))
        Phim, D = Phi @ Phim, Phi @ D + G1
    phases.append(np.column_stack([Phim, D]))
    B0 = Phi @ D + g0
    Phim = Phi @ Phim
    aug = np.zeros((4, 4))
    aug[:3, :3], aug[:3, 3] = Phim, B0
    b = np.r_[g1, 1.0]
    Xi = scipy.linalg.solve_discrete_lyapunov(aug, std * std * np.outer(b, b))
    X = sum(T @ Xi @ T.T for T in phases) / m
    N0 = std * std * h * m
    Xw = scipy.linalg.solve_continuous_lyapunov(F, -N0 * np.outer(K, K))
    lam = np.linalg.eigvals(F)
    return NoiseErrorStats(
        alpha_std=float(math.sqrt(max(X[2, 2], 0.0))),
        theta_std=float(math.sqrt(max(X[0, 0], 0.0))),
        alpha_std_white=float(math.sqrt(max(Xw[2, 2], 0.0))),
        time_constant=float(1.0 / np.min(np.abs(lam.real))),
        ramp_lag=float(-np.linalg.inv(F)[2, 2]),
        gain=K,
        error_covariance=0.5 * (X + X.T),
        filter_covariance=S,
        samples_per_noise=m,
        _aug=aug,
        _xi=Xi,
        _phases=tuple(phases),
    )
