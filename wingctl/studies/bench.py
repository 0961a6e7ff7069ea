"""Will it work on the bench? A design judged on its sampled, delayed, miscalibrated loop.

The design runs at the bench's sample rate f_s with a latency L
(:class:`~wingctl.sampled.Sampling`; by default the spec's ``sample_rate_hz``
and ``latency_s``).  At the design's lift reference and three angles of attack
(0 and both ends of the full-rejection range, 5 % of its width inside: the ends
themselves trim at a pressure limit, where the loop is open) the discrete
linearisation (:class:`~wingctl.sampled.SampledAnalyser`: exact ZOH, the
latency, the AD Jacobian of the digital controller) gives

- the margins at every break (gain range, phase, delay, disk), worst over the
  points;
- the e-skin slope errors g with a stable loop
  (:func:`~wingctl.sampled.region.scale_range`: the reading ``g theta + b``
  about the trim curvature), the intersection over the points;

and a nonlinear sampled run through the paper's gust family (calibrated, not
predicted: N16) gives the lift RMSE against the same wing at constant pressure.
:func:`bench_study` does this for the design and, side by side, for another
(the paper's design, or a tuned one).

The delay margin reported is the continuous-equivalent extra delay the
sampled loop tolerates *beyond* its latency (:mod:`wingctl.analysis.robust`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources

import numpy as np

from ..analysis.break_sweep import ANALYSED_BREAKS
from ..disturbances.gusts import PAPER_GUSTS
from ..model.statics import full_rejection_range
from ..params import WingParams
from ..params.spec import DesignSpec
from ..sampled import SampledAnalyser, Sampling, simulate_sampled
from ..sampled.region import scale_range
from .metrics import rmse
from .scenarios import gust_study, steady_state_sweep

__all__ = ["TUNED", "BenchDesign", "bench_design", "bench_points", "bench_study", "tuned_design"]

#: The tuned design shipped with wingctl (``wingctl tune`` with the default spec; notes T4).
TUNED = "tuned_100hz.toml"

#: Inset of the envelope's end points, as a fraction of the full-rejection range's width.
INSET = 0.05


@dataclass(frozen=True)
class BenchDesign:
    """One design on the bench (module notes).

    Attributes
    ----------
    label : str
        How the design is named in tables.
    params : WingParams
        The wing and the design.
    sampling : Sampling
        Rate and latency analysed.
    alphas : tuple of float
        Angles of attack analysed, rad.
    stable : bool
        The sampled loop is stable at every point with the ideal e-skin.
    margins : dict
        Per break (``P_cmd``, ``theta_meas``, ``P_meas``): the worst over the
        points of ``gain_lo``, ``gain_hi`` (factors), ``phase_deg`` (smallest
        |PM|, signed), ``delay_s`` (beyond the latency) and ``disk`` (alpha).
    scale_range : (float, float)
        E-skin slope errors g with a stable loop at every point.
    rmse_ratio : float
        Lift RMSE with this sampled controller over the RMSE at constant
        pressure, on the paper's gust family (calibrated, not predicted).
    rmse_controlled_N, rmse_constant_pressure_N : float
        The two RMSEs, N.
    steady_lift_error_N : float
        Largest steady |F_l - F_ref| at the points, N, of the continuous loop
        (:func:`wingctl.studies.scenarios.steady_state_sweep`; nonzero with a
        leaky disturbance model).
    """

    label: str
    params: WingParams
    sampling: Sampling
    alphas: tuple[float, ...]
    stable: bool
    margins: dict = field(repr=False)
    scale_range: tuple[float, float]
    rmse_ratio: float
    rmse_controlled_N: float
    rmse_constant_pressure_N: float
    steady_lift_error_N: float

    def meets(self, spec: DesignSpec) -> dict[str, bool]:
        """Each bench requirement of ``spec``: stability, the e-skin scale range, the disk
        margin at every break and the delay margin beyond the latency."""
        lo, hi = self.scale_range
        return {
            "stable": self.stable,
            "eskin_scale_range": lo <= spec.eskin_scale_min and hi >= spec.eskin_scale_max,
            "disk_margin": min(m["disk"] for m in self.margins.values()) >= spec.disk_margin_min,
            "delay_margin": min(m["delay_s"] for m in self.margins.values())
            >= spec.delay_margin_min_s,
        }


def bench_points(params: WingParams) -> tuple[float, ...]:
    """The angles of attack analysed: both ends of the full-rejection range (inset) and 0."""
    lo, hi = full_rejection_range(params.F_ref, params)
    w = hi - lo
    return (lo + INSET * w, 0.0, hi - INSET * w) if lo < 0.0 < hi else (0.5 * (lo + hi),)


def _worst(found: list[dict]) -> dict:
    out = {}
    for at in ANALYSED_BREAKS:
        ms = [f[at] for f in found]
        pm = min((m.phase_margin_deg for m in ms), key=abs)
        out[at] = {
            "gain_lo": max(m.gain_range[0] for m in ms),
            "gain_hi": min(m.gain_range[1] for m in ms),
            "phase_deg": pm,
            "delay_s": min(m.delay_margin_s for m in ms),
            "disk": min(m.disk_alpha for m in ms),
        }
    return out


def bench_design(label: str, params: WingParams, sampling: Sampling) -> BenchDesign:
    """Judge one design on the bench (see the module notes).

    Parameters
    ----------
    label : str
        Its name in tables.
    params : WingParams
        The wing and the design.
    sampling : Sampling
        Rate (Hz) and latency (s).

    Returns
    -------
    BenchDesign
    """
    an = SampledAnalyser(params, sampling, check_rate=False)
    alphas = bench_points(params)
    stable = all(an.stable(params.F_ref, a) for a in alphas)
    if stable:
        margins = _worst([an.margins(params.F_ref, a) for a in alphas])
        ranges = [scale_range(an, params.F_ref, a) for a in alphas]
        srange = (max(r[0] for r in ranges), min(r[1] for r in ranges))
    else:
        nan = {"gain_lo": math.nan, "gain_hi": math.nan, "phase_deg": math.nan}
        margins = {at: {**nan, "delay_s": 0.0, "disk": 0.0} for at in ANALYSED_BREAKS}
        srange = (math.nan, math.nan)
    fam = PAPER_GUSTS
    t = fam.time(0.01)
    resp = simulate_sampled(params, sampling, t, fam.alpha(t), check_rate=False)
    F_l = np.asarray(resp.signal("F_l"), float)
    rc = rmse(F_l[np.isfinite(F_l)], params.F_ref)
    ru = gust_study(params).metrics["rmse_uncontrolled"]
    steady = float(np.max(np.abs(steady_state_sweep(params, alphas)["error_controlled"])))
    return BenchDesign(
        label, params, sampling, alphas, stable, margins, srange, rc / ru, rc, ru, steady
    )


def bench_study(
    params: WingParams,
    other: WingParams | None,
    sampling: Sampling,
    labels: tuple[str, str] = ("this design", "paper's design"),
) -> list[BenchDesign]:
    """The design and, beside it, ``other`` on the same bench.

    Parameters
    ----------
    params : WingParams
        The design judged.
    other : WingParams or None
        The design shown beside it (None: only ``params``).
    sampling : Sampling
        Rate (Hz) and latency (s) of the bench.
    labels : (str, str)
        Names of the two designs.

    Returns
    -------
    list of BenchDesign
    """
    out = [bench_design(labels[0], params, sampling)]
    if other is not None:
        out.append(bench_design(labels[1], other, sampling))
    return out


def tuned_design() -> WingParams | None:
    """The tuned design shipped with wingctl (``wingctl/data/tuned_100hz.toml``, also
    ``examples/tuned_100hz.toml``), or None when this installation has none."""
    path = resources.files("wingctl.data") / TUNED
    if not path.is_file():
        return None
    with resources.as_file(path) as p:
        return WingParams.from_toml(p)
