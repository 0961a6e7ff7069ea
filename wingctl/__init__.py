"""wingctl: gust estimation and rejection for proprioceptive soft morphing wings.

The public API follows the paper's block diagram:

- :class:`WingParams` - every constant of the paper, validated;
- blocks (python-control ``NonlinearIOSystem`` factories): :func:`actuator`,
  :func:`wing`;
- loops (``ct.interconnect`` of blocks): :func:`open_loop`;
- :func:`simulate` - stiff-aware simulation with named inputs;
- statics: :func:`trim`, :func:`equilibrium_theta`, :func:`lift_range`,
  :func:`full_rejection_range`;
- fits: :func:`fit_lift_models`, :func:`load_table_i`.
"""

from .blocks import actuator, wing
from .loops import open_loop
from .params import PAPER, ParameterError, WingParams
from .physics.fits import LiftFit, fit_lift_models, load_table_i
from .physics.statics import (
    TrimPoint,
    UnreachableLiftError,
    equilibrium_theta,
    full_rejection_range,
    lift_range,
    trim,
)
from .simulate import SimulationError, simulate

__version__ = "0.1.0"

__all__ = [
    "PAPER",
    "LiftFit",
    "ParameterError",
    "SimulationError",
    "TrimPoint",
    "UnreachableLiftError",
    "WingParams",
    "__version__",
    "actuator",
    "equilibrium_theta",
    "fit_lift_models",
    "full_rejection_range",
    "lift_range",
    "load_table_i",
    "open_loop",
    "simulate",
    "trim",
    "wing",
]
