"""Where the sampled loop is stable in (latency, e-skin scale), by analysis and by simulation.

The scale here is the e-skin's *slope error about the operating point*: the
reading ``g theta + b`` with ``b = (1 - g) theta*`` (:func:`pivot_bias`), so
the e-skin reads right at the trim curvature theta* and the loop keeps its
operating point while its small-signal gain at the e-skin is g.  Then the
stable scales are exactly the stable gain range of the loop broken at the
e-skin (:func:`wingctl.analysis.robust.break_margins` on
:meth:`SampledAnalyser.loop_transfer`), which gives the boundary directly.  (A
scale error with b = 0 also moves the steady state: the paper's loop has a
stable steady state inside the pressure limits only for g in [0.9936,
1.0565] at 0.2 N, :func:`wingctl.analysis.sensor_budget`; outside that the
pressure sits at a limit, where the loop is open.)

The nonlinear check (:func:`step_verdict`) starts at the sampled loop's fixed
point, steps F_ref by ``dF`` and measures ``d(t)``, the largest state
deviation from the new fixed point in units of each state's typical size
(:meth:`~wingctl.sampled.SampledLoop.scales`): ``d(end) / d(0) < 0.1`` is
convergence, ``> 10`` (or a diverged run) divergence, anything between is no
verdict.  A linear mode of modulus rho changes the deviation by rho^N over N
periods; a point whose spectral radius gives ``rho^N`` outside [1e-2, 1e2]
(:attr:`RegionPoint.decisive`) leaves a factor 10 for transients and
saturation (which caps a divergence) on either side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError
from .linear import SampledAnalyser
from .simulate import simulate_sampled

__all__ = [
    "RegionPoint",
    "StabilityRegion",
    "pivot_bias",
    "scale_range",
    "stability_region",
    "step_verdict",
]

#: d(end)/d(0) below this: converged; above 1/CONVERGED: diverged (module notes).
CONVERGED = 0.1


def pivot_bias(an: SampledAnalyser, scale: float, F_ref=None, alpha: float = 0.0) -> float:
    """The bias b = (1 - g) theta* (rad) that keeps the reading right at the trim curvature."""
    F_ref = an.params.F_ref if F_ref is None else F_ref
    X = an.fixed_point(F_ref, alpha)
    return (1.0 - scale) * float(X[an.loop.plant_labels.index("wing_theta")])


def scale_range(an: SampledAnalyser, F_ref=None, alpha: float = 0.0) -> tuple[float, float]:
    """The stable slope errors g (module notes): the e-skin break's stable gain range."""
    from ..analysis.robust import break_margins

    m = break_margins(an.loop_transfer("theta_meas", F_ref, alpha), "theta_meas")
    return m.gain_range


@dataclass(frozen=True)
class RegionPoint:
    """One (sampling, scale) point: the linear and the nonlinear verdicts.

    Attributes
    ----------
    rate_hz, latency_s, scale : float
        Where (Hz, s, dimensionless slope error).
    rho : float
        Spectral radius of the closed sampled loop (stable when < 1).
    periods : int
        Periods simulated.
    ratio : float
        d(end)/d(0) of the step (inf: the run diverged).
    """

    rate_hz: float
    latency_s: float
    scale: float
    rho: float
    periods: int
    ratio: float

    @property
    def linear_stable(self) -> bool:
        return self.rho < 1.0

    @property
    def simulated(self) -> str:
        """``"converged"``, ``"diverged"`` or ``"undecided"``."""
        if self.ratio < CONVERGED:
            return "converged"
        if self.ratio > 1.0 / CONVERGED:
            return "diverged"
        return "undecided"

    @property
    def decisive(self) -> bool:
        """rho^N outside [1e-2, 1e2]: the linear mode alone is far from the thresholds."""
        return abs(self.periods * math.log(self.rho)) > math.log(100.0)

    @property
    def agree(self) -> bool:
        return self.simulated == ("converged" if self.linear_stable else "diverged")


