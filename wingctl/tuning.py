r"""Choosing the observer's R and Q_22 for an e-skin noise level, and the alpha_hat error it gives.

The rules
---------
1. **R from the noise.**  The EKF (Eqs. ekf, K, P) is a Kalman-Bucy filter:
   R is the two-sided *spectral density* of the measurement noise, rad^2 s,
   not its variance.  Held white noise of standard deviation sigma at the
   sensor rate f_s (:func:`wingctl.noise.eskin_noise`) has, below f_s, the
   density sigma^2 / f_s.  So ``R = sigma^2 / f_s``
   (:func:`measurement_noise_density`).  The paper's R = 1e-6 rad^2 s is a
   0.01 rad e-skin at 100 Hz.
2. **Q_22 for the alpha_hat you can accept.**  Q_22 (the paper's Q_33, the
   random-walk intensity of alpha, rad^2/s) sets how fast alpha_hat follows
   alpha and so how much noise it lets through: the steady alpha gain is
   sqrt(Q_22 / R) (docs/paper-notes.md N12).  :func:`noise_error_stats`
   predicts the alpha_hat error for a tuning, :func:`q_alpha_for_std` solves
   for the Q_22 that gives a target alpha_hat noise, and
   :func:`tune_for_noise` does both steps.  Each result also gives the price
   paid: the slowest error time constant and the lag behind a ramp of alpha.

Derivation of the alpha_hat error
---------------------------------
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

Worked example
--------------
A 1 mrad e-skin at 100 Hz, one sample per 0.01 s grid step:

>>> import wingctl
>>> from wingctl import tuning
>>> tuning.measurement_noise_density(1e-3, 100.0)            # R, rad^2 s
1e-08
>>> paper = tuning.noise_error_stats(1e-3, dt=0.01)          # the paper's Q and R
>>> round(paper.alpha_std, 4), round(paper.time_constant, 2)  # rad, s
(0.0057, 0.31)
>>> t = tuning.tune_for_noise(1e-3, 100.0, alpha_std=1e-3)    # R matched, Q_22 solved
>>> float(f"{t.Q[2, 2]:.3g}"), round(t.stats.alpha_std, 6), round(t.stats.time_constant, 2)
(0.00943, 0.001, 3.2)
>>> loop = wingctl.closed_loop(**t.as_kwargs())                # use it

With the paper's tuning this e-skin gives 5.7 mrad of alpha_hat noise and a
0.31 s error time constant (alpha_hat lags a ramp by 0.32 s).  Matching R
and asking for 1 mrad costs a ten times slower estimate (3.2 s, and a 3.2 s
lag): that is the trade-off the observer notebook should show, as
:func:`alpha_error_vs_noise` tabulates it over noise levels.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .blocks.observer import Q_FLOOR, EKFKernel, _check_covariances, _guarded_q
from .errors import ParameterError
from .params import WingParams
from .physics.dynamics import WingModel
from .physics.statics import equilibrium_theta, trim

__all__ = [
    "NoiseErrorStats",
    "ObserverTuning",
    "alpha_error_vs_noise",
    "measurement_noise_density",
    "noise_error_stats",
    "q_alpha_for_std",
    "tune_for_noise",
]

_C = np.array([[1.0, 0.0, 0.0]])


def _positive(name: str, value, unit: str, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a real number ({unit}), got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        rng = "[0, inf)" if allow_zero else "(0, inf)"
        raise ParameterError(f"{name} = {value!r} {unit} is outside its valid range {rng}")
    return v


def measurement_noise_density(std: float, rate: float) -> float:
    """The observer's R for held white e-skin noise: ``std**2 / rate``, rad^2 s.

    Parameters
    ----------
    std : float
        Standard deviation of each sample, rad (>= 0).
    rate : float
        Sample rate of the e-skin, Hz (> 0).

    Returns
    -------
    float
        Two-sided spectral density below the sample rate, rad^2 s.
    """
    std = _positive("noise std", std, "rad", allow_zero=True)
    return std * std / _positive("noise rate", rate, "Hz")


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
    std = _positive("noise std", std, "rad", allow_zero=True)
    h = _positive("dt", dt, "s")
    m = 1
    if rate is not None:
        ratio = 1.0 / (_positive("noise rate", rate, "Hz") * h)
        m = round(ratio)
        if m < 1 or abs(ratio - m) > 1e-6 * ratio:
            raise ParameterError(
                f"noise rate = {rate:g} Hz must divide the grid rate 1/dt = {1 / h:g} Hz "
                f"(1/(rate dt) = {ratio:.6g} is not a whole number >= 1)"
            )
    Q, R, _ = _check_covariances(p.Q if Q is None else Q, p.R if R is None else R, np.eye(3))
    kern = EKFKernel(WingModel(p), _guarded_q(Q, Q_FLOOR, warn=False), R)
    theta, P_op = _operating_point(p, alpha, P, F_ref)
    A = kern.system_matrix(theta, 0.0, P_op, alpha)
    S = scipy.linalg.solve_continuous_are(A.T, _C.T, kern.Q, np.array([[R]]))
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


def q_alpha_for_std(
    alpha_std: float,
    std: float,
    dt: float,
    rate: float | None = None,
    params: WingParams | None = None,
    *,
    Q=None,
    R: float | None = None,
    **operating_point,
) -> float:
    """The Q_22 (rad^2/s) at which the predicted alpha_hat error RMS equals ``alpha_std``.

    The error grows monotonically with Q_22 (a faster alpha estimate lets
    more noise through); the root is found by bisection in log Q_22 between
    the covariance floor 1e-6 and 1e8.  Other entries of Q are kept.

    Parameters
    ----------
    alpha_std : float
        Target RMS of alpha_hat - alpha, rad (> 0).
    std, dt, rate, params, Q, R, **operating_point
        As :func:`noise_error_stats`.

    Returns
    -------
    float
        Q_22, rad^2/s.

    Raises
    ------
    ParameterError
        When the target lies outside what Q_22 in [1e-6, 1e8] can give (the
        message gives that range).
    """
    target = _positive("alpha_std", alpha_std, "rad")
    p = WingParams() if params is None else params
    Q0, _, _ = _check_covariances(p.Q if Q is None else Q, p.R if R is None else R, np.eye(3))

    def err(log_q: float) -> float:
        Qx = Q0.copy()
        Qx[2, 2] = 10.0**log_q
        s = noise_error_stats(std, dt, rate, p, Q=Qx, R=R, **operating_point)
        return s.alpha_std

    lo, hi = -6.0, 8.0
    e_lo, e_hi = err(lo), err(hi)
    if not e_lo <= target <= e_hi:
        raise ParameterError(
            f"alpha_std = {target:g} rad is not reachable with Q_22 in [1e-6, 1e8] rad^2/s: "
            f"the predicted alpha_hat error spans [{e_lo:.3g}, {e_hi:.3g}] rad at this noise"
        )
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if err(mid) < target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-10:
            break
    return 10.0 ** (0.5 * (lo + hi))


@dataclass(frozen=True)
class ObserverTuning:
    """An observer tuning for a noise level and what it gives.

    Attributes
    ----------
    Q : ndarray (3, 3)
        Process-noise covariance (pass as ``Q=``).
    R : float
        Measurement-noise density, rad^2 s (pass as ``R=``).
    stats : NoiseErrorStats
        The predicted errors with this tuning.
    """

    Q: np.ndarray
    R: float
    stats: NoiseErrorStats

    def as_kwargs(self) -> dict:
        """``{"Q": Q, "R": R}`` for :func:`wingctl.observer` and the loops."""
        return {"Q": self.Q, "R": self.R}


def tune_for_noise(
    std: float,
    rate: float,
    params: WingParams | None = None,
    *,
    alpha_std: float | None = None,
    dt: float | None = None,
    **operating_point,
) -> ObserverTuning:
    """R matched to the e-skin noise and, optionally, Q_22 for a target alpha_hat noise.

    Parameters
    ----------
    std : float
        E-skin noise standard deviation, rad (> 0).
    rate : float
        E-skin sample rate, Hz.
    params : WingParams, optional
        The wing; its ``Q_diag`` is the starting Q.
    alpha_std : float, optional
        Target RMS of alpha_hat - alpha, rad; default: keep ``params``' Q_22.
    dt : float, optional
        Simulation grid spacing, s; default ``1/rate``.
    **operating_point
        ``alpha``, ``P`` or ``F_ref`` as for :func:`noise_error_stats`.

    Returns
    -------
    ObserverTuning
        ``R = std^2 / rate``, Q and the predicted errors.
    """
    p = WingParams() if params is None else params
    std = _positive("noise std", std, "rad")
    R = measurement_noise_density(std, rate)
    dt = 1.0 / rate if dt is None else dt
    Q = p.Q.copy()
    if alpha_std is not None:
        Q[2, 2] = q_alpha_for_std(alpha_std, std, dt, rate, p, Q=Q, R=R, **operating_point)
    stats = noise_error_stats(std, dt, rate, p, Q=Q, R=R, **operating_point)
    return ObserverTuning(Q=Q, R=R, stats=stats)


def alpha_error_vs_noise(
    stds, rate: float, params: WingParams | None = None, *, dt: float | None = None
) -> dict[str, np.ndarray]:
    """Predicted alpha_hat error over noise levels: the paper's tuning and R matched.

    Parameters
    ----------
    stds : array_like
        E-skin noise standard deviations, rad (> 0).
    rate : float
        E-skin sample rate, Hz.
    params : WingParams, optional
        The wing and the paper's tuning.
    dt : float, optional
        Grid spacing, s; default ``1/rate``.

    Returns
    -------
    dict of ndarray
        ``std`` (rad), ``R_matched`` (rad^2 s), ``alpha_std_paper`` (rad, with
        ``params``' Q and R: proportional to std), ``alpha_std_matched``
        (rad, R = std^2/rate and ``params``' Q) and ``time_constant_matched``
        (s).
    """
    p = WingParams() if params is None else params
    stds = np.atleast_1d(np.asarray(stds, dtype=float))
    dt = 1.0 / rate if dt is None else dt
    paper, matched, tc, Rm = [], [], [], []
    for s in stds:
        paper.append(noise_error_stats(s, dt, rate, p).alpha_std)
        Rs = measurement_noise_density(s, rate)
        st = noise_error_stats(s, dt, rate, p, R=Rs)
        matched.append(st.alpha_std)
        tc.append(st.time_constant)
        Rm.append(Rs)
    return {
        "std": stds,
        "R_matched": np.array(Rm),
        "alpha_std_paper": np.array(paper),
        "alpha_std_matched": np.array(matched),
        "time_constant_matched": np.array(tc),
    }
