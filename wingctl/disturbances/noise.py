"""E-skin measurement noise, dropouts and drift, generated outside the ODE.

The solver must never see randomness: noise is drawn once, on the time grid
of the run, and enters the e-skin block as the ``theta_noise`` input.

The noise model is held white noise: independent Gaussian samples of
standard deviation sigma at the sensor's rate f_s, each held for 1/f_s.
Below f_s its two-sided spectral density is sigma^2 / f_s (rad^2 s), the
continuous-time R the observer should assume
(:func:`wingctl.observers.tuning.measurement_noise_density`).

How the solver sees it: python-control interpolates every input linearly
between grid points, so a held sample switches over one grid step, and a
NaN sample (a dropout) also blanks the interval before it and the one after
it.  A dropout covering the grid samples t_a .. t_b therefore removes the
measurement on (t_{a-1}, t_{b+1}]: at most one grid step more on each side.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ParameterError

__all__ = ["eskin_drift", "eskin_noise"]


def _real(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} must be a real number ({unit}), got {value!r}")
    return float(value)


def eskin_noise(
    t: ArrayLike,
    std: float,
    rate: float | None = None,
    seed: int | None = None,
    dropouts: Sequence[tuple[float, float]] = (),
) -> np.ndarray:
    """White e-skin noise (and dropouts) as a ``theta_noise`` input signal, rad.

    Parameters
    ----------
    t : array_like
        The run's time grid, s (strictly increasing, finite).
    std : float
        Standard deviation of each noise sample, rad (>= 0).
    rate : float, optional
        Sample rate of the sensor, Hz, > 0: a new independent sample every
        ``1/rate`` s, held in between.  It may not exceed the grid's rate
        (the grid could not carry the faster samples; refine ``t`` instead).
        Default: one sample per grid point.
    seed : int, optional
        Seed (>= 0) of numpy's default generator (same seed, same noise).
    dropouts : sequence of (t_start, t_end)
        Intervals, s, where the sensor delivers nothing: the signal is NaN on
        the grid points with ``t_start <= t <= t_end``.  The observer then
        predicts without correcting, and the closed loop's controller uses
        the observer's estimate.  Each interval must contain a grid point.

    Returns
    -------
    ndarray
        Same shape as ``t``.

    Raises
    ------
    ParameterError
        A negative or non-finite ``std``, a ``rate`` that is not > 0 or
        exceeds the grid's rate, a bad time grid, or a dropout that is empty,
        reversed or covers no grid point.

    Notes
    -----
    Held white noise of standard deviation sigma at rate f_s has, below
    f_s, the two-sided spectral density ``sigma^2 / f_s`` (rad^2 s).  That is
    the continuous-time measurement covariance R the observer should assume;
    :mod:`wingctl.observers.tuning` turns a noise level into R and Q_22 and predicts
    the resulting alpha_hat error.

    Examples
    --------
    >>> import numpy as np
    >>> from wingctl.disturbances.noise import eskin_noise
    >>> t = np.linspace(0.0, 2.0, 201)
    >>> v = eskin_noise(t, 1e-3, rate=50.0, seed=1, dropouts=[(0.5, 1.0)])
    >>> bool(np.isnan(v[50:101]).all()), bool(np.isfinite(v[:50]).all())
    (True, True)
    >>> bool(v[0] == v[1])           # 50 Hz samples held over two 100 Hz grid steps
    True
    """
    t = np.asarray(t, dtype=float)
    std = _real("noise std", std, "rad")
    if not (math.isfinite(std) and std >= 0):
        raise ParameterError(f"noise std = {std!r} rad is outside its valid range [0, inf)")
    if t.ndim != 1 or t.size < 1 or not np.all(np.isfinite(t)):
        raise ParameterError("t must be a non-empty 1-D grid of finite times, s")
    if t.size > 1 and np.any(np.diff(t) <= 0.0):
        raise ParameterError("t must be strictly increasing")
    if seed is not None and (
        isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0
    ):
        raise ParameterError(f"noise seed must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng(seed)
    if rate is None:
        out = std * rng.standard_normal(t.size)
    else:
        rate = _real("noise rate", rate, "Hz")
        if not (math.isfinite(rate) and rate > 0):
            raise ParameterError(f"noise rate = {rate!r} Hz is outside its valid range (0, inf)")
        if t.size > 1:
            grid_rate = 1.0 / float(np.max(np.diff(t)))
            if rate > grid_rate * (1.0 + 1e-9):
                raise ParameterError(
                    f"noise rate = {rate:g} Hz exceeds the time grid's rate {grid_rate:g} Hz "
                    "(its largest step): the grid cannot carry the samples; refine t"
                )
        k = np.floor((t - t[0]) * rate + 1e-9).astype(int)
        out = std * rng.standard_normal(int(k[-1]) + 1)[k]
    for interval in dropouts:
        try:
            t0, t1 = (float(v) for v in interval)
        except (TypeError, ValueError):
            raise ParameterError(
                f"dropout {interval!r} must be a pair (t_start, t_end) in s"
            ) from None
        if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
            raise ParameterError(f"dropout ({t0}, {t1}) s must be finite with t_end > t_start")
        hit = (t >= t0) & (t <= t1)
        if not hit.any():
            raise ParameterError(
                f"dropout ({t0:g}, {t1:g}) s contains no point of the time grid "
                f"[{t[0]:g}, {t[-1]:g}] s, so it would have no effect"
            )
        out[hit] = np.nan
    return out


def eskin_drift(t: ArrayLike, rate: float, start: float | None = None) -> np.ndarray:
    """A slow e-skin drift as a ``theta_noise`` input signal, rad: a ramp of the bias.

    The e-skin's offset creeps (temperature, hydration, creep of the silicone),
    which to the loop is a bias growing at ``rate``:
    ``rate * max(t - start, 0)``.  It adds to :func:`eskin_noise` (the two
    enter the e-skin block as one ``theta_noise`` input), so it needs no state
    of its own and every loop keeps its steady states and poles.  The e-skin
    error budget (:func:`wingctl.analysis.sensor_budget`) says how far the
    bias may go: a drift leaves it after ``bias_range / rate`` s.

    Parameters
    ----------
    t : array_like
        The run's time grid, s (strictly increasing, finite).
    rate : float
        Drift rate, rad/s (finite; either sign; 0 gives zeros).
    start : float, optional
        When the drift starts, s (default ``t[0]``).

    Returns
    -------
    ndarray
        Same shape as ``t``, rad.

    Raises
    ------
    ParameterError
        A non-finite ``rate`` or ``start``, or a bad time grid.

    Examples
    --------
    >>> eskin_drift([0.0, 10.0, 20.0], 1e-4)
    array([0.   , 0.001, 0.002])
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ParameterError("t must be a 1-D array of strictly increasing finite times, s")
    rate = _real("the e-skin drift rate", rate, "rad/s")
    if not math.isfinite(rate):
        raise ParameterError(f"the e-skin drift rate = {rate!r} rad/s must be finite")
    t0 = float(t[0]) if start is None else _real("the drift start", start, "s")
    if not math.isfinite(t0):
        raise ParameterError(f"the drift start = {t0!r} s must be finite")
    return rate * np.maximum(t - t0, 0.0)
