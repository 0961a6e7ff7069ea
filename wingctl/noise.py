"""E-skin measurement noise and dropouts, generated outside the ODE.

The solver must never see randomness: noise is drawn once, on the time grid
of the run, and enters the e-skin block as the ``theta_noise`` input.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["eskin_noise"]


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
        The run's time grid, s (increasing).
    std : float
        Standard deviation of each noise sample, rad (>= 0).
    rate : float, optional
        Sample rate of the sensor, Hz: a new independent sample every
        ``1/rate`` s, held in between.  Default: one sample per grid point.
    seed : int, optional
        Seed of numpy's default generator (same seed, same noise).
    dropouts : sequence of (t_start, t_end)
        Intervals, s, where the sensor delivers nothing: the signal is NaN
        there.  The observer then predicts without correcting.

    Returns
    -------
    ndarray
        Same shape as ``t``.

    Notes
    -----
    Held white noise of standard deviation sigma at rate f_s has, below f_s,
    the two-sided spectral density ``sigma^2 / f_s`` (rad^2 s).  That is the
    continuous-time measurement covariance R the observer should assume
    (see the observer notebook).
    """
    t = np.asarray(t, dtype=float)
    if not (math.isfinite(std) and std >= 0):
        raise ValueError(f"noise std = {std!r} rad must be finite and >= 0")
    if t.ndim != 1 or t.size < 1:
        raise ValueError("t must be a non-empty 1-D time grid")
    rng = np.random.default_rng(seed)
    if rate is None:
        out = std * rng.standard_normal(t.size)
    else:
        if not (math.isfinite(rate) and rate > 0):
            raise ValueError(f"noise rate = {rate!r} Hz must be finite and > 0")
        k = np.floor((t - t[0]) * rate + 1e-9).astype(int)
        out = std * rng.standard_normal(int(k[-1]) + 1)[k]
    for t0, t1 in dropouts:
        if not t1 > t0:
            raise ValueError(f"dropout ({t0}, {t1}) must have t_end > t_start")
        out[(t >= t0) & (t <= t1)] = np.nan
    return out
