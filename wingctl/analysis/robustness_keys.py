"""The robustness keys of one analysed operating point, as ``wingctl analyse --json`` gives them.

At one operating point the loop is broken at each point of
:data:`~wingctl.analysis.break_sweep.ANALYSED_BREAKS` (pressure command,
e-skin measurement, pressure sensor) and
:func:`~wingctl.analysis.robust.break_margins` gives its margins; the e-skin
error budget comes from :func:`~wingctl.analysis.sensor_budget.sensor_budget`.
:func:`robustness_summary` arranges them under the keys

- ``disk_margins``: per break, the balanced disk margin ``alpha`` with its
  ``gain_range`` (dimensionless factors) and ``phase_deg``;
- ``gain_range``: per break, the classic gain-factor range [lower, upper] for
  which the loop stays stable (a lower end in (0, 1), never a negative margin);
- ``delay_margin_s``: per break, the smallest extra pure delay that
  destabilises, s;
- ``stable``: whether the closed loop is stable (the same at every break);
- ``sensor_budget``: ``scale_range``, ``bias_range_rad``,
  ``lift_error_per_mrad_N``, ``lift_error_per_percent_scale_N`` and the rest
  of :class:`~wingctl.analysis.sensor_budget.SensorBudget`, or None with
  ``sensor_budget_note`` saying why when the budget's static reading does not
  apply to this loop (its DC gain is not the statics', e.g. a leaky
  disturbance model).

Infinite or undefined numbers are None (JSON null).
"""

from __future__ import annotations

import math

from ..errors import ParameterError
from .break_sweep import margins_at
from .point import LinearAnalysis
from .sensor_budget import sensor_budget

__all__ = ["robustness_summary"]


def _j(v):
    if isinstance(v, (tuple, list)):
        return [_j(x) for x in v]
    v = float(v)
    return v if math.isfinite(v) else None


def robustness_summary(res: LinearAnalysis, params=None) -> dict:
    """The robustness keys of ``wingctl analyse --json`` at one operating point.

    Parameters
    ----------
    res : LinearAnalysis
        An analysis (``Analyser(params).analyse(F_ref, alpha)``).
    params : WingParams, optional
        The wing of that analysis (for the sensor budget; default the paper's).

    Returns
    -------
    dict
        Keys ``disk_margins``, ``gain_range``, ``delay_margin_s`` (each a dict
        by break name), ``stable`` (bool), ``sensor_budget`` (dict or None)
        and, when None, ``sensor_budget_note`` (str); see the module notes.

    Examples
    --------
    >>> from wingctl.analysis import Analyser
    >>> from wingctl.analysis.robustness_keys import robustness_summary
    >>> s = robustness_summary(Analyser().analyse(0.2, 0.0))
    >>> round(s["gain_range"]["theta_meas"][0], 3), round(s["delay_margin_s"]["theta_meas"], 4)
    (0.951, 0.0139)
    """
    m = margins_at(res)
    out = {
        "disk_margins": {
            at: {
                "alpha": _j(b.disk_alpha),
                "gain_range": _j(b.disk_gain_range),
                "phase_deg": _j(b.disk_phase_deg),
            }
            for at, b in m.items()
        },
        "gain_range": {at: _j(b.gain_range) for at, b in m.items()},
        "delay_margin_s": {at: _j(b.delay_margin_s) for at, b in m.items()},
        "stable": all(b.stable for b in m.values()),
    }
    try:
        sb = sensor_budget(res.loop_theta, params, res.op.F_ref, res.op.alpha)
    except ParameterError as exc:
        out["sensor_budget"] = None
        out["sensor_budget_note"] = str(exc)
    else:
        out["sensor_budget"] = sb.summary()
    return out
