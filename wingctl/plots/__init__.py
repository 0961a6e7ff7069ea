"""Figures of wingctl: every function returns a self-displaying matplotlib Figure.

No pyplot state is used, so the figures work headless and in the report
builder (``fig.savefig``); in a notebook a figure returned by a cell shows
inline by itself (:class:`InlineFigure`).  Angles are shown in degrees;
everything is computed in radians.  :func:`layout_problems` checks a figure
for clipped or colliding labels.
"""

from ._style import InlineFigure, figure
from .analysis import plot_bode_margins, plot_envelope_maps, plot_envelope_poles
from .diagram import diagram_edges, plot_block_diagram
from .frequency import plot_gust_response, plot_noise_response, plot_sensitivities
from .layout import layout_problems
from .margins import plot_break_margins
from .model import plot_table_i
from .montecarlo import plot_uncertainty
from .pareto import plot_pareto_front
from .scenarios import (
    plot_gust_sensitivity,
    plot_gusts,
    plot_observer_test,
    plot_steady_errors,
    plot_steps,
)
from .stability_region import plot_stability_region
from .water import (
    plot_envelope_margins,
    plot_gusts_in_water,
    plot_margins_in_water,
    plot_observer_sweep,
    plot_observer_test_in_water,
    plot_theodorsen_check,
    water_figures,
)

__all__ = [
    "InlineFigure",
    "diagram_edges",
    "figure",
    "layout_problems",
    "plot_block_diagram",
    "plot_bode_margins",
    "plot_break_margins",
    "plot_envelope_maps",
    "plot_envelope_margins",
    "plot_envelope_poles",
    "plot_gust_response",
    "plot_gust_sensitivity",
    "plot_gusts",
    "plot_gusts_in_water",
    "plot_margins_in_water",
    "plot_noise_response",
    "plot_observer_sweep",
    "plot_observer_test",
    "plot_observer_test_in_water",
    "plot_pareto_front",
    "plot_sensitivities",
    "plot_stability_region",
    "plot_steady_errors",
    "plot_steps",
    "plot_table_i",
    "plot_theodorsen_check",
    "plot_uncertainty",
    "water_figures",
]
