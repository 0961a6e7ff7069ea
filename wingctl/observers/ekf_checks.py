"""The EKF's run checks: covariance health and estimates in their physical range."""

from __future__ import annotations

import math

import numpy as np

from ..blocks.base import Finding
from ..blocks.signals import LazyMapping
from ..errors import CovarianceWarning, EstimateRangeWarning
from .covariance import certainly_positive_definite, smallest_covariance_eigenvalue

__all__ = ["alpha_range_check", "covariance_check"]


class _SmallestEigenvalue:
    """The smallest eigenvalue of the covariance along a run and its time, computed when
    first read (picklable, unlike a closure)."""

    def __init__(self, s: np.ndarray, t: np.ndarray) -> None:
        self.s, self.t = s, t

    def __call__(self, key: str = "") -> tuple[float, float]:
        value, k = smallest_covariance_eigenvalue(self.s)
        return value, float(self.t[k])


def covariance_check(view) -> list[Finding]:
    """Sigma positive definite at every output time (any state size).

    The response keeps ``min_covariance_eigenvalue`` (the smallest eigenvalue, in
    Sigma's units) and its time; a ``CovarianceWarning`` is issued if it is not > 0.
    Where an elimination certifies every sample positive definite
    (:func:`~.covariance.certainly_positive_definite`, a third of the cost), the exact
    smallest eigenvalue is computed only when the response's value is first read.
    """
    names = view.model.info["covariance"]
    s = np.stack([view.states[c] for c in names], axis=1)
    smallest = _SmallestEigenvalue(s, view.t)
    if certainly_positive_definite(s).all():
        data = LazyMapping(["min_covariance_eigenvalue"], smallest)
        return [Finding("info", CovarianceWarning, "", data)]
    value, when = smallest()
    data = {"min_covariance_eigenvalue": (value, when)}
    if value > 0.0:
        return [Finding("info", CovarianceWarning, "", data)]
    return [
        Finding(
            "warning",
            CovarianceWarning,
            f"observer covariance of {view.model.name!r} is not positive definite at "
            f"t = {when:.6g} s (smallest eigenvalue {value:.3g}); the gain may be wrong "
            "there: raise the smallest eigenvalue of Q (see wingctl.observer's q_floor) or "
            "tighten rtol",
            data,
        )
    ]


def alpha_range_check(view) -> list[Finding]:
    """Each disturbance estimate stays inside its plant input's valid range.

    alpha_hat beyond [-pi/2, pi/2] rad no longer means an angle of attack: the
    lift model and the inversion are meaningless there.
    """
    model = view.model.info["process"]
    out = []
    for d in model.disturbances:
        sig = model.plant.inputs[model.plant.input_names.index(d)]
        if sig.bounds is None:
            continue
        est = view.states[f"{d}_hat"]
        lo, hi = sig.bounds
        bad = np.flatnonzero((est < lo) | (est > hi))
        if bad.size == 0:
            continue
        k = int(bad[0])
        worst = float(est[np.argmax(np.abs(est))])
        deg = f" ({math.degrees(worst):.3g} deg)" if sig.unit == "rad" else ""
        out.append(
            Finding(
                "warning",
                EstimateRangeWarning,
                f"{d}_hat left its physical range [{lo:.4g}, {hi:.4g}] {sig.unit} at "
                f"t = {view.t[k]:.6g} s (reaching {worst:.4g} {sig.unit}{deg}): the "
                f"estimate no longer means {sig.doc}; likely cause: e-skin noise larger "
                "than the observer's R assumes (R = sigma^2 / f_s, see "
                "wingctl.observers.tuning) or a miscalibrated e-skin",
            )
        )
    return out