def step_verdict(
    an: SampledAnalyser,
    scale: float,
    *,
    F_ref: float | None = None,
    dF: float = 5e-3,
    horizon_s: float = 8.0,
) -> RegionPoint:
    """Linear and nonlinear verdicts at one slope error (module notes).

    Parameters
    ----------
    an : SampledAnalyser
        The sampled loop (its rate and latency).
    scale : float
        E-skin slope error g about the trim (bias from :func:`pivot_bias`).
    F_ref : float, optional
        Lift reference before the step, N (default ``params.F_ref``).
    dF : float
        Step in F_ref, N.
    horizon_s : float
        Simulated time after the step, s.

    Returns
    -------
    RegionPoint
    """
    F0 = an.params.F_ref if F_ref is None else F_ref
    b = pivot_bias(an, scale, F0)
    lp = an.loop
    rho = float(np.max(np.abs(an.closed_loop_poles(F0, 0.0, scale, b))))
    X0 = an.fixed_point(F0, 0.0, scale, b)
    X1 = lp.trim(F0 + dF, 0.0, lp.plant_params(scale, b), x_guess=X0)
    n = max(2, round(horizon_s * an.sampling.rate_hz))
    t = np.arange(n + 1) * an.sampling.period_s
    try:
        r = simulate_sampled(
            an.params,
            an.sampling,
            t,
            0.0,
            F0 + dF,
            eskin_scale=scale,
            eskin_bias=b,
            loop=lp,
            x0=X0,
            check_rate=False,
        )
        d = np.max(np.abs(r.states - X1[:, None]) / lp.scales()[:, None], axis=0)
        ratio = float(d[-1] / d[0])
    except SimulationError:
        ratio = math.inf
    s = an.sampling
    return RegionPoint(s.rate_hz, s.latency_s, float(scale), rho, n, ratio)


@dataclass(frozen=True)
class StabilityRegion:
    """The stable slope errors over latencies at one rate, and simulated checks.

    Attributes
    ----------
    rate_hz : float
        Sample rate, Hz.
    latencies_s : ndarray
        Latencies, s.
    scale_lo, scale_hi : ndarray
        Ends of the stable slope-error range at each latency (dimensionless).
    points : tuple of RegionPoint
        Simulated checks.
    """

    rate_hz: float
    latencies_s: np.ndarray
    scale_lo: np.ndarray
    scale_hi: np.ndarray
    points: tuple[RegionPoint, ...]


def stability_region(
    params=None,
    rate_hz: float = 100.0,
    latencies_s=(0.0, 0.01, 0.02, 0.04, 0.06, 0.08, 0.1),
    check_latencies_s=(0.0, 0.02, 0.06),
    check_scales=(0.9, 1.0, 1.1, 1.3, 1.5),
    *,
    horizon_s: float = 8.0,
) -> StabilityRegion:
    """The (latency, scale) stability region at a rate: the linear boundary and step runs.

    Parameters
    ----------
    params : WingParams, optional
        Wing and design (default: the paper's).
    rate_hz : float
        Sample rate, Hz.
    latencies_s : sequence of float
        Latencies of the boundary, s.
    check_latencies_s, check_scales : sequence of float
        The grid simulated (:func:`step_verdict`).
    horizon_s : float
        Simulated time of each check, s.

    Returns
    -------
    StabilityRegion
    """
    from .sampling import Sampling

    lat = np.asarray(latencies_s, float)
    lo, hi, pts = np.empty(lat.size), np.empty(lat.size), []
    todo = sorted(set(float(v) for v in lat) | set(float(v) for v in check_latencies_s))
    for L in todo:
        an = SampledAnalyser(params, Sampling(rate_hz, L), check_rate=False)
        if L in lat:
            k = np.flatnonzero(lat == L)
            lo[k], hi[k] = scale_range(an)
        if L in check_latencies_s:
            pts += [step_verdict(an, g, horizon_s=horizon_s) for g in check_scales]
    return StabilityRegion(float(rate_hz), lat, lo, hi, tuple(pts))
