"""Shared figure conventions."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

CONTROLLED = "#1f77b4"
UNCONTROLLED = "#d62728"
TRUE = "0.25"
ESTIMATE = "#ff7f0e"


def figure(
    nrows: int = 1, ncols: int = 1, *, height: float = 2.2, width: float = 6.4, sharex: bool = True
) -> tuple[Figure, np.ndarray]:
    """A Figure with a grid of axes (constrained layout), axes as a flat array."""
    fig = Figure(figsize=(width, height * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False)
    for ax in axes.flat:
        ax.grid(True, lw=0.4, alpha=0.5)
    return fig, axes.ravel()
