"""The tuner's free knobs: which design parameters move, their bounds, the unit-cube map.

A design of the paper's fixed structure (EKF + lift inversion + PI) has these
free parameters (issue 12, item 4: "PI gains, EKF Q and R, and an optional
leak"):

- ``kp`` (Pa/rad) and ``ki`` (Pa/(rad s)), the PI gains;
- ``Q_theta`` (rad^2/s), ``Q_theta_dot`` (rad^2/s^3) and ``Q_alpha``
  (rad^2/s), the diagonal of the EKF's process noise;
- optionally ``T_alpha`` (s), the leak of the disturbance model
  alpha' = -alpha / T_alpha (docs/paper-notes.md L8).

R is *not* free: it stays the configuration's ``R`` (the e-skin's noise,
sigma^2 / f_s).  The filter's gain and estimate depend on Q and R only
through Q / R (scaling both by c leaves the Riccati solution's gain
``Sigma C^T / R`` unchanged: Sigma scales by c), so freeing Q with R fixed
spans every filter the pair can give, and R keeps its physical meaning.

Every knob is searched on a log scale between its bounds: a point u of the
unit cube [0, 1]^d maps to ``10 ** (log10 lo + u (log10 hi - log10 lo))``.
The bounds span two to four decades around the paper's values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..params import WingParams

__all__ = ["DEFAULT_BOUNDS", "DesignSpace"]

#: Bounds of each knob (lo, hi), in its SI unit, log-scaled.  Around the paper's
#: kp = ki = 5e5, Q = (1e-2, 1e-2, 1) and T_alpha = inf; the Q bounds stay above the
#: observer's eigenvalue floor (1e-6, wingctl.observers.covariance.Q_FLOOR).
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    "kp": (1e4, 1e7),
    "ki": (1e4, 1e7),
    "Q_theta": (1e-6, 1e0),
    "Q_theta_dot": (1e-6, 1e2),
    "Q_alpha": (1e-5, 1e1),
    "T_alpha": (0.1, 1e3),
}

#: Units of the knobs (for tables and the CLI).
UNITS = {
    "kp": "Pa/rad",
    "ki": "Pa/(rad s)",
    "Q_theta": "rad^2/s",
    "Q_theta_dot": "rad^2/s^3",
    "Q_alpha": "rad^2/s",
    "T_alpha": "s",
}


@dataclass(frozen=True)
class DesignSpace:
    """The free knobs of a design and their log-scaled bounds.

    Parameters
    ----------
    leak : bool
        Whether ``T_alpha`` is free (default True); without it the
        configuration's ``T_alpha`` is kept.
    bounds : tuple of (str, float, float), optional
        ``(name, lo, hi)`` overriding :data:`DEFAULT_BOUNDS` (0 < lo < hi).

    Examples
    --------
    >>> from wingctl.design.space import DesignSpace
    >>> s = DesignSpace()
    >>> s.names
    ('kp', 'ki', 'Q_theta', 'Q_theta_dot', 'Q_alpha', 'T_alpha')
    >>> s.to_values([0.5] * 6)["kp"]   # the decade midpoint of [1e4, 1e7] Pa/rad
    316227.7660168379
    """

    leak: bool = True
    bounds: tuple[tuple[str, float, float], ...] = ()

    def __post_init__(self) -> None:
        table = dict(DEFAULT_BOUNDS)
        for entry in self.bounds:
            name, lo, hi = entry
            if name not in table:
                raise ParameterError(f"design knob {name!r} is unknown; valid: {', '.join(table)}")
            if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
                raise ParameterError(
                    f"bounds of {name} = ({lo!r}, {hi!r}) {UNITS[name]} must satisfy 0 < lo < hi"
                )
            table[name] = (float(lo), float(hi))
        object.__setattr__(self, "bounds", tuple((n, *table[n]) for n in table))

    @property
    def names(self) -> tuple[str, ...]:
        """The free knobs, in cube order."""
        return tuple(n for n, _, _ in self.bounds if self.leak or n != "T_alpha")

    @property
    def dim(self) -> int:
        """Number of free knobs."""
        return len(self.names)

    def _log_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        b = {n: (lo, hi) for n, lo, hi in self.bounds}
        lo = np.log10([b[n][0] for n in self.names])
        hi = np.log10([b[n][1] for n in self.names])
        return lo, hi

    def to_values(self, u) -> dict[str, float]:
        """The knob values (SI) of a point of the unit cube (clipped into it)."""
        u = np.clip(np.asarray(u, dtype=float).ravel(), 0.0, 1.0)
        if u.size != self.dim:
            raise ParameterError(f"a design point has {self.dim} coordinates, got {u.size}")
        lo, hi = self._log_bounds()
        return {n: float(10.0**v) for n, v in zip(self.names, lo + u * (hi - lo), strict=True)}

    def to_unit(self, values: dict[str, float]) -> np.ndarray:
        """The unit-cube point of knob values (the inverse of :meth:`to_values`)."""
        lo, hi = self._log_bounds()
        v = np.log10([float(values[n]) for n in self.names])
        return (v - lo) / (hi - lo)

    def values_of(self, params: WingParams) -> dict[str, float]:
        """The knob values of a configuration (``T_alpha`` may be inf)."""
        q = params.Q_diag
        out = {
            "kp": params.kp,
            "ki": params.ki,
            "Q_theta": q[0],
            "Q_theta_dot": q[1],
            "Q_alpha": q[2],
            "T_alpha": params.T_alpha,
        }
        return {n: float(out[n]) for n in self.names}

    def apply(self, params: WingParams, values: dict[str, float]) -> WingParams:
        """The configuration with the knobs set (validated by :class:`WingParams`)."""
        q = list(params.Q_diag)
        for i, n in enumerate(("Q_theta", "Q_theta_dot", "Q_alpha")):
            if n in values:
                q[i] = float(values[n])
        changes = {k: float(values[k]) for k in ("kp", "ki", "T_alpha") if k in values}
        return params.replace(Q_diag=tuple(q), **changes)
