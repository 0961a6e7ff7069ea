"""Issue 12 item 3: the linear verdict on the sampled loop matches the nonlinear simulation.

At each (f_s, L, g) the discrete linearisation's spectral radius gives stable or not, and a
5 mN lift step simulated on the nonlinear sampled loop converges or diverges
(:func:`wingctl.sampled.region.step_verdict`: d(end)/d(0) < 0.1 or > 10).  The grid sits
on both sides of the boundary: g = 0.9 below the static limit 0.9505, the upper limit
falling with latency (2.39 at 0 ms, 1.49 at 20 ms, 1.19 at 60 ms at 100 Hz), one clearly
unstable corner (350 ms, beyond the 338 ms pressure-command delay margin), and a slower
rate with a fractional latency.  Every point is checked to be decisive first: rho^N
outside [1e-2, 1e2] over its N periods, so that the thresholds leave a factor 10 for
transients and saturation.
"""

import pytest

from wingctl.plots import layout_problems
from wingctl.plots.stability_region import plot_stability_region
from wingctl.sampled import SampledAnalyser, Sampling
from wingctl.sampled.region import RegionPoint, StabilityRegion, step_verdict

GRID = {
    (100.0, 0.0): (0.9, 1.0, 1.1),
    (100.0, 0.02): (0.9, 1.0, 1.1),
    (100.0, 0.06): (0.9, 1.0, 1.1, 1.5),
    (100.0, 0.35): (1.3,),
    (50.0, 0.03): (1.0, 1.6),
}


@pytest.mark.parametrize(("rate", "latency"), list(GRID))
def test_linear_and_nonlinear_verdicts_agree(rate, latency):
    an = SampledAnalyser(None, Sampling(rate, latency), check_rate=False)
    for g in GRID[(rate, latency)]:
        p = step_verdict(an, g)
        assert p.decisive, p
        assert p.agree, p


def test_both_verdicts_occur_on_the_grid():
    """The grid is not one-sided: the paper's design is unstable at g = 0.9 whatever the
    latency, and stable at g = 1 up to 60 ms (static limit 0.9505; P_cmd delay 338 ms)."""
    an = SampledAnalyser(None, Sampling(100.0, 0.02), check_rate=False)
    assert not an.stable(0.2, 0.0, 0.9, 0.1 * 0.4703)
    assert an.stable(0.2, 0.0, 1.0, 0.0)


def test_stability_region_figure_lays_out():
    pts = (
        RegionPoint(100.0, 0.0, 1.0, 0.99, 800, 1e-6),
        RegionPoint(100.0, 0.02, 0.9, 1.02, 800, 55.0),
        RegionPoint(100.0, 0.02, 1.5, 1.0004, 800, 4.4),
    )
    reg = StabilityRegion(100.0, [0.0, 0.02, 0.06], [0.95] * 3, [2.39, 1.49, 1.19], pts)
    assert layout_problems(plot_stability_region(reg)) == []
