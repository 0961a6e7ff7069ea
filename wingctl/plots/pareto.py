"""The tuner's trade-off: gust RMSE ratio against e-skin disk margin (``wingctl tune``)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ._style import CONTROLLED, UNCONTROLLED, figure

__all__ = ["plot_pareto_front"]


def plot_pareto_front(
    ratio,
    disk,
    feasible,
    front,
    *,
    paper: tuple[float, float] | None = None,
    chosen: tuple[float, float] | None = None,
    disk_min: float | None = None,
    ratio_max: float | None = None,
) -> Figure:
    """Every evaluated design in the (e-skin disk margin, RMSE ratio) plane.

    Parameters
    ----------
    ratio : array_like
        Lift RMSE ratio, controlled / constant pressure, of each design.
    disk : array_like
        Smallest balanced disk margin at the e-skin break of each design.
    feasible, front : array_like of bool
        Which designs meet every constraint; which are Pareto-optimal.
    paper, chosen : (float, float), optional
        (disk margin, ratio) of the paper's design and of the chosen one.
    disk_min, ratio_max : float, optional
        The spec's disk-margin and RMSE-ratio bounds (dashed lines).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from wingctl.plots.pareto import plot_pareto_front
    >>> fig = plot_pareto_front([0.7, 0.9], [0.1, 0.6], [False, True], [False, True])
    >>> len(fig.axes)
    1
    """
    r = np.asarray(ratio, float)
    d = np.asarray(disk, float)
    ok = np.asarray(feasible, bool)
    fr = np.asarray(front, bool)
    fin = np.isfinite(r) & np.isfinite(d)
    fig, (ax,) = figure(1, 1, height=3.2, width=5.2)
    ax.scatter(d[fin & ~ok], r[fin & ~ok], s=10, color="0.65", label="infeasible", zorder=2)
    ax.scatter(d[fin & ok], r[fin & ok], s=14, color=CONTROLLED, label="feasible", zorder=3)
    if fr.any():
        idx = np.flatnonzero(fr & fin)
        idx = idx[np.argsort(d[idx])]
        ax.plot(d[idx], r[idx], "-", color=CONTROLLED, lw=1.2, zorder=4, label="Pareto front")
    if paper is not None and np.all(np.isfinite(paper)):
        ax.plot(*paper, "s", color=UNCONTROLLED, ms=7, zorder=5, label="paper's design")
    if chosen is not None and np.all(np.isfinite(chosen)):
        ax.plot(*chosen, "*", color="k", ms=12, zorder=6, label="chosen")
    if disk_min is not None:
        ax.axvline(disk_min, color="0.3", ls="--", lw=0.8)
    if ratio_max is not None:
        ax.axhline(ratio_max, color="0.3", ls="--", lw=0.8)
    ax.set_xlabel("smallest e-skin disk margin (envelope, scales)")
    ax.set_ylabel("lift RMSE ratio on the gusts")
    ax.legend(fontsize="x-small", loc="best")
    return fig
