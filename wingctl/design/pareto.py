"""The non-dominated set of designs: low gust RMSE ratio against high e-skin disk margin."""

from __future__ import annotations

import numpy as np

__all__ = ["pareto_mask"]


def pareto_mask(ratio, disk) -> np.ndarray:
    """Which points are Pareto-optimal for minimising ``ratio`` and maximising ``disk``.

    A point is dominated when another is at least as good in both and better in
    one.  Ties (equal in both) are all kept.  NaN points are never optimal.

    Parameters
    ----------
    ratio : array_like
        Lift RMSE ratio of each design (dimensionless; lower is better).
    disk : array_like
        E-skin disk margin of each design (dimensionless; higher is better).

    Returns
    -------
    ndarray of bool

    Examples
    --------
    >>> from wingctl.design.pareto import pareto_mask
    >>> pareto_mask([0.7, 0.8, 0.9, 0.75], [0.3, 0.5, 0.4, 0.2]).tolist()
    [True, True, False, False]
    """
    r = np.asarray(ratio, dtype=float).ravel()
    d = np.asarray(disk, dtype=float).ravel()
    if r.shape != d.shape:
        raise ValueError(f"ratio and disk must have the same length, got {r.size} and {d.size}")
    ok = np.isfinite(r) & ~np.isnan(d)
    mask = np.zeros(r.size, dtype=bool)
    idx = np.flatnonzero(ok)
    # sweep by increasing ratio (ties: higher disk first); keep strictly better disks
    order = idx[np.lexsort((-d[idx], r[idx]))]
    best = -np.inf
    last = None
    for i in order:
        if d[i] > best:
            mask[i], best, last = True, d[i], (r[i], d[i])
        elif last is not None and (r[i], d[i]) == last:
            mask[i] = True
    return mask
