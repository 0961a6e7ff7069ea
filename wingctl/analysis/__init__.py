"""Linear analysis of the gust-rejection loop: the findop -> linearize -> margin workflow.

- :mod:`.operating`: operating points, in closed form (``trim``) and with
  ``ct.find_operating_point`` on the open and closed loop;
- :mod:`.linear`: the loop with its connections torn open, linearised with
  ``ct.linearize(..., copy_names=True)`` (central differences), and the
  linear systems obtained by closing some of the breaks again;
- :mod:`.margins`: margins (``ct.stability_margins``), stable gain
  intervals, disturbance rejection, damping;
- :mod:`.frequency`: vectorised frequency responses and bandwidths;
- :mod:`.point`: everything at one operating point (:class:`Analyser`,
  :func:`analyse`);
- :mod:`.envelope`: the sweep over angle of attack and lift reference;
- :mod:`.robust`: gain range, phase, delay and disk margins of a loop broken
  at one point (continuous or discrete), on :mod:`.boundary` (exact
  stability-boundary algebra) and :mod:`.disk` (certified disk margin);
- :mod:`.robustness_keys`: those margins at every break and the e-skin budget,
  as ``wingctl analyse --json`` reports them.
- :mod:`.sensor_statics` and :mod:`.sensor_budget`: the loop at rest with a
  miscalibrated e-skin, the scale and bias budget and its lift cost.
"""

from .disk import DiskMargin, disk_margin
from .envelope import DEFAULT_LIFT_REFS, Envelope, envelope, format_envelope
from .frequency import bandwidth, dc_gain, frequency_response
from .linear import BREAKS, close, linearize, select, torn_loop
from .margins import (
    Margins,
    Rejection,
    damping,
    loop_margins,
    minimal_tf,
    rejection,
)
from .operating import (
    OperatingPoint,
    find_closed_loop_operating_point,
    find_open_loop_operating_point,
    operating_point,
)
from .point import (
    Analyser,
    LinearAnalysis,
    analyse,
    loop_transfer,
    lqe_gain,
    observer_error_dynamics,
)
from .robust import BreakMargins, break_margins
from .robustness_keys import robustness_summary
from .sensor_budget import SensorBudget, sensor_budget
from .sensor_statics import SensorSteadyState, sensor_steady_state

__all__ = [
    "BREAKS",
    "DEFAULT_LIFT_REFS",
    "Analyser",
    "BreakMargins",
    "DiskMargin",
    "Envelope",
    "LinearAnalysis",
    "Margins",
    "OperatingPoint",
    "Rejection",
    "SensorBudget",
    "SensorSteadyState",
    "analyse",
    "bandwidth",
    "break_margins",
    "close",
    "damping",
    "dc_gain",
    "disk_margin",
    "envelope",
    "find_closed_loop_operating_point",
    "find_open_loop_operating_point",
    "format_envelope",
    "frequency_response",
    "linearize",
    "loop_margins",
    "loop_transfer",
    "lqe_gain",
    "minimal_tf",
    "observer_error_dynamics",
    "operating_point",
    "rejection",
    "robustness_summary",
    "select",
    "sensor_budget",
    "sensor_steady_state",
    "torn_loop",
]
