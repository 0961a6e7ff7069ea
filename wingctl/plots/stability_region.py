"""The sampled loop's stability region in the (latency, e-skin scale) plane."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..sampled.region import StabilityRegion, stability_region
from ._style import CONTROLLED, UNCONTROLLED, figure

__all__ = ["plot_stability_region"]


def plot_stability_region(region: StabilityRegion | None = None, **kwargs) -> Figure:
    """The stable e-skin slope errors against the latency, with simulated checks.

    Parameters
    ----------
    region : StabilityRegion, optional
        From :func:`wingctl.sampled.region.stability_region`; computed with
        ``kwargs`` (default: the paper's design at 100 Hz) when None.
    **kwargs
        Passed to :func:`~wingctl.sampled.region.stability_region`.

    Returns
    -------
    matplotlib.figure.Figure
        Latency (ms) against slope error g: the stable band between the linear
        boundary's two ends (shaded), and each simulated step as a marker (o
        converged, x diverged, ? undecided).
    """
    reg = stability_region(**kwargs) if region is None else region
    fig, (ax,) = figure(1, 1, height=3.0, width=5.2)
    ms = 1e3 * np.asarray(reg.latencies_s, float)
    ax.fill_between(ms, reg.scale_lo, reg.scale_hi, color=CONTROLLED, alpha=0.18, lw=0)
    ax.plot(ms, reg.scale_lo, color=CONTROLLED, lw=1.2, label="linear boundary")
    ax.plot(ms, reg.scale_hi, color=CONTROLLED, lw=1.2)
    for kind, marker, color in (
        ("converged", "o", CONTROLLED),
        ("diverged", "x", UNCONTROLLED),
        ("undecided", "$?$", "0.4"),
    ):
        pts = [p for p in reg.points if p.simulated == kind]
        if pts:
            ax.plot(
                [1e3 * p.latency_s for p in pts],
                [p.scale for p in pts],
                marker=marker,
                color=color,
                ms=6,
                mfc=color if kind != "converged" else "none",
                ls="",
                label=f"simulated step: {kind}",
            )
    ax.set_xlabel("latency (ms)")
    ax.set_ylabel("e-skin scale g about the trim")
    ax.set_title(f"Sampled loop at {reg.rate_hz:g} Hz: stable e-skin scales", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    return fig
